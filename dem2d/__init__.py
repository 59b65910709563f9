"""dem2d: 2D rigid-rod (line particle) simulator driven by LAMMPS input scripts.

As a library: ``from dem2d import lammps`` (or ``Dem2D``), see dem2d/api.py.
"""

__version__ = "0.1.0"


def __getattr__(name):
    # imported on first use, so the dem2d program does not load the library layer
    if name in ("Dem2D", "lammps"):
        from . import api
        return getattr(api, name)
    raise AttributeError(f"module 'dem2d' has no attribute {name!r}")
