"""``dump ID group custom N file fields...`` — LAMMPS text dump format.

Frames are gathered to rank 0 and written with one write call each; a file
name containing ``*`` gets one file per frame (the step replaces ``*``),
written to a temporary name and renamed, so no reader sees half a frame file.

A single file is appended to, one frame per write; a run killed in the middle
of a write can leave a partial last frame.  ``dump_modify append yes`` (as in
LAMMPS, the file is appended to rather than replaced) therefore first cuts the
file after its last complete frame older than the current step: a run
restarted from a checkpoint after a crash continues the dump as if it had
never stopped (no partial frame, no frame written twice).
"""

import mmap
import os

import numpy as np

from ..errors import DemError
from ..files import write_atomic
from ..registry import register
from .base import Dump

INT_FIELDS = ("id", "type", "mol", "ix", "iy", "iz")
ATOM_FIELDS = ("id", "type", "mol", "mass", "radius", "x", "y", "z", "xu", "yu",
               "ix", "iy", "iz", "vx", "vy", "vz", "fx", "fy", "fz", "tqx", "tqy",
               "tqz", "omegax", "omegay", "omegaz", "length", "theta", "end1x",
               "end1y", "end2x", "end2y")


@register("dump", "custom")
class DumpCustom(Dump):
    def __init__(self, sim, did, group, every, filename, fields):
        if not fields:
            raise DemError("Illegal dump custom command: no fields")
        for f in fields:
            if f not in ATOM_FIELDS and f[:2] not in ("c_", "v_"):
                raise DemError(f"Invalid attribute {f} in dump custom command")
        super().__init__(sim, did, group, every, filename)
        self.fields = list(fields)
        self.sort = False
        self.format_float = "%g"
        self.format_int = "%d"
        self.format_line = None
        self.append = False
        self.fh = None
        self.multifile = "*" in filename

    def modify(self, args):
        i = 0
        while i < len(args):
            key = args[i]
            val = args[i + 1] if i + 1 < len(args) else None
            if val is None:
                raise DemError(f"Illegal dump_modify {key}: missing value")
            if key == "sort":
                if val not in ("id", "off"):
                    raise DemError("dump_modify sort supports id or off")
                self.sort = val == "id"
            elif key == "format":
                if val == "none":
                    self.format_float, self.format_int, self.format_line = \
                        "%g", "%d", None
                elif val in ("float", "int", "line") and i + 2 < len(args):
                    setattr(self, "format_" + val, args[i + 2])
                    i += 1
                else:
                    raise DemError("Illegal dump_modify format: use float, int or line")
            elif key == "every":
                try:
                    self.every = int(val)
                except ValueError:
                    raise DemError(f"Illegal dump_modify every {val}")
                if self.every <= 0:
                    raise DemError("Illegal dump_modify every: must be > 0")
            elif key == "first":
                if val not in ("yes", "no"):
                    raise DemError("Illegal dump_modify first value")
                self.first = val == "yes"
            elif key == "append":
                if val not in ("yes", "no"):
                    raise DemError("Illegal dump_modify append value: use yes or no")
                self.append = val == "yes"
            elif key in ("flush", "pad", "delay"):
                pass
            else:
                raise DemError(f"Illegal dump_modify keyword {key}")
            i += 2

    # ---- schedule ----------------------------------------------------------
    # ---- values --------------------------------------------------------------
    def columns(self):
        """Per-atom values of owned group members, one column per field."""
        sim = self.sim
        atom = sim.atom
        n = atom.nlocal
        sel = (atom.mask[:n] & self.groupbit) != 0
        cols = []
        for f in self.fields:
            if f in ("z", "vz", "fz", "tqx", "tqy", "omegax", "omegay", "iz"):
                col = np.zeros(n)
            elif f in ("xu", "yu"):
                d = 0 if f == "xu" else 1
                col = sim.domain.unmap(atom.x[:n], atom.image[:n])[:, d]
            elif f in ("ix", "iy"):
                col = atom.image[:n, 0 if f == "ix" else 1].astype(float)
            elif f.startswith("c_"):
                col = self._compute_column(f)
            elif f.startswith("v_"):
                col = sim.variable.compute_atom(f[2:])
            else:
                col = atom.peratom(f)
            cols.append(np.asarray(col, float)[sel])
        return np.stack(cols, axis=1) if cols else np.zeros((0, 0))

    def _compute_column(self, f):
        name, idx = f[2:], None
        if name.endswith("]"):
            name, inner = name[:-1].split("[", 1)
            idx = int(inner)
        data = self.sim.modify.get_compute(name).peratom()
        if data.ndim == 2:
            if idx is None or not 1 <= idx <= data.shape[1]:
                raise DemError(f"Dump custom {f}: needs a valid column index")
            return data[:, idx - 1]
        return data

    def gather(self):
        sim = self.sim
        local = self.columns()
        counts = sim.world.gather(len(local))
        width = local.shape[1]          # the fields, plus any a subclass adds
        if sim.me == 0:
            total = np.empty((sum(counts), width))
            sim.world.Gatherv(np.ascontiguousarray(local),
                              [total, np.array(counts) * width])
            return total
        sim.world.Gatherv(np.ascontiguousarray(local), None)
        return None

    # ---- writing ----------------------------------------------------------------
    def write(self):
        sim = self.sim
        step = sim.update.ntimestep
        self.last_step = step
        data = self.gather()
        if sim.me != 0:
            return
        if self.sort and "id" in self.fields:
            data = data[np.argsort(data[:, self.fields.index("id")], kind="stable")]
        text = self.frame_text(step, data)
        if self.multifile:
            path = self.filename.replace("*", str(step))
            try:
                write_atomic(path, text)
            except OSError as exc:
                raise DemError(f"Cannot write dump file {path}: {exc.strerror}",
                               collective=False)
            return
        try:
            if self.fh is None:
                self.fh = self._open(step)
            self.fh.write(text)
            self.fh.flush()
        except OSError as exc:
            self._discard()
            raise DemError(f"Cannot write dump file {self.filename}: {exc.strerror}",
                           collective=False)

    def _open(self, step):
        if not (self.append and os.path.exists(self.filename)):
            return open(self.filename, "w")
        size = os.path.getsize(self.filename)
        keep = complete_frames_before(self.filename, step)
        if keep < size:
            os.truncate(self.filename, keep)
            self.sim.message(f"  dump {self.id}: {self.filename} cut after its last "
                             f"complete frame before step {step} ({size - keep} "
                             "bytes removed)")
        return open(self.filename, "a")

    def frame_text(self, step, data):
        dom = self.sim.domain
        b = dom.boundary
        bounds = " ".join("".join(x) for x in b)
        if dom.triclinic:       # bounding box of the parallelogram + tilts
            xy = dom.xy
            box = [f"ITEM: BOX BOUNDS xy xz yz {bounds}\n",
                   f"{dom.boxlo[0] + min(0.0, xy):.16e} "
                   f"{dom.boxhi[0] + max(0.0, xy):.16e} {xy:.16e}\n",
                   f"{dom.boxlo[1]:.16e} {dom.boxhi[1]:.16e} {0.0:.16e}\n",
                   f"{dom.zlo:.16e} {dom.zhi:.16e} {0.0:.16e}\n"]
        else:
            box = [f"ITEM: BOX BOUNDS {bounds}\n",
                   f"{dom.boxlo[0]:.16e} {dom.boxhi[0]:.16e}\n",
                   f"{dom.boxlo[1]:.16e} {dom.boxhi[1]:.16e}\n",
                   f"{dom.zlo:.16e} {dom.zhi:.16e}\n"]
        head = [f"ITEM: TIMESTEP\n{step}\n", f"ITEM: NUMBER OF ATOMS\n{len(data)}\n",
                *box,
                "ITEM: ATOMS " + " ".join(self.fields) + "\n"]
        if self.format_line:
            fmt = self.format_line
        else:
            fmt = " ".join(self.format_int if f in INT_FIELDS else self.format_float
                           for f in self.fields)
        isint = [f in INT_FIELDS for f in self.fields]
        try:
            rows = [fmt % tuple(int(v) if k else v for v, k in zip(row, isint))
                    for row in data.tolist()]
        except (TypeError, ValueError):
            raise DemError(f"Invalid dump_modify format '{fmt}'")
        return "".join(head) + "".join(r + "\n" for r in rows)

    def _discard(self):
        """Drop a handle whose buffer cannot be written (the error is reported
        once; closing would try to flush it again)."""
        fh, self.fh = self.fh, None
        if fh is not None:
            try:
                fh.close()
            except OSError:
                pass

    def close(self):
        if self.fh is not None:
            self.fh.close()
            self.fh = None


FRAME = b"ITEM: TIMESTEP\n"


def complete_frames_before(path, step):
    """Byte length of the leading complete frames of a LAMMPS text dump
    (``dump custom`` or ``dump local``) whose timestep is below ``step``."""
    with open(path, "rb") as fh:
        if os.fstat(fh.fileno()).st_size == 0:
            return 0
        with mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as mm:
            keep = 0
            while mm.find(FRAME, keep) == keep:
                nxt = mm.find(FRAME, keep + len(FRAME))
                end = len(mm) if nxt < 0 else nxt
                if not _complete(mm[keep:end], step):
                    break
                keep = end
            return keep


def _complete(frame, step):
    """A frame of a timestep below ``step`` with all the rows its header counts."""
    head = frame.split(b"\n", 12)
    try:
        if int(head[1]) >= step:
            return False
        k = next(i for i, ln in enumerate(head) if ln.startswith(b"ITEM: NUMBER OF"))
        rows = int(head[k + 1])
        last = next(i for i, ln in enumerate(head)
                    if ln.startswith((b"ITEM: ATOMS", b"ITEM: ENTRIES")))
    except (ValueError, IndexError, StopIteration):
        return False
    return frame.endswith(b"\n") and frame.count(b"\n") == last + 1 + rows
