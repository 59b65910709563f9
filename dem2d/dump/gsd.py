"""``dump ID group gsd N FILE.gsd`` — HOOMD-schema GSD trajectories (OVITO, freud, HOOMD).

One frame per dump step, written through the ``gsd`` package, rows sorted by
atom ID.  The frame holds what ``gsd.hoomd`` defines for rigid particles:

* ``configuration/step``; ``configuration/box`` = [Lx, Ly, 0, xy/Ly, 0, 0]
  (HOOMD's tilt is a factor, Lz = 0 makes the box 2D) and ``dimensions`` = 2;
* ``particles/position`` (the centre relative to the box centre, as HOOMD
  boxes are centred on the origin; wrapped into the box with ``image``
  adjusted), ``orientation`` (unit quaternion (cos θ/2, 0, 0, sin θ/2): the rod
  axis is the body x axis turned by θ about z), ``velocity``, ``angmom``
  (HOOMD's quaternion form P = 2 q ⊗ (0, 0, 0, I ω)), ``mass``,
  ``moment_inertia`` (0, I, I) with I = m l²/12, ``image``, ``typeid``
  (LAMMPS type − 1) and ``types`` (the type numbers as names);
* ``particles/type_shapes``: each type as a 2D spherocylinder (stadium) of its
  rods' length and thickness (``Polygon`` of four vertices, a rectangle of
  half-width d/2000, rounded by d/2 − d/2000: OVITO draws polygons of at least
  three vertices, and its two-vertex shape is a spherocylinder along body z,
  which a rotation about z cannot turn).  Thickness is the granular type
  thickness or the ``line/lj`` sub-particle size; without a pair style it is
  unknown and the shape is ``{}``.  A type whose rods differ in length is drawn
  with their mean length (warned once); per-rod values are logged;
* ``log/particles/id``, ``mol``, ``length``, ``omegaz``: per-rod values that
  OVITO loads as particle properties.

Each frame is flushed when written, so a run killed between frames leaves a
file with every earlier frame.  ``dump_modify append yes`` keeps the frames of
an existing file before the current step (copied chunk by chunk into a new file
that replaces the old one), so a run restarted from a checkpoint after a crash
continues the trajectory as if it had never stopped.
"""

import os

import numpy as np

from ..errors import DemError
from ..files import remove_quietly, temporary_name
from ..registry import register
from .custom import DumpCustom
from .vtk import type_thickness

FIELDS = ("id", "type", "mol", "x", "y", "ix", "iy", "vx", "vy", "omegaz", "theta",
          "length", "mass")
SLIM = 1.0e-3          # half-width of the shape's rectangle / rounding radius


@register("dump", "gsd")
class DumpGSD(DumpCustom):
    def __init__(self, sim, did, group, every, filename, args):
        if args:
            raise DemError("Illegal dump gsd command: no fields are given "
                           "(the GSD particle data is fixed)")
        if "*" in filename:
            raise DemError("Dump gsd writes one file: no '*' in its name")
        super().__init__(sim, did, group, every, filename, list(FIELDS))
        self.trajectory = None
        self.warned = set()

    def modify(self, args):
        for key in args[::2]:
            if key not in ("every", "first", "append"):
                raise DemError(f"Illegal dump_modify keyword {key} for dump gsd "
                               "(it takes every, first, append)")
        super().modify(args)

    # ---- writing ----------------------------------------------------------------
    def write(self):
        sim = self.sim
        step = sim.update.ntimestep
        self.last_step = step
        data = self.gather()
        if sim.me != 0:
            return
        data = data[np.argsort(data[:, 0], kind="stable")]
        frame = self.frame(step, data)
        try:
            if self.trajectory is None:
                self.trajectory = self._open(step)
            self.trajectory.append(frame)
            self.trajectory.flush()
        except (OSError, RuntimeError) as exc:
            self.close_quietly()
            raise DemError(f"Cannot write dump file {self.filename}: {exc}",
                           collective=False)

    def _open(self, step):
        import gsd.hoomd
        if self.append and os.path.exists(self.filename):
            kept = keep_frames_before(self.filename, step)
            self.sim.message(f"  dump {self.id}: {self.filename} keeps its {kept} "
                             f"frame(s) before step {step}")
            return gsd.hoomd.open(self.filename, "a")
        return gsd.hoomd.open(self.filename, "w")

    def frame(self, step, data):
        import gsd.hoomd
        sim = self.sim
        dom = sim.domain
        col = {f: data[:, k] for k, f in enumerate(FIELDS)}
        n = len(data)
        x = np.column_stack([col["x"], col["y"]])
        image = np.column_stack([col["ix"], col["iy"]]).astype(np.int32)
        dom.wrap_arrays(x, image)
        lx, ly = float(dom.prd[0]), float(dom.prd[1])
        centre = dom.boxlo[:2] + 0.5 * np.array([lx + dom.xy, ly])
        half = 0.5 * col["theta"]
        c, s = np.cos(half), np.sin(half)
        inertia = col["mass"] * col["length"] ** 2 / 12.0
        spin = inertia * col["omegaz"]
        zeros = np.zeros(n)

        f = gsd.hoomd.Frame()
        f.configuration.step = step
        f.configuration.dimensions = 2
        f.configuration.box = [lx, ly, 0.0, dom.xy / ly, 0.0, 0.0]
        p = f.particles
        p.N = n
        p.types = [str(t) for t in range(1, sim.atom.ntypes + 1)]
        p.typeid = (col["type"] - 1).astype(np.uint32)
        p.position = np.column_stack([inside_float32(x - centre, lx, ly, dom.xy / ly),
                                      zeros.astype(np.float32)])
        p.orientation = np.column_stack([c, zeros, zeros, s])
        p.velocity = np.column_stack([col["vx"], col["vy"], zeros])
        p.angmom = np.column_stack([-2.0 * s * spin, zeros, zeros, 2.0 * c * spin])
        p.mass = col["mass"]
        p.moment_inertia = np.column_stack([zeros, inertia, inertia])
        p.image = np.column_stack([image, np.zeros(n, np.int32)])
        p.type_shapes = self.type_shapes(col)
        f.log = {"particles/id": col["id"].astype(np.int64),
                 "particles/mol": col["mol"].astype(np.int64),
                 "particles/length": np.ascontiguousarray(col["length"]),
                 "particles/omegaz": np.ascontiguousarray(col["omegaz"])}
        return f

    def type_shapes(self, col):
        """One stadium per type (GSD ``Polygon`` with rounding), see the module text."""
        sim = self.sim
        thick = type_thickness(sim)
        if thick is None:
            thick = getattr(sim.force.pair, "subsize", None)
        shapes = []
        for t in range(1, sim.atom.ntypes + 1):
            lengths = col["length"][col["type"] == t]
            d = 0.0 if thick is None or t >= len(thick) else float(thick[t])
            if d <= 0 or not len(lengths):
                shapes.append({})
                continue
            length = float(lengths.mean())
            if lengths.max() - lengths.min() > 1e-12 * length and t not in self.warned:
                self.warned.add(t)
                sim.warning(f"Dump gsd {self.id}: rods of type {t} have lengths from "
                            f"{lengths.min():g} to {lengths.max():g}; its shape is "
                            f"drawn with their mean {length:g} (per-rod lengths are "
                            "in log/particles/length)")
            a, w = 0.5 * length, SLIM * 0.5 * d
            shapes.append({"type": "Polygon", "rounding_radius": 0.5 * d - w,
                           "vertices": [[-a, -w], [a, -w], [a, w], [-a, w]]})
        return shapes

    def close_quietly(self):
        traj, self.trajectory = self.trajectory, None
        if traj is not None:
            try:
                traj.close()
            except (OSError, RuntimeError):
                _close_leaked(traj, self.filename)

    def close(self):
        if self.trajectory is not None:
            self.trajectory.close()
            self.trajectory = None


