"""Wall-clock accounting per step phase, as LAMMPS's Timer (Pair, Neigh, ...)."""

from mpi4py import MPI

SECTIONS = ("Pair", "Neigh", "Comm", "Output", "Modify", "Other")


class Timer:
    def __init__(self, sim):
        self.sim = sim
        self.reset()

    def reset(self):
        self.total = dict.fromkeys(SECTIONS, 0.0)
        self._last = MPI.Wtime()

    def stamp(self, section=None):
        """Charge the time since the previous stamp to ``section`` (None: Other)."""
        now = MPI.Wtime()
        self.total[section or "Other"] += now - self._last
        self._last = now
