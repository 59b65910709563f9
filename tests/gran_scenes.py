"""Helpers for the granular tests: small rod scenes run in-process.

``rods_data`` writes a LAMMPS line data file for rods given by centre, angle,
length (and optional velocities); ``Scene`` runs script lines in a
Simulation on MPI_COMM_SELF and exposes rods by tag.
"""

import io

import numpy as np
from mpi4py import MPI

from scenes import ROOT  # noqa: F401  (puts the repository on sys.path)
from dem2d import styles  # noqa: F401
from tools import rodgen
from dem2d.simulation import Simulation

HEAD = """units lj
dimension 2
atom_style line
boundary {boundary}
{before_read}
read_data {data}
"""


def rods_data(path, box, x, theta, length, v=None, omega=None, density=1.0,
              types=None):
    x = np.atleast_2d(np.asarray(x, float))
    n = len(x)
    rods = dict(box=box, x=x, theta=np.broadcast_to(np.asarray(theta, float), (n,)),
                length=np.broadcast_to(np.asarray(length, float), (n,)))
    rodgen.write_data(str(path), rods, velocities=v, omega=omega, density=density,
                      types=types)
    return str(path)


class Scene:
    """A Simulation fed line by line; thermo output kept in ``screen``."""

    def __init__(self, data, body, boundary="f f p", before_read=""):
        self.screen = io.StringIO()
        self.sim = Simulation(world=MPI.COMM_SELF, screen=self.screen, logname=None)
        self.lines(HEAD.format(boundary=boundary, data=data, before_read=before_read)
                   + body)

    def lines(self, text):
        for line in text.strip().splitlines():
            self.sim.input.one(line)

    def run(self, n):
        self.sim.input.one(f"run {n} pre no post no")

    def by_tag(self, name):
        """Owned per-rod values sorted by tag (x, v, omega, theta, f, torque)."""
        atom = self.sim.atom
        n = atom.nlocal
        order = np.argsort(atom.tag[:n])
        if name == "theta":
            return atom.avec.property("theta", n)[order]
        return getattr(atom, name)[:n][order].copy()

    def energy(self):
        """ke + erotate + pe of the last force computation (run 0 first)."""
        sim = self.sim
        thermo = sim.output.thermo
        norm = thermo.normflag
        thermo.normuser = False
        try:
            ke = thermo.keyword_value("ke")
            pe = thermo.keyword_value("pe")
            rot = thermo.keyword_value("erotate")
        finally:
            thermo.normuser = norm
        return ke + rot + pe

    def thermo_rows(self):
        """Numeric thermo rows printed so far (lists of floats)."""
        rows = []
        for line in self.screen.getvalue().splitlines():
            words = line.split()
            try:
                rows.append([float(w) for w in words])
            except ValueError:
                continue
        return [r for r in rows if r]
