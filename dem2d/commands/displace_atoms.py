"""``displace_atoms group STYLE args [units box|lattice]`` — LAMMPS's displace_atoms.

Styles ``move dx dy dz``, ``ramp ddim dlo dhi dim clo chi``, ``random dx dy dz
seed``, ``rotate Px Py Pz Rx Ry Rz theta``; distances in lattice spacings by
default.  ``move`` shifts every atom of the group; ``ramp`` shifts along ddim
by dlo + f (dhi - dlo), f = (x_dim - clo) / (chi - clo) clipped to [0, 1];
``random`` shifts each by d * (2u - 1) per component, u from the Park generator seeded from
(seed, x, y, z) so the result does not depend on the owning rank; ``rotate``
unwraps the centres with their image flags, turns them by theta degrees about
P around the z axis (2D: the axis must be along z) and adds theta to each
rod's orientation (modulo 2 pi; +theta even for an axis along -z, as LAMMPS).  Centres are then wrapped back into
periodic boxes (image flags updated) and moved to their owners; an atom
leaving a non-periodic box is an error (``Lost atoms``).
"""

import math

import numpy as np

from ..args import Args
from .build import clear_ghosts, wrap_and_migrate
from ..errors import DemError
from .lattice import spacing
from ..random_park import RanPark
from ..registry import register


@register("command", "displace_atoms")
def displace_atoms(sim, args):
    if not sim.domain.box_exist:
        raise DemError("Displace_atoms command before simulation box is defined")
    a = Args(args, "displace_atoms")
    bit = sim.group.bitmask(a.word("group ID"))
    style = a.word("style")
    if style == "move":
        vals = [a.number(w) for w in ("dx", "dy", "dz")]
    elif style == "random":
        vals = [a.number(w) for w in ("dx", "dy", "dz")] + [a.integer("seed")]
        if vals[3] <= 0:
            raise DemError("Illegal displace_atoms random command: seed must be > 0")
    elif style == "rotate":
        vals = [a.number(w) for w in ("Px", "Py", "Pz", "Rx", "Ry", "Rz", "theta")]
        if vals[3] != 0.0 or vals[4] != 0.0 or vals[5] == 0.0:
            raise DemError("Invalid displace_atoms rotate axis for 2d")
    elif style == "ramp":
        vals = [a.choice("ddim", ("x", "y", "z")), a.number("dlo"), a.number("dhi"),
                a.choice("dim", ("x", "y", "z")), a.number("clo"), a.number("chi")]
        if vals[0] == "z" or vals[3] == "z":
            raise a.error("z ramps are not supported by dem2d (2D)")
    else:
        raise a.error(f"unknown style '{style}'")
    scaled = True
    while a.more():
        key = a.word("keyword")
        if key == "units":
            scaled = a.choice("units", ("box", "lattice")) == "lattice"
        elif key == "exact":
            raise a.error("keyword 'exact' is not supported by dem2d")
        else:
            a.unknown(key)
    if style in ("move", "random") and vals[2] != 0.0:
        raise a.error("a non-zero dz is not supported by dem2d (2D)")
    xl = spacing(sim) if scaled else (1.0, 1.0, 1.0)
    sim.message("Displacing atoms ...")
    clear_ghosts(sim)
    atom = sim.atom
    n = atom.nlocal
    sel = np.flatnonzero(atom.mask[:n] & bit)
    if style == "move":
        atom.x[sel, 0] += vals[0] * xl[0]
        atom.x[sel, 1] += vals[1] * xl[1]
    elif style == "random":
        rng = RanPark(1)
        dx, dy = vals[0] * xl[0], vals[1] * xl[1]
        for i in sel.tolist():     # one command, not a per-step path
            rng.reset(vals[3], (float(atom.x[i, 0]), float(atom.x[i, 1]), 0.0))
            atom.x[i, 0] += dx * 2.0 * (rng.uniform() - 0.5)
            atom.x[i, 1] += dy * 2.0 * (rng.uniform() - 0.5)
    elif style == "ramp":
        d, c = "xy".index(vals[0]), "xy".index(vals[3])
        dlo, dhi = vals[1] * xl[d], vals[2] * xl[d]
        clo, chi = vals[4] * xl[c], vals[5] * xl[c]
        frac = np.clip((atom.x[sel, c] - clo) / (chi - clo), 0.0, 1.0)
        atom.x[sel, d] += dlo + frac * (dhi - dlo)
    else:
        _rotate(sim, sel, vals[0] * xl[0], vals[1] * xl[1], vals[5], vals[6])
    wrap_and_migrate(sim, "displace_atoms")


def _rotate(sim, sel, px, py, rz, degrees):
    atom, avec = sim.atom, sim.atom.avec
    angle = math.radians(degrees) * (1.0 if rz > 0 else -1.0)
    x = sim.domain.unmap(atom.x[sel], atom.image[sel])
    atom.image[sel] = 0
    dx, dy = x[:, 0] - px, x[:, 1] - py
    c, s = math.cos(angle), math.sin(angle)
    atom.x[sel, 0] = px + 0.0 + (dx * c - dy * s)
    atom.x[sel, 1] = py + 0.0 + (dy * c + dx * s)
    lines = atom.line[sel]
    lines = lines[lines >= 0]
    # LAMMPS adds +theta to rod angles whatever the axis sign (Rz < 0 turns the
    # centres the other way); kept so scripts give LAMMPS's rods
    avec.theta[lines] = np.fmod(avec.theta[lines] + math.radians(degrees), 2.0 * math.pi)
