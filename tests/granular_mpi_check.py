"""Run under mpirun: a frictional scene with walls; count the rods that arrive
on a rank carrying tangential history (pair or wall) and save the final
positions (rank 0, sorted by tag) to OUTFILE.

usage: granular_mpi_check.py ROOT SCRIPT OUTFILE
"""

import sys

import numpy as np
from mpi4py import MPI

sys.path.insert(0, sys.argv[1])
from dem2d import styles  # noqa: E402,F401
from dem2d.simulation import Simulation  # noqa: E402

world = MPI.COMM_WORLD
sim = Simulation(screen=None, logname=None)
lines = open(sys.argv[2]).read().splitlines()
for k, line in enumerate(lines):
    if line.startswith("run"):
        break
    sim.input.one(line)

arrived = {"pair": 0, "wall": 0}


def counting(fix, kind, test):
    unpack = fix.unpack_exchange

    def wrapped(first, buf):
        width = unpack(first, buf)       # buf: this fix's columns, then others'
        if len(buf):
            arrived[kind] += int(np.count_nonzero(test(buf[:, :width])))
        return width
    fix.unpack_exchange = wrapped


for fix in sim.atom.extra:
    if fix.style == "contact/history":
        # rows with a partner and a nonzero tangential displacement
        counting(fix, "pair", lambda b: np.any((b[:, 1::4] >= 0) &
                                               ((b[:, 3::4] != 0) | (b[:, 4::4] != 0)),
                                               axis=1))
    elif fix.style == "wall/gran":
        counting(fix, "wall", lambda b: np.any(b[:, :8] != 0, axis=1))

for line in lines[k:]:
    sim.input.one(line)

atom = sim.atom
n = atom.nlocal
mine = np.column_stack([atom.tag[:n], atom.x[:n], atom.avec.property("theta", n),
                        atom.v[:n], atom.omega[:n]])
rows = world.gather(mine)
pair = world.allreduce(arrived["pair"])
wall = world.allreduce(arrived["wall"])
contacts = sim.modify.fixes["CONTACT_HISTORY"].scalar()
if sim.me == 0:
    allrows = np.vstack(rows)
    np.save(sys.argv[3], allrows[np.argsort(allrows[:, 0])])
    print(f"OK ranks={sim.nprocs} arrived_pair={pair} arrived_wall={wall} "
          f"contacts={int(contacts)}")
