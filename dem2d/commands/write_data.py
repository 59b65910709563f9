"""``write_data FILE [nocoeff] [nofix] [nolabelmap] [pair ii|ij]`` — LAMMPS data file.

Sections ``Atoms # line`` (id molecule type lineflag density x y z ix iy iz),
``Lines`` (id x1 y1 x2 y2, at %.17g) and ``Velocities`` (id vx vy vz wx wy wz),
sorted by id.  Centres are wrapped into periodic boxes (images counted), as
LAMMPS does before writing, without touching the running state.  Rows are
gathered to rank 0, written to a temporary file in the target's folder and
renamed over the target.  Coefficient sections are not written (the pair
styles' coefficients are script commands; ``nocoeff`` is accepted).
"""

import numpy as np

from ..errors import DemError
from ..files import write_atomic
from ..registry import register



@register("command", "write_data")
def write_data(sim, args):
    sim.require_box("Write_data")
    if not args:
        raise DemError("Illegal write_data command: expected FILE")
    path = args[0].replace("*", str(sim.update.ntimestep))
    i = 1
    while i < len(args):
        if args[i] in ("nocoeff", "nofix", "nolabelmap"):
            i += 1
        elif args[i] == "pair" and i + 1 < len(args) and args[i + 1] in ("ii", "ij"):
            i += 2
        else:
            raise DemError(f"Illegal write_data keyword {args[i]}")
    atom, avec, dom = sim.atom, sim.atom.avec, sim.domain
    atom.require_writable("data")
    n = atom.nlocal
    rows = avec.pack_data()
    x, image = rows["x"], rows["image"]
    e1, e2 = avec.endpoints(n)
    dom.wrap_arrays(x, image)
    shift = x - atom.x[:n]          # whole box lengths where a centre was wrapped
    local = np.column_stack([rows["tag"], rows["molecule"], rows["type"],
                             rows["lineflag"], rows["density"], x, image,
                             e1 + shift, e2 + shift, atom.v[:n], atom.omega[:n]])
    parts = sim.world.gather(local)
    err = None
    if sim.me == 0:
        table = np.concatenate(parts)
        table = table[np.argsort(table[:, 0], kind="stable")]
        try:
            _write(sim, path, table)
        except OSError as exc:
            err = f"Cannot write data file {path}: {exc.strerror}"
    err = sim.world.bcast(err)
    if err:
        raise DemError(err)


def _write(sim, path, t):
    dom = sim.domain
    tag = t[:, 0].astype(np.int64)
    ints = t[:, [1, 2, 3]].astype(np.int64)
    line = ints[:, 2] == 1
    img = t[:, 7:9].astype(np.int64)
    out = [f"LAMMPS data file via write_data, dem2d, timestep = "
           f"{sim.update.ntimestep}, units = {sim.units}\n\n",
           f"{len(t)} atoms\n{sim.atom.ntypes} atom types\n{int(line.sum())} lines\n\n",
           f"{dom.boxlo[0]:.17g} {dom.boxhi[0]:.17g} xlo xhi\n",
           f"{dom.boxlo[1]:.17g} {dom.boxhi[1]:.17g} ylo yhi\n",
           f"{dom.zlo:.17g} {dom.zhi:.17g} zlo zhi\n"
           + (f"{dom.xy:.17g} 0 0 xy xz yz\n" if dom.triclinic else "")
           + "\nAtoms # line\n\n"]
    out += [f"{a} {m} {ty} {lf} {d:.17g} {x:.17g} {y:.17g} 0 {ix} {iy} 0\n"
            for a, (m, ty, lf), d, x, y, (ix, iy) in
            zip(tag.tolist(), ints.tolist(), t[:, 4].tolist(), t[:, 5].tolist(),
                t[:, 6].tolist(), img.tolist())]
    if line.any():
        out.append("\nLines\n\n")
        out += [f"{a} {p:.17g} {q:.17g} {r:.17g} {s:.17g}\n"
                for a, (p, q, r, s) in zip(tag[line].tolist(), t[line][:, 9:13].tolist())]
    out.append("\nVelocities\n\n")
    out += [f"{a} {vx:.17g} {vy:.17g} 0 0 0 {w:.17g}\n"
            for a, (vx, vy, w) in zip(tag.tolist(), t[:, 13:16].tolist())]
    write_atomic(path, "".join(out))
