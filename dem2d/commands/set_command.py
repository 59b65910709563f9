"""``set atom|type|mol|group|region ID keyword value ...`` — LAMMPS's set, atom style line.

Atoms are selected once, then each keyword acts on every selected atom in
turn, as LAMMPS does:

* ``type T``, ``type/fraction T f seed`` (an atom changes when the Park
  generator seeded from (seed, x, y, z) draws <= f, so the choice does not
  depend on the rank that owns it), ``mol M``;
* ``x``, ``y``, ``vx``, ``vy``, ``omega wx wy wz``, ``image ix iy iz``
  (NULL keeps a flag); z components other than 0 are refused (2D);
* ``mass m``; ``density rho`` and ``density/disc rho`` compute the mass as
  LAMMPS does: a particle with a radius (points: 0.5 by default; rods: half
  their length) gets 4/3 pi r^3 rho (pi r^2 rho for /disc), anything else rho;
* ``length L`` (L > 0 turns a point into a rod along x; 0 turns a rod into a
  point of diameter 1; the mass is unchanged), ``theta deg`` (rods only),
  ``theta/random seed`` (2 pi times a per-atom Park draw).

Every numeric value may be ``v_name`` of an atom-style variable.  Other
LAMMPS keywords are refused by name.
"""

import math

import numpy as np

from ..args import Args, integer, variable_name
from .build import clear_ghosts, wrap_and_migrate
from ..errors import DemError
from ..random_park import RanPark
from ..registry import register

REFUSED = ("diameter", "shape", "quat", "quat/random", "tri", "angmom", "charge",
           "dipole", "dipole/random", "type/ratio", "type/subset", "volume",
           "bond", "angle", "dihedral", "improper", "spin", "spin/atom",
           "temperature", "cc")


def _bounds(word, nmax, what):
    """LAMMPS's ``utils::bounds``: N, *, *N, M*, M*N -> (lo, hi)."""
    if "*" not in word:
        v = integer(word, what, "set")
        return v, v
    left, right = word.split("*", 1)
    lo = integer(left, what, "set") if left else 1
    hi = integer(right, what, "set") if right else nmax
    return lo, hi


def _select(sim, style, ident):
    atom = sim.atom
    n = atom.nlocal
    if style in ("atom", "mol", "type"):
        nmax = atom.ntypes if style == "type" else 2**62
        lo, hi = _bounds(ident, nmax, f"{style} range")
        field = {"atom": atom.tag, "mol": atom.molecule, "type": atom.type}[style][:n]
        return (field >= lo) & (field <= hi)
    if style == "group":
        if ident not in sim.group.names:
            raise DemError(f"Could not find set group ID {ident}")
        return (atom.mask[:n] & sim.group.bitmask(ident)) != 0
    if style == "region":
        region = sim.domain.regions.get(ident)
        if region is None:
            raise DemError(f"Set region {ident} does not exist")
        return region.match(atom.x[:n])
    raise DemError(f"Unknown set or fix set command style: {style}")


class _Values:
    """Numbers or per-atom variable values, read at the time of their action."""

    def __init__(self, sim, a, what, count=1, null=False):
        self.sim = sim
        self.items = []
        for _ in range(count):
            w = a.peek()
            name = variable_name(w) if w is not None else None
            if null and w == "NULL":
                a.word(what)
                self.items.append(None)
            elif name is not None:
                a.word(what)
                if not sim.variable.is_atom_style(name):
                    raise DemError(f"Variable {w} for set command is invalid style")
                self.items.append(("v", name))
            else:
                self.items.append(a.number(what))

    def get(self, k, sel):
        item = self.items[k]
        if isinstance(item, tuple):
            return self.sim.variable.compute_atom(item[1])[sel]
        return item


@register("command", "set")
def set_command(sim, args):
    if not sim.domain.box_exist:
        raise DemError("Set command before simulation box is defined")
    if sim.atom.count_global() == 0:
        raise DemError("Set command on system without atoms")
    if len(args) < 4:
        raise DemError("Illegal set command: need at least four arguments")
    a = Args(args, "set")
    style, ident = a.word("style"), a.word("ID")
    actions = []
    while a.more():
        key = a.word("keyword")
        actions.append((key, _parse(sim, a, key)))
    clear_ghosts(sim)
    sel = np.flatnonzero(_select(sim, style, ident))
    sim.message("Setting atom values ...")
    moved = False
    for key, vals in actions:
        count = _invoke(sim, key, vals, sel)
        moved |= key in ("x", "y")
        total = int(sim.world.allreduce(len(sel) if count is None else count))
        sim.message(f"  {total} settings made for {key}")
    if moved:
        wrap_and_migrate(sim, "set")


