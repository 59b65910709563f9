"""Run under mpirun: drive a hot rod gas step by step and check, on every rank,
after every exchange + borders, that the bonus table is consistent, that every
ghost mirrors its owner, and that no rod is lost or duplicated."""

import sys

from mpi4py import MPI

sys.path.insert(0, sys.argv[1])
from dem2d import styles  # noqa: E402,F401
from dem2d.simulation import Simulation  # noqa: E402

SCRIPT = sys.argv[2]
world = MPI.COMM_WORLD
sim = Simulation(screen=None, logname=None)
for line in open(SCRIPT).read().splitlines():
    if line.startswith("run"):
        break
    sim.input.one(line)
sim.input.one("run 0")
atom, comm = sim.atom, sim.comm
migrated = 0
tags_before = set(atom.tag[: atom.nlocal].tolist())
for step in range(60):
    sim.input.one("run 20 pre no post no")
    # force a reneighbor so exchange + borders run now
    sim.domain.pbc()
    comm.exchange()
    comm.borders()
    ok = atom.avec.check_bonus()
    assert ok, f"bonus invariant broken on rank {sim.me}"
    gained = set(atom.tag[: atom.nlocal].tolist()) - tags_before
    migrated += len(gained)
    tags_before = set(atom.tag[: atom.nlocal].tolist())
    # every ghost carries its owner's length and theta (the owner is on some rank)
    n, nall = atom.nlocal, atom.nall
    mine = dict(zip(atom.tag[:n].tolist(), zip(atom.avec.property("length", n),
                                               atom.avec.property("theta", n))))
    allmine = {}
    for d in world.allgather(mine):
        allmine.update(d)
    assert len(allmine) == atom.natoms, "rods lost or duplicated"
    gl = atom.avec.property("length", nall)[n:]
    gt = atom.avec.property("theta", nall)[n:]
    for tag, length, theta in zip(atom.tag[n:nall].tolist(), gl, gt):
        assert allmine[tag] == (length, theta), "ghost differs from owner"
total = world.allreduce(migrated)
if sim.me == 0:
    print(f"OK migrated={total} ranks={sim.nprocs}")
