"""``velocity group create|set|zero|scale ...`` (LAMMPS semantics, 2D).

``create`` draws per-rod values from a counter-based generator indexed by atom
ID, so the result does not depend on the number of ranks (LAMMPS's own random
streams cannot be reproduced; everything else matches).
"""

import numpy as np

from .args import integer, number
from .errors import DemError


def velocity_command(sim, args):
    sim.require_box("Velocity")
    if len(args) < 2:
        raise DemError("Illegal velocity command")
    group, style = args[0], args[1]
    groupbit = sim.group.bitmask(group)
    atom = sim.atom
    n = atom.nlocal
    sel = (atom.mask[:n] & groupbit) != 0
    if style == "create":
        if len(args) < 4:
            raise DemError("Illegal velocity create command: needs T and seed")
        temp = number(args[2], "temperature", "velocity")
        seed = integer(args[3], "seed", "velocity")
        if temp < 0 or seed <= 0:
            raise DemError("Illegal velocity create: T must be >= 0 and seed > 0")
        opts = _options(args[4:], dict(dist="uniform", sum="no", mom="yes", rot="no",
                                       temp=None, loop="all", units="box", bias="no",
                                       rigid=None))
        create(sim, sel, temp, seed, opts)
    elif style == "set":
        if len(args) < 5:
            raise DemError("Illegal velocity set command: needs vx vy vz")
        opts = _options(args[5:], dict(sum="no", units="lattice"))
        for d, word in enumerate(args[2:4]):
            if word == "NULL":
                continue
            if word.startswith("v_"):       # equal- or atom-style variable
                name = word[2:]
                value = sim.variable.compute_atom(name)[sel] \
                    if sim.variable.is_atom_style(name) else sim.variable.compute_equal(name)
            else:
                value = number(word, "velocity", "velocity")
            if opts["sum"] == "yes":
                atom.v[:n][sel, d] += value
            else:
                atom.v[:n][sel, d] = value
    elif style == "zero":
        if len(args) < 3 or args[2] not in ("linear", "angular"):
            raise DemError("Illegal velocity zero command: linear or angular")
        if args[2] == "linear":
            zero_momentum(sim, sel)
        else:
            zero_rotation(sim, sel)
    elif style == "scale":
        if len(args) < 3:
            raise DemError("Illegal velocity scale command")
        scale(sim, sel, number(args[2], "temperature", "velocity"))
    else:
        raise DemError(f"Illegal velocity style {style}")


def _options(words, defaults):
    opts = dict(defaults)
    if len(words) % 2:
        raise DemError("Illegal velocity command: keyword without value")
    for key, val in zip(words[::2], words[1::2]):
        if key not in opts:
            raise DemError(f"Illegal velocity keyword {key}")
        opts[key] = val
    for key in ("sum", "mom", "rot"):
        if key in opts and opts[key] not in ("yes", "no"):
            raise DemError(f"Illegal velocity {key} value {opts[key]}")
    if opts.get("dist") not in (None, "uniform", "gaussian"):
        raise DemError(f"Illegal velocity dist value {opts['dist']}")
    return opts


def create(sim, sel, temp, seed, opts):
    atom = sim.atom
    n = atom.nlocal
    maxtag = int(sim.world.allreduce(int(atom.tag[:n].max(initial=0)),
                                     op=_max()))
    rng = np.random.Generator(np.random.Philox(key=seed))
    if opts["dist"] == "gaussian":
        table = rng.standard_normal((maxtag + 1, 2))
    else:
        table = rng.random((maxtag + 1, 2)) - 0.5
    vnew = table[atom.tag[:n]]
    # LAMMPS scales by 1/sqrt(mass) so that every rod gets the same temperature
    vnew /= np.sqrt(atom.rmass[:n])[:, None]
    if opts["sum"] == "yes":
        atom.v[:n][sel] += vnew[sel]
    else:
        atom.v[:n][sel] = vnew[sel]
    if opts["mom"] == "yes":
        zero_momentum(sim, sel)
    if opts["rot"] == "yes":
        zero_rotation(sim, sel)
    scale(sim, sel, temp, temp_id=opts["temp"])


def scale(sim, sel, temp, temp_id=None):
    atom = sim.atom
    n = atom.nlocal
    t = sim.modify.get_compute(temp_id).scalar() if temp_id else _temp_of(sim, sel)
    if t == 0.0:
        if temp != 0.0:
            raise DemError("Attempting to rescale a 0.0 temperature")
        return
    atom.v[:n][sel] *= np.sqrt(temp / t)


def _temp_of(sim, sel):
    atom = sim.atom
    n = atom.nlocal
    v = atom.v[:n][sel]
    local = float(np.sum(atom.rmass[:n][sel] * np.einsum("ij,ij->i", v, v)))
    count = sim.world.allreduce(int(sel.sum()))
    dof = sim.dimension * count - sim.dimension
    if dof <= 0:
        return 0.0
    return sim.world.allreduce(local) * sim.mvv2e / (dof * sim.boltz)


def _vcm(sim, sel):
    atom = sim.atom
    n = atom.nlocal
    m = atom.rmass[:n][sel]
    p = np.zeros(3)
    local = np.array([*(m[:, None] * atom.v[:n][sel]).sum(axis=0), m.sum()])
    sim.world.Allreduce(local, p)
    return p[:2] / p[2] if p[2] > 0 else np.zeros(2)


def zero_momentum(sim, sel):
    atom = sim.atom
    atom.v[: atom.nlocal][sel] -= _vcm(sim, sel)


def zero_rotation(sim, sel):
    """Remove the group's angular momentum about its centre of mass (point masses)."""
    atom = sim.atom
    n = atom.nlocal
    m = atom.rmass[:n][sel]
    xu = sim.domain.unmap(atom.x[:n][sel], atom.image[:n][sel])
    local = np.array([*(m[:, None] * xu).sum(axis=0), m.sum()])
    tot = np.zeros(3)
    sim.world.Allreduce(local, tot)
    if tot[2] <= 0:
        return
    r = xu - tot[:2] / tot[2]
    v = atom.v[:n][sel]
    local = np.array([np.sum(m * (r[:, 0] * v[:, 1] - r[:, 1] * v[:, 0])),
                      np.sum(m * (r ** 2).sum(axis=1))])
    tot = np.zeros(2)
    sim.world.Allreduce(local, tot)
    if tot[1] <= 0:
        return
    w = tot[0] / tot[1]
    v[:, 0] += w * r[:, 1]
    v[:, 1] -= w * r[:, 0]
    atom.v[:n][sel] = v


def _max():
    from mpi4py import MPI
    return MPI.MAX
