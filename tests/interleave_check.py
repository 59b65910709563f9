"""Two ranks report rank-local errors at the same moment, 200 times
(tests/test_reliability.py checks that no line of stderr is mixed)."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from mpi4py import MPI

from dem2d import cli

rank = MPI.COMM_WORLD.Get_rank()
for k in range(200):
    cli._fail(None, f"ERROR: rank {rank} case {k} " + "x" * 50, f"command {rank} {k}", False)
