"""Run a command as a child and record its peak resident set size.

    python _rss.py PREFIX -- CMD ARGS...

writes ``ru_maxrss`` of the child (kB on Linux; the largest of its whole
process tree that was waited for) to ``PREFIX.<rank>``, rank from the MPI
launcher's environment (PMI_RANK / OMPI_COMM_WORLD_RANK, 0 otherwise), and
exits with the child's status.  Used under ``mpirun -np N`` so that every
rank is measured on its own.  This wrapper never initialises MPI itself.
"""

import os
import resource
import subprocess
import sys


def main():
    argv = sys.argv[1:]
    if len(argv) < 3 or argv[1] != "--":
        sys.stderr.write(__doc__)
        return 2
    prefix, cmd = argv[0], argv[2:]
    rank = os.environ.get("PMI_RANK") or os.environ.get("OMPI_COMM_WORLD_RANK") or "0"
    proc = subprocess.run(cmd, close_fds=False)   # keep the launcher's PMI fd
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    with open(f"{prefix}.{rank}", "w") as fh:
        fh.write(f"{peak}\n")
    return proc.returncode


if __name__ == "__main__":
    sys.exit(main())
