"""``change_box GROUP op args ... [units box|lattice]`` — LAMMPS's change_box, 2D.

Operations, applied in the order given:
  x|y final LO HI | delta DLO DHI | scale F | volume
  xy final T | delta DT             (triclinic box only)
  boundary BX BY BZ                 (p or f in x and y, p in z)
  ortho | triclinic
  set                               (remember the current box for remap)
  remap                             (map the group's rod centres from the box
                                     remembered by the last ``set`` or
                                     ``remap``, or the box at the start of the
                                     command, to the current box: fractional
                                     coordinates kept, theta kept)
``scale`` keeps the centre of the dimension; ``volume`` (right after an
operation on the other dimension) sets this length so that the area is the one
before that operation, keeping this dimension's centre.  ``units lattice``
(default) means the lattice spacings (1 without a ``lattice`` command).
Without ``remap`` rods stay where they are.  At the end the rods are wrapped into the periodic
box (image flags updated) and moved to their owning ranks; rods left outside a
non-periodic boundary are an error (LAMMPS loses them silently).  Changing a
dimension to non-periodic resets its image flags, as LAMMPS.
"""

import numpy as np

from ..args import number
from ..errors import DemError
from .lattice import spacing
from ..registry import register

DIM_STYLES = {"final": 2, "delta": 2, "scale": 1, "volume": 0}
TILT_STYLES = {"final": 1, "delta": 1}


def _parse(args):
    """Operations [(kind, ...)] and the units flag, validated before any change."""
    ops, lattice = [], True
    i = 0
    while i < len(args):
        word = args[i]
        if word in ("x", "y", "z"):
            if word == "z":
                raise DemError("Cannot change_box in z dimension for 2d simulation")
            if i + 1 >= len(args) or args[i + 1] not in DIM_STYLES:
                raise DemError(f"Illegal change_box {word} command: expected final, "
                               "delta, scale or volume")
            style = args[i + 1]
            nv = DIM_STYLES[style]
            if i + 2 + nv > len(args):
                raise DemError(f"Illegal change_box {word} command: missing argument(s)")
            vals = [number(w, f"{word} {style}", "change_box")
                    for w in args[i + 2:i + 2 + nv]]
            if style == "volume":
                prev = ops[-1] if ops else None
                if prev is None or prev[0] != "dim" or prev[2] == "volume" or \
                        prev[1] == word:
                    raise DemError("Change_box volume used incorrectly")
            ops.append(("dim", word, style, vals))
            i += 2 + nv
        elif word in ("xy", "xz", "yz"):
            if word != "xy":
                raise DemError(f"Cannot change_box {word} tilt for 2d simulation")
            if i + 2 >= len(args) or args[i + 1] not in TILT_STYLES:
                raise DemError("Illegal change_box xy command: expected final T or "
                               "delta DT")
            ops.append(("tilt", args[i + 1], number(args[i + 2], "xy", "change_box")))
            i += 3
        elif word == "boundary":
            if i + 4 > len(args):
                raise DemError("Illegal change_box boundary command: expected 3 styles")
            ops.append(("boundary", args[i + 1:i + 4]))
            i += 4
        elif word in ("ortho", "triclinic", "set", "remap"):
            ops.append((word,))
            i += 1
        elif word == "units":
            if i + 1 >= len(args) or args[i + 1] not in ("box", "lattice"):
                raise DemError("Illegal change_box units: expected box or lattice")
            lattice = args[i + 1] == "lattice"
            i += 2
        else:
            raise DemError(f"Unknown change_box keyword: {word}")
    if not ops:
        raise DemError("Illegal change_box command: no operation")
    return ops, lattice


def _scaled(ops, xl):
    out = []
    for op in ops:
        if op[0] == "dim" and op[2] in ("final", "delta"):
            d = "xy".index(op[1])
            op = op[:3] + ([v * xl[d] for v in op[3]],)
        elif op[0] == "tilt":
            op = op[:2] + (op[2] * xl[0],)
        out.append(op)
    return out


