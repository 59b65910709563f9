"""``dump ID group local N file field ...`` — LAMMPS's dump local text format.

Fields: ``index`` (1..number of rows of the frame), ``c_ID`` (a local vector)
and ``c_ID[N]`` (column N of a local array) of local computes such as
``compute contact/local``.  Each frame is

  ITEM: TIMESTEP / ITEM: NUMBER OF ENTRIES / ITEM: BOX BOUNDS ... /
  ITEM: ENTRIES field ...

then one row per entry, gathered from all ranks to rank 0 in rank order.  The
group is not used (the computes choose their rows, as in LAMMPS).  As ``dump
custom``: one file appended frame by frame, or one file per frame with ``*``.
``dump_modify`` takes ``label WORD`` (replaces ENTRIES in both header lines),
``sort off|N|-N`` (rows by column N, ascending or descending), and dump
custom's ``format float|int|line``, ``every``, ``first``; integer-valued
columns (index, ids, types, flags) use the int format.
"""

import numpy as np

from ..errors import DemError
from ..registry import register
from .custom import DumpCustom


@register("dump", "local")
class DumpLocal(DumpCustom):
    def __init__(self, sim, did, group, every, filename, fields):
        if not fields:
            raise DemError("Illegal dump local command: no fields")
        # the base class validates per-atom fields; local ones are checked here
        super().__init__(sim, did, group, every, filename, ["id"])
        self.fields = list(fields)
        self.refs = [None if f == "index" else local_ref(sim, f, "dump local")
                     for f in fields]
        self.isint = [ref is None or ref[0].int_column(ref[1]) for ref in self.refs]
        self.label = "ENTRIES"
        self.sort_column = 0

    def modify(self, args):
        rest = []
        i = 0
        while i < len(args):
            key = args[i]
            if key in ("label", "sort"):
                if i + 1 >= len(args):
                    raise DemError(f"Illegal dump_modify {key}: missing value")
                self._own(key, args[i + 1])
                i += 2
            else:
                rest.append(key)
                i += 1
        if rest:
            super().modify(rest)

    def _own(self, key, val):
        if key == "label":
            self.label = val
            return
        if val == "off":
            self.sort_column = 0
            return
        try:
            col = int(val)
        except ValueError:
            col = 0
        if col == 0 or abs(col) > len(self.fields):
            raise DemError(f"Illegal dump_modify sort {val} for dump local: use off "
                           f"or a column number 1..{len(self.fields)} (-N: descending)")
        self.sort_column = col

    def columns(self):
        """This rank's rows, one column per field (index filled on rank 0)."""
        cache = {}
        cols = []
        for ref in self.refs:
            if ref is None:
                cols.append(None)
                continue
            comp, k = ref
            if comp.id not in cache:
                cache[comp.id] = np.asarray(comp.local(), float)
            data = cache[comp.id]
            cols.append(data if data.ndim == 1 else data[:, k])
        counts = {len(c) for c in cols if c is not None}
        if len(counts) > 1:
            raise DemError("Dump local count is not consistent across input fields")
        n = counts.pop() if counts else 0
        cols = [np.zeros(n) if c is None else c for c in cols]
        return np.stack(cols, axis=1)

    def frame_text(self, step, data):
        if self.sort_column:
            order = np.argsort(data[:, abs(self.sort_column) - 1], kind="stable")
            data = data[order[::-1] if self.sort_column < 0 else order]
        for k, ref in enumerate(self.refs):
            if ref is None:
                data[:, k] = np.arange(1, len(data) + 1)
        # the base class writes the header (box bounds); relabel its counts
        head = super().frame_text(step, data[:0]).splitlines(keepends=True)
        head[2] = f"ITEM: NUMBER OF {self.label}\n"
        head[3] = f"{len(data)}\n"
        head[-1] = f"ITEM: {self.label} " + " ".join(self.fields) + "\n"
        fmt = self.format_line or " ".join(
            self.format_int if k else self.format_float for k in self.isint)
        try:
            rows = [fmt % tuple(int(v) if k else v for v, k in zip(row, self.isint))
                    for row in data.tolist()]
        except (TypeError, ValueError):
            raise DemError(f"Invalid dump_modify format '{fmt}'")
        return "".join(head) + "".join(r + "\n" for r in rows)


def local_ref(sim, field, what):
    """(compute, 0-based column) of a ``c_ID`` / ``c_ID[N]`` field of local data."""
    if not field.startswith("c_"):
        raise DemError(f"Invalid attribute {field} in {what} command (use index, "
                       "c_ID or c_ID[N] of a local compute)")
    name, idx = field[2:], None
    if name.endswith("]") and "[" in name:
        name, inner = name[:-1].split("[", 1)
        try:
            idx = int(inner)
        except ValueError:
            raise DemError(f"Invalid attribute {field} in {what} command")
    comp = local_compute(sim, name, what)
    ncols = comp.size_local_cols
    if idx is None:
        if ncols:
            raise DemError(f"{what.capitalize()} compute {name} computes an array: "
                           f"use c_{name}[N], N = 1..{ncols}")
        return comp, 0
    if ncols == 0 or not 1 <= idx <= ncols:
        raise DemError(f"{what.capitalize()} compute {name} vector is accessed "
                       "out-of-range")
    return comp, idx - 1


def local_compute(sim, name, what):
    """The local compute ``name`` (an error if missing or not local)."""
    if name not in sim.modify.computes:
        raise DemError(f"Could not find {what} compute ID {name}")
    comp = sim.modify.computes[name]
    if not comp.local_flag:
        raise DemError(f"{what.capitalize()} compute {name} does not compute local "
                       "info")
    return comp
