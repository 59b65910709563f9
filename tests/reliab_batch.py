"""Run many dem2d cases in one process (one ``mpirun`` for a whole batch).

``python reliab_batch.py DIR...``: for each DIR (holding ``in.bad`` and maybe a
data file), run ``dem2d in.bad -log none`` there through ``cli.main`` with this
rank's stdout and stderr sent to ``DIR/out.RANK`` and ``DIR/err.RANK``, and
write the exit code to ``DIR/rc.RANK``.  Used by tests/test_reliability.py for
errors that every rank raises together (a rank-local error aborts the job).
"""

import contextlib
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from mpi4py import MPI

from dem2d import cli


def main(dirs):
    rank = MPI.COMM_WORLD.Get_rank()
    home = os.getcwd()
    for folder in dirs:
        MPI.COMM_WORLD.Barrier()
        os.chdir(folder)
        with open(f"out.{rank}", "w") as out, open(f"err.{rank}", "w") as err, \
                contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = cli.main(["in.bad", "-log", "none"])
        with open(f"rc.{rank}", "w") as fh:
            fh.write(str(rc))
        os.chdir(home)


if __name__ == "__main__":
    main(sys.argv[1:])