def _close_leaked(traj, path):
    """After a close that failed on a full disk, gsd keeps its descriptor open
    (a library caller would hold the file, and its disk, busy): mark the gsd
    file closed, so it never closes that number again, then close the
    descriptors of this process on ``path``."""
    try:
        traj.file.close()
    except (OSError, RuntimeError):
        return                  # still open for gsd: leave its descriptor alone
    real = os.path.realpath(path)
    try:
        names = os.listdir("/proc/self/fd")
    except OSError:
        return
    for name in names:
        try:
            if os.readlink(f"/proc/self/fd/{name}") == real:
                os.close(int(name))
        except OSError:
            pass


def inside_float32(pos, lx, ly, tilt):
    """Centred positions as float32, each inside [-L/2, L/2) in fractional terms
    of the float32 box, as HOOMD requires: a centre within round-off of a face
    is moved by a float32 step or two into the box."""
    p = pos.astype(np.float32)
    box = np.float32([lx, ly, tilt])
    for d in (1, 0):                     # y first: the x fraction depends on y
        for _ in range(4):               # wrapped centres are off by round-off only
            y = p[:, 1].astype(float)
            frac = (p[:, 0] - box[2] * y) / box[0] if d == 0 else y / box[1]
            high, low = frac >= 0.5, frac < -0.5
            if not (high.any() or low.any()):
                break
            p[high, d] = np.nextafter(p[high, d], np.float32(-np.inf))
            p[low, d] = np.nextafter(p[low, d], np.float32(np.inf))
    return p


def keep_frames_before(path, step):
    """Cut a GSD file to its frames whose ``configuration/step`` is below ``step``
    (copied chunk by chunk into a temporary file renamed over ``path``); returns
    the number of frames kept."""
    import gsd.fl
    tmp = temporary_name(path)
    try:
        with gsd.fl.open(path, "r") as src:
            names = src.find_matching_chunk_names("")
            keep = 0
            while keep < src.nframes and _step(src, keep) < step:
                keep += 1
            with gsd.fl.open(tmp, "w", application=src.application, schema=src.schema,
                             schema_version=src.schema_version) as dst:
                for frame in range(keep):
                    for name in names:
                        if src.chunk_exists(frame, name):
                            dst.write_chunk(name, src.read_chunk(frame, name))
                    dst.end_frame()
        os.replace(tmp, path)
    except (OSError, RuntimeError) as exc:
        remove_quietly(tmp)
        raise DemError(f"Cannot append to dump file {path}: {exc}", collective=False)
    return keep


def _step(src, frame):
    """Step of a frame; frame 0's value stands for a frame that does not store it."""
    for k in (frame, 0):
        if src.chunk_exists(k, "configuration/step"):
            return int(src.read_chunk(k, "configuration/step")[0])
    return 0
