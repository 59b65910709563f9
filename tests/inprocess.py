"""Run the dem2d command line inside the test process (one rank).

``run(argv, cwd)`` calls the CLI entry point (dem2d.cli.main) with the working
directory, stdout and stderr of a real run, and returns what
``subprocess.run(..., capture_output=True, text=True)`` would: the exit status
and the two streams.  It saves the interpreter start and the imports (about a
second a case, more on a loaded machine); the dem2d code that runs is the same.
Runs that need a process of their own (mpirun, a timeout, a signal, environment
changes seen at import time) still use subprocess.
"""

import contextlib
import io
import os
import subprocess


def run(argv, cwd, env=None):
    """dem2d ARGV in CWD, in process; env: variables set for the run only."""
    from dem2d.cli import main
    out, err = io.StringIO(), io.StringIO()
    old_cwd = os.getcwd()
    saved = {k: os.environ.get(k) for k in (env or {})}
    try:
        os.environ.update(env or {})
        os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                status = main(list(argv))
            except SystemExit as exc:           # -h, or a script's quit
                status = exc.code if isinstance(exc.code, int) else 1
    finally:
        os.chdir(old_cwd)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return subprocess.CompletedProcess(["dem2d", *argv], status, out.getvalue(),
                                       err.getvalue())