@register("command", "change_box")
def change_box(sim, args):
    sim.require_box("Change_box")
    if len(args) < 2:
        raise DemError("Illegal change_box command")
    sim.group.find(args[0])
    groupbit = sim.group.bitmask(args[0])
    ops, lattice = _parse(args[1:])
    if lattice:                     # final/delta values in lattice spacings, as LAMMPS
        ops = _scaled(ops, spacing(sim))
    dom, atom = sim.domain, sim.atom
    natoms = atom.count_global()
    saved = (dom.boxlo.copy(), dom.boxhi.copy(), dom.xy)
    before = saved
    for k, op in enumerate(ops):
        kind = op[0]
        if kind == "dim":
            _, word, style, vals = op
            d = "xy".index(word)
            lo, hi = dom.boxlo.copy(), dom.boxhi.copy()
            if style == "volume":
                area = np.prod(before[1] - before[0])
                length = area / (hi[1 - d] - lo[1 - d])
                mid = 0.5 * (lo[d] + hi[d])
                lo[d], hi[d] = mid - 0.5 * length, mid + 0.5 * length
            else:
                before = (lo.copy(), hi.copy(), dom.xy)
                if style == "final":
                    lo[d], hi[d] = vals
                elif style == "delta":
                    lo[d] += vals[0]
                    hi[d] += vals[1]
                else:
                    mid, half = 0.5 * (lo[d] + hi[d]), 0.5 * vals[0] * (hi[d] - lo[d])
                    lo[d], hi[d] = mid - half, mid + half
            if not hi[d] > lo[d]:
                raise DemError(f"Change_box would make the {word} box length <= 0")
            dom.boxlo, dom.boxhi = lo, hi
        elif kind == "tilt":
            if not dom.triclinic:
                raise DemError("Cannot change box tilt factors for orthogonal box")
            dom.set_tilt(op[2] if op[1] == "final" else dom.xy + op[2])
        elif kind == "boundary":
            _set_boundary(sim, op[1])
        elif kind == "ortho":
            if dom.xy != 0.0:
                raise DemError("Cannot change box to orthogonal when tilt is non-zero")
            _no_dumps(sim)
            dom.triclinic = False
        elif kind == "triclinic":
            _no_dumps(sim)
            dom.triclinic = True
        elif kind == "set":
            saved = (dom.boxlo.copy(), dom.boxhi.copy(), dom.xy)
        elif kind == "remap":
            _remap(sim, groupbit, saved)
            saved = (dom.boxlo.copy(), dom.boxhi.copy(), dom.xy)
        nxt = ops[k + 1] if k + 1 < len(ops) else None
        if kind in ("dim", "tilt", "boundary", "ortho", "triclinic") and not \
                (nxt is not None and nxt[0] == "dim" and nxt[2] == "volume"):
            _report(sim)
    _finish(sim, natoms)


def _set_boundary(sim, words):
    """The boundary command on an existing box; non-periodic dims lose images."""
    dom = sim.domain
    dom.box_exist = False
    try:
        dom.set_boundary(words)
    finally:
        dom.box_exist = True
    if dom.xy != 0.0 and not dom.periodicity[1]:
        raise DemError("Triclinic box with xy tilt requires a periodic y dimension")
    atom = sim.atom
    for d in range(2):
        if not dom.periodicity[d]:
            atom.image[:atom.nlocal, d] = 0


def _remap(sim, groupbit, saved):
    """Group centres: fractional coordinates in the saved box -> current box."""
    dom, atom = sim.domain, sim.atom
    n = atom.nlocal
    sel = (atom.mask[:n] & groupbit) != 0
    x = atom.x[:n][sel]
    lo, hi, xy = saved
    prd = hi - lo
    lam = np.empty_like(x)
    lam[:, 1] = (x[:, 1] - lo[1]) / prd[1]
    lam[:, 0] = (x[:, 0] - lo[0] - xy * lam[:, 1]) / prd[0]
    atom.x[:n][sel] = dom.lamda2x(lam)


def _report(sim):
    dom = sim.domain
    lo, hi = dom.boxlo, dom.boxhi
    box = f"({lo[0]:.8g} {lo[1]:.8g} {dom.zlo:.8g}) to ({hi[0]:.8g} {hi[1]:.8g} " \
          f"{dom.zhi:.8g})"
    if dom.triclinic:
        sim.message(f"  triclinic box = {box} with tilt ({dom.xy:.8g} 0 0)")
    else:
        sim.message(f"  orthogonal box = {box}")


def _finish(sim, natoms):
    """Wrap into the periodic box, check nothing is outside a fixed boundary,
    and give every rod to the rank that owns its centre."""
    dom, atom, comm = sim.domain, sim.atom, sim.comm
    comm.set_subdomain()
    dom.pbc(vremap=False)
    n = atom.nlocal
    outside = int(sim.world.allreduce(int(np.count_nonzero(~dom.inside(atom.x[:n])))))
    if outside:
        raise DemError(f"Lost atoms via change_box: original {natoms} current "
                       f"{natoms - outside} ({outside} rod centre(s) outside a "
                       "non-periodic boundary)")
    comm.migrate()
    sim.neighbor.force_next = True
    if sim.restart_pending is not None:
        sim.restart_pending.geometry_changed()


def _no_dumps(sim):
    """Dumps keep the box's shape, so LAMMPS refuses to switch it under them."""
    if sim.output.dumps:
        raise DemError("Cannot change box ortho/triclinic with dumps defined")
