"""One error type for everything a user can get wrong, printed as one line.

``DemError`` carries the message; the input reader attaches ``file:line`` of the
command being executed, and ``cli.main`` prints ``ERROR: msg (file:line)`` and
exits non-zero.  ``collective`` says whether every rank raises the same error at
the same point (then rank 0 prints and all ranks exit cleanly) or only this rank
does (then this rank prints and aborts the MPI job so nobody hangs).
"""


class DemError(Exception):
    def __init__(self, message, collective=True):
        # a quoted multi-line argument quoted back must not break the one line
        message = " ".join(str(message).splitlines())
        super().__init__(message)
        self.message = message
        self.collective = collective
        self.where = None  # (file, line) attached by Input

    def line(self):
        if self.where:
            return f"ERROR: {self.message} ({self.where[0]}:{self.where[1]})"
        return f"ERROR: {self.message}"
