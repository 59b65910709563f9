"""dem2d: 2D rigid-rod (line particle) simulator driven by LAMMPS input scripts."""

__version__ = "0.1.0"
