"""Importing this module registers every command and style with the registry."""

from . import commands  # noqa: F401
from .compute import erotate_asphere, ke, nematic, pe, pressure, property_atom, reduce, temp  # noqa: F401
from .dump import custom  # noqa: F401
from .fix import enforce2d, nve_line  # noqa: F401
from .pair import line_lj  # noqa: F401
from .pair import line_gran  # noqa: F401
from .fix import deform, gravity, langevin, viscous, wall_gran  # noqa: F401
from .fix import pour  # noqa: F401
from .fix import wall_gran_region  # noqa: F401
from .dump import vtk as dump_vtk  # noqa: F401
from .compute import stress_atom, temp_deform  # noqa: F401
from .compute import contact_local  # noqa: F401
from .dump import local as dump_local, vtk_local as dump_vtk_local  # noqa: F401
from .dump import gsd as dump_gsd  # noqa: F401
from .fix import external  # noqa: F401
