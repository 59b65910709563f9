"""The live progress line of a run: step, percent, steps/s and ETA.

Shown on rank 0 only when the screen is a terminal, redrawn in place (carriage
return) at most ``RATE`` times per second, and erased before any other screen
output (``Simulation.message``); it never goes to the log file.  Under
``mpirun`` rank 0's stdout is a pipe, not a terminal: ``DEM2D_PROGRESS=1``
turns the line on anyway (``0`` turns it off everywhere).
"""

import os
import sys

from mpi4py import MPI

RATE = 4.0


class Progress:
    def __init__(self, sim):
        self.sim = sim
        screen = sim.screen
        force = os.environ.get("DEM2D_PROGRESS", "")
        self.enabled = (sim.me == 0 and screen is not None and screen is sys.stdout
                        and force != "0" and (force == "1" or _isatty(screen)))
        self.first = self.last = 0
        self.t0 = self.shown = 0.0

    def start(self, first, last):
        self.first, self.last = first, last
        self.t0 = self.shown = MPI.Wtime()

    def tick(self, step):
        if not self.enabled:
            return
        now = MPI.Wtime()
        if now - self.shown < 1.0 / RATE:
            return
        self.shown = now
        done, total = step - self.first, max(self.last - self.first, 1)
        rate = done / (now - self.t0) if now > self.t0 else 0.0
        eta = (self.last - step) / rate if rate > 0 else 0.0
        screen = self.sim.screen
        screen.write(f"\r  step {step} / {self.last}  {100.0 * done / total:5.1f}%  "
                     f"{rate:.4g} steps/s  ETA {_clock(eta)}\x1b[K")
        screen.flush()
        self.sim.progress_shown = True


def clear(sim):
    """Erase the progress line (before other screen output)."""
    if sim.progress_shown and sim.screen is not None:
        sim.screen.write("\r\x1b[K")
        sim.progress_shown = False


def _isatty(stream):
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


def _clock(seconds):
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"
