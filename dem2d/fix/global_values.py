"""``c_ID``, ``c_ID[i]``, ``f_ID``, ``f_ID[i]``, ``v_name`` references to global values.

Shared by fixes that sample global quantities (``fix ave/time``): each
reference is parsed once, checked against what the compute or fix provides,
and read on demand, with LAMMPS's extensive flag of the value it names.
"""

import re

from ..errors import DemError

_REF = re.compile(r"^([cfv])_([A-Za-z0-9_\-]+)(?:\[(\d+)\])?$")


def is_reference(word):
    return word[:2] in ("c_", "f_", "v_")


class GlobalValue:
    """One reference; ``value()`` is the scalar, ``column()`` the whole vector."""

    def __init__(self, sim, word, command):
        m = _REF.match(word)
        if not m:
            raise DemError(f"Illegal {command} command: invalid value {word}")
        self.sim, self.word, self.command = sim, word, command
        self.kind, self.id = m.group(1), m.group(2)
        self.index = int(m.group(3)) if m.group(3) else 0
        if self.kind == "v" and self.index:
            raise DemError(f"{command}: vector-style variable {word} is not supported")

    def source(self):
        sim = self.sim
        if self.kind == "c":
            if self.id not in sim.modify.computes:
                raise DemError(f"Compute ID {self.id} for {self.command} does not exist")
            return sim.modify.computes[self.id]
        if self.kind == "f":
            if self.id not in sim.modify.fixes:
                raise DemError(f"Fix ID {self.id} for {self.command} does not exist")
            return sim.modify.fixes[self.id]
        if not sim.variable.exists(self.id):
            raise DemError(f"Variable name {self.id} for {self.command} does not exist")
        return None

    def check_scalar(self):
        src = self.source()
        if src is None:
            if self.sim.variable.is_atom_style(self.id):
                raise DemError(f"{self.command} variable {self.id} is not equal-style")
            return
        if self.kind == "c" and not (src.vector_flag if self.index else src.scalar_flag):
            kind = "vector" if self.index else "scalar"
            raise DemError(f"{self.command} compute {self.id} does not calculate a {kind}")

    def check_vector(self):
        src = self.source()
        if src is None:
            raise DemError(f"{self.command} cannot use variable with vector mode")
        if self.index:
            raise DemError(f"{self.command} compute {self.id} does not calculate an array")
        if self.kind == "c" and not src.vector_flag:
            raise DemError(f"{self.command} compute {self.id} does not calculate a vector")

    @property
    def extensive(self):
        src = self.source()
        if src is None:
            return False
        if self.index:
            extlist = getattr(src, "extlist", None)
            if extlist is not None:
                return bool(extlist[self.index - 1])
            return bool(getattr(src, "extvector", getattr(src, "extensive", False)))
        return bool(getattr(src, "extensive", False))

    def value(self):
        src = self.source()
        if src is None:
            return float(self.sim.variable.compute_equal(self.id))
        if self.index:
            vec = src.vector()
            if self.index > len(vec):
                raise DemError(f"{self.command} value {self.word} is out of range")
            return float(vec[self.index - 1])
        return float(src.scalar())

    def column(self):
        return [float(v) for v in self.source().vector()]
