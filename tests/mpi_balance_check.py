"""Run under mpirun: after ``balance`` and during a run with ``fix balance``,
check on every rank that the bonus invariant holds, that every rank owns only
rods inside its (moved) subdomain, and that no rod is lost or duplicated."""

import sys

import numpy as np
from mpi4py import MPI

sys.path.insert(0, sys.argv[1])
from dem2d import styles  # noqa: E402,F401
from dem2d.simulation import Simulation  # noqa: E402

world = MPI.COMM_WORLD
sim = Simulation(screen=None, logname=None)
atom, comm = sim.atom, sim.comm


def check(where):
    assert atom.avec.check_bonus(), f"bonus invariant broken on rank {sim.me} ({where})"
    n = atom.nlocal
    xo = sim.domain.owner_coords(atom.x[:n])
    assert np.all((xo >= comm.sublo) & (xo < comm.subhi)), f"rod outside subdomain ({where})"
    tags = world.allgather(atom.tag[:n].tolist())
    alltags = [t for part in tags for t in part]
    assert len(alltags) == len(set(alltags)) == atom.natoms, f"lost/duplicated ({where})"


for line in open(sys.argv[2]).read().splitlines():
    if line.startswith("run"):
        break
    sim.input.one(line)
check("balance command")
cuts = [comm.splits[d].copy() for d in range(2)]
moved = 0
for k in range(10):
    sim.input.one("run 20 pre no post no")
    check(f"fix balance, block {k}")
    # force exchange + borders now as well
    sim.domain.pbc()
    comm.exchange()
    comm.borders()
    check(f"borders, block {k}")
    moved += int(any(not np.array_equal(cuts[d], comm.splits[d]) for d in range(2)))
    cuts = [comm.splits[d].copy() for d in range(2)]
fix = sim.modify.get_fix("3")
if sim.me == 0:
    print(f"OK ranks={sim.nprocs} cutmoves={moved} migrated={fix.nmigrated} "
          f"ycuts={' '.join(f'{v:.4f}' for v in comm.splits[1])}")