def _parse(sim, a, key):
    dom = sim.domain
    if key in ("type", "mol", "x", "y", "z", "vx", "vy", "vz", "mass", "density",
               "density/disc", "length", "theta"):
        vals = _Values(sim, a, key)
        v = vals.items[0]
        if not isinstance(v, tuple):
            if key == "type" and not (v == int(v) and 1 <= v <= sim.atom.ntypes):
                raise DemError("Invalid atom type in set command")
            if key == "mol" and not (v == int(v) and v >= 0):
                raise DemError("Invalid molecule ID in set command")
            if key == "mass" and v <= 0.0:
                raise DemError("Invalid mass in set command")
            if key.startswith("density") and v <= 0.0:
                raise DemError("Invalid density in set command")
            if key == "length" and v < 0.0:
                raise DemError("Invalid length in set command")
            if key in ("z", "vz") and v != 0.0:
                raise a.error(f"a non-zero '{key}' is not supported by dem2d (2D)")
        return vals
    if key == "omega":
        vals = _Values(sim, a, key, 3)
        if any(not isinstance(v, tuple) and v != 0.0 for v in vals.items[:2]):
            raise a.error("omega x and y components must be 0 in dem2d (2D)")
        return vals
    if key == "image":
        vals = _Values(sim, a, key, 3, null=True)
        for d, v in enumerate(vals.items):
            if isinstance(v, float) and v != int(v):
                raise a.error(f"expected an integer image flag, got {v:g}")
            if d < 2 and v is not None and v != 0 and not dom.periodicity[d]:
                raise DemError("Cannot set non-zero image flag for non-periodic dimension")
        if vals.items[2] not in (None, 0.0):
            raise a.error("a non-zero z image flag is not supported by dem2d (2D)")
        return vals
    if key == "type/fraction":
        t = a.integer("type")
        if not 1 <= t <= sim.atom.ntypes:
            raise DemError("Invalid atom type in set command")
        f = a.number("fraction")
        if not 0.0 <= f <= 1.0:
            raise DemError("Invalid fraction in set command")
        seed = a.integer("seed")
        if seed <= 0:
            raise DemError("Invalid random number seed in set command")
        return (t, f, seed)
    if key == "theta/random":
        seed = a.integer("seed")
        if seed <= 0:
            raise DemError("Invalid random number seed in set command")
        return seed
    if key in REFUSED:
        raise a.error(f"keyword '{key}' is not supported by dem2d (atom style line, 2D)")
    raise DemError(f"Unrecognized set or fix set command keyword {key}")


def _per_atom_draws(sim, seed, sel):
    """One Park draw per selected atom, seeded from (seed, x, y, 0) as LAMMPS."""
    rng = RanPark(1)
    out = np.empty(len(sel))
    for k, i in enumerate(sel):
        x, y = sim.atom.x[i]
        rng.reset(seed, (float(x), float(y), 0.0))
        out[k] = rng.uniform()
    return out


def _invoke(sim, key, vals, sel):
    """Apply one action; returns the count LAMMPS reports when it is not the selection."""
    atom, avec = sim.atom, sim.atom.avec
    if key == "type/fraction":
        t, f, seed = vals
        hit = sel[_per_atom_draws(sim, seed, sel) <= f]
        atom.type[hit] = t
        return len(hit)
    if key == "theta/random":
        lines = atom.line[sel]
        if np.any(lines < 0):
            raise DemError("Cannot set theta for atom that is not a line")
        avec.theta[lines] = 2.0 * math.pi * _per_atom_draws(sim, vals, sel)
        return None
    v = vals.get(0, sel)
    if key in ("type", "mol"):
        arr = np.broadcast_to(np.asarray(v), sel.shape)
        bad = (arr < 1) | (arr > atom.ntypes) if key == "type" else arr < 0
        if np.any(bad):
            raise DemError("Invalid atom type in set command" if key == "type"
                           else "Invalid molecule ID in set command")
        (atom.type if key == "type" else atom.molecule)[sel] = arr.astype(np.int64)
    elif key in ("x", "y"):
        atom.x[sel, "xy".index(key)] = v
    elif key in ("vx", "vy"):
        atom.v[sel, 1 if key == "vy" else 0] = v
    elif key in ("z", "vz"):
        if np.any(np.asarray(v) != 0.0):
            raise DemError(f"set {key}: a non-zero value is not supported by dem2d (2D)")
    elif key == "omega":
        if np.any(np.asarray(vals.get(0, sel)) != 0) or np.any(
                np.asarray(vals.get(1, sel)) != 0):
            raise DemError("set omega: x and y components must be 0 in dem2d (2D)")
        atom.omega[sel] = vals.get(2, sel)
    elif key == "image":
        for d in range(2):
            if vals.items[d] is not None:
                atom.image[sel, d] = np.asarray(vals.get(d, sel)).astype(np.int64)
    elif key == "mass":
        if np.any(np.asarray(v) < 0.0):
            raise DemError("Invalid mass in set command")
        atom.rmass[sel] = v
    elif key in ("density", "density/disc"):
        v = np.broadcast_to(np.asarray(v, float), sel.shape)
        if np.any(v <= 0.0):
            raise DemError("Invalid density in set command")
        r = atom.radius[sel]
        ball = math.pi * r * r if key == "density/disc" else 4.0 * math.pi / 3.0 * r ** 3
        lines = atom.line[sel]
        length = np.where(lines >= 0, avec.length[np.maximum(lines, 0)], 0.0)
        atom.rmass[sel] = np.where(r > 0.0, ball * v, np.where(lines >= 0, length * v, v))
    elif key == "length":
        v = np.broadcast_to(np.asarray(v, float), sel.shape)
        if np.any(v < 0.0):
            raise DemError("Invalid length in set command")
        avec.set_length(sel, v)
    elif key == "theta":
        lines = atom.line[sel]
        if np.any(lines < 0):
            raise DemError("Cannot set theta for atom which is not a line")
        avec.theta[lines] = np.radians(v) if not isinstance(vals.items[0], tuple) else v
    return None
