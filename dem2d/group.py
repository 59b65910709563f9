"""Named groups as mask bits (LAMMPS's Group); ``all`` is bit 0."""

import numpy as np

from .errors import DemError

MAX_GROUP = 32   # including all, as LAMMPS


def _bit(index):
    """The mask bit of group ``index`` as a signed 32-bit value (group 31 is
    the sign bit of the int32 mask array, as in LAMMPS)."""
    return (1 << index) - (1 << 32 if index == 31 else 0)


class Group:
    def __init__(self, sim):
        self.sim = sim
        self.names = ["all"]

    def find(self, name):
        if name not in self.names:
            raise DemError(f"Could not find group ID {name}")
        return self.names.index(name)

    def bitmask(self, name):
        return _bit(self.find(name))

    def _bit_for(self, name):
        if name not in self.names:
            if len(self.names) == MAX_GROUP:
                raise DemError(f"Too many groups (max {MAX_GROUP})")
            self.names.append(name)
        return _bit(self.names.index(name))

    def command(self, args):
        sim = self.sim
        sim.require_box("Group")
        if len(args) < 2:
            raise DemError("Illegal group command")
        name, style, vals = args[0], args[1], args[2:]
        atom = sim.atom
        n = atom.nlocal
        if style == "delete":
            if name == "all":
                raise DemError("Cannot delete group all")
            bit = self.bitmask(name)
            atom.mask[:n] &= ~bit
            self.names[self.names.index(name)] = None
            return
        if name == "all":
            raise DemError("Cannot change group all")
        selected = self._select(style, vals, n)
        bit = self._bit_for(name)
        if style == "clear":
            atom.mask[:n] &= ~bit
        else:
            atom.mask[:n][selected] |= bit
        count = self.count(name)
        sim.message(f"{count} atoms in group {name}")

    def _select(self, style, vals, n):
        atom = self.sim.atom
        if style in ("type", "id", "molecule"):
            field = {"type": atom.type, "id": atom.tag, "molecule": atom.molecule}[style]
            return select_values(field[:n], vals, style)
        if style == "region":
            if len(vals) != 1:
                raise DemError("Illegal group region command")
            region = self.sim.domain.regions.get(vals[0])
            if region is None:
                raise DemError(f"Group region ID {vals[0]} does not exist")
            return region.match(atom.x[:n])
        if style in ("union", "intersect", "subtract"):
            if not vals:
                raise DemError(f"Illegal group {style} command")
            masks = [(atom.mask[:n] & self.bitmask(g)) != 0 for g in vals]
            if style == "union":
                return np.logical_or.reduce(masks)
            if style == "intersect":
                return np.logical_and.reduce(masks)
            sel = masks[0].copy()
            for m in masks[1:]:
                sel &= ~m
            return sel
        if style in ("empty", "clear"):
            return np.zeros(n, bool)
        raise DemError(f"Illegal group style {style}")

    def count(self, name):
        atom = self.sim.atom
        bit = self.bitmask(name)
        local = int(np.count_nonzero(atom.mask[: atom.nlocal] & bit))
        return int(self.sim.world.allreduce(local))

    def mass(self, name):
        atom = self.sim.atom
        sel = (atom.mask[: atom.nlocal] & self.bitmask(name)) != 0
        return float(self.sim.world.allreduce(float(atom.rmass[: atom.nlocal][sel].sum())))


def select_values(field, vals, style):
    """LAMMPS group value syntax: list of N or M:N[:S], or ``<``/``<>`` forms."""
    if not vals:
        raise DemError(f"Illegal group {style} command: no values")

    def num(w):
        try:
            return int(w)
        except ValueError:
            raise DemError(f"Illegal group {style} value {w}")

    ops = {"<": np.less, "<=": np.less_equal, ">": np.greater,
           ">=": np.greater_equal, "==": np.equal, "!=": np.not_equal}
    if vals[0] in ops:
        if len(vals) != 2:
            raise DemError(f"Illegal group {style} command")
        return ops[vals[0]](field, num(vals[1]))
    if vals[0] == "<>":
        if len(vals) != 3:
            raise DemError(f"Illegal group {style} command")
        return (field >= num(vals[1])) & (field <= num(vals[2]))
    sel = np.zeros(len(field), bool)
    for w in vals:
        parts = w.split(":")
        if len(parts) == 1:
            sel |= field == num(parts[0])
        elif len(parts) in (2, 3):
            lo, hi = num(parts[0]), num(parts[1])
            step = num(parts[2]) if len(parts) == 3 else 1
            if step <= 0:
                raise DemError(f"Illegal group {style} range {w}")
            sel |= (field >= lo) & (field <= hi) & ((field - lo) % step == 0)
        else:
            raise DemError(f"Illegal group {style} value {w}")
    return sel
