"""Importing this module registers every command and style with the registry."""

from . import commands  # noqa: F401
from .compute import erotate_asphere, ke, nematic, pe, pressure, property_atom, reduce, temp  # noqa: F401
from .dump import custom  # noqa: F401
from .fix import enforce2d, nve, nve_line  # noqa: F401
from .pair import line_lj  # noqa: F401
from .pair import line_gran  # noqa: F401
from .fix import deform, gravity, langevin, viscous, wall_gran  # noqa: F401
from .fix import pour  # noqa: F401
from .fix import wall_gran_region  # noqa: F401
from .dump import vtk as dump_vtk  # noqa: F401
from .compute import stress_atom, temp_deform  # noqa: F401
from .compute import contact_local  # noqa: F401
from .dump import local as dump_local, vtk_local as dump_vtk_local  # noqa: F401
from .dump import vtk_body as dump_vtk_body  # noqa: F401
from .dump import gsd as dump_gsd  # noqa: F401
from .fix import external  # noqa: F401
from .fix import rigid  # noqa: F401
from .compute import rigid_local  # noqa: F401
from . import create_atoms, delete_atoms, displace_atoms, lattice, replicate, reset_atoms, set_command  # noqa: F401
from .dump import atom as dump_atom, write_dump  # noqa: F401
from .fix import ave_time, halt, print as fix_print  # noqa: F401
from .compute import msd  # noqa: F401
from . import compute_modify  # noqa: F401
from . import pair_modify  # noqa: F401
from .pair import lj_cut  # noqa: F401
