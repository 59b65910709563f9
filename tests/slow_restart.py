"""dem2d with a slowed restart writer, for the tests that kill or signal it
mid-file: ``python slow_restart.py ROWS SECONDS dem2d-arguments...`` writes
ROWS rows per chunk and sleeps SECONDS after each (production writes large
chunks without pausing; these knobs live here, not in dem2d)."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from dem2d.restart import format as restart_format  # noqa: E402
from dem2d.cli import entry  # noqa: E402


def slow_restart_cmd(rows, seconds, nprocs=1):
    """The command line that runs this launcher (under mpirun for nprocs > 1)."""
    exe = [sys.executable, os.path.abspath(__file__), str(rows), str(seconds)]
    if nprocs > 1:
        from lammps_ref import mpirun_path
        return [mpirun_path(), "-np", str(nprocs)] + exe
    return exe


if __name__ == "__main__":
    restart_format.CHUNK_ROWS = int(sys.argv[1])
    restart_format.PAUSE = float(sys.argv[2])
    del sys.argv[1:3]
    entry()
