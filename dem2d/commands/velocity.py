"""``velocity group create|set|zero|scale ...`` (LAMMPS semantics, 2D).

``create T seed`` draws LAMMPS's own numbers (its Park–Miller RanPark, see
random_park.py), so a script follows LAMMPS's trajectory:

* ``loop all`` (default): one stream from ``seed``, three draws (vx vy vz)
  per atom ID 1..N in order, each rank keeping its own atoms' (IDs must be
  1..N): the same on any number of ranks;
* ``loop local``: each rank's stream from ``seed + rank`` after 100 warm-up
  draws, three draws per owned group atom in local order: depends on the
  decomposition, as in LAMMPS;
* ``loop geom``: each atom's stream from a hash of ``seed`` and its
  coordinates (x, y, z = 0): independent of ranks and of atom order.

The draws are scaled by 1/sqrt(mass); then ``mom``/``rot`` zero the linear and
angular momentum and the group temperature (or the ``temp`` compute's) is
scaled to T.  ``dist gaussian`` uses LAMMPS's Gaussian.  ``bias yes`` and
``rigid`` are refused (dem2d has no biased temperature compute or rigid fix).
"""

import numpy as np

from .. import random_park
from ..args import Args, number
from ..errors import DemError
from .lattice import spacing
from ..registry import register

WARMUP = 100      # draws LAMMPS discards in loop local


@register("command", "velocity")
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
        if atom.count_global() == 0:
            raise DemError("Velocity command with no atoms existing")
        a = Args(args[2:], "velocity create")
        temp = a.number("temperature", lo=0.0)
        seed = a.integer("seed", lo=1)
        random_park.check_seed(seed)
        create(sim, sel, temp, seed, _create_options(sim, a))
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
                if opts["units"] == "lattice":     # constants only, as LAMMPS
                    value *= spacing(sim)[d]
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
    return opts


_CHOICES = {"dist": ("uniform", "gaussian"), "loop": ("all", "local", "geom"),
            "units": ("box", "lattice")}


def _create_options(sim, a):
    """Keywords of ``velocity create``, LAMMPS's names, defaults and messages."""
    opts = dict(dist="uniform", sum=False, mom=True, rot=False, temp=None,
                loop="all", bias=False)
    while a.more():
        key = a.word("keyword")
        if key in _CHOICES:
            value = a.word(f"{key} value")
            if value not in _CHOICES[key]:
                raise DemError(f"Unknown velocity {key} argument: {value}")
            opts[key] = value
        elif key in ("sum", "mom", "rot", "bias"):
            opts[key] = a.yes_no(key)
        elif key == "temp":
            cid = a.word("temperature compute ID")
            if cid not in sim.modify.computes:
                raise DemError(f"Could not find velocity temperature compute ID: {cid}")
            if not hasattr(sim.modify.computes[cid], "dof_compute"):
                raise DemError(f"Velocity temperature compute {cid} does not compute "
                               "temperature")
            opts["temp"] = cid
        elif key == "rigid":
            raise DemError("velocity rigid is not supported by dem2d (no rigid-body fix)")
        else:
            raise DemError(f"Unknown velocity keyword: {key}")
    if opts["bias"]:
        if opts["temp"] is None:
            raise DemError("Cannot use velocity bias command without temp keyword")
        raise DemError("velocity bias yes is not supported by dem2d")
    return opts


def create(sim, sel, temp, seed, opts):
    atom = sim.atom
    n = atom.nlocal
    gauss = opts["dist"] == "gaussian"
    if opts["loop"] == "all":
        draws = _loop_all(sim, seed, gauss)
    elif opts["loop"] == "local":
        count = int(sel.sum())
        k0 = WARMUP + 1
        s = seed + sim.me
        random_park.check_seed(s)
        vals = random_park.gaussians(s, k0, 3 * count) if gauss else \
            random_park.uniforms(s, k0, 3 * count) - 0.5
        draws = np.zeros((n, 3))
        draws[sel] = vals.reshape(count, 3)
    else:
        coords = np.zeros((n, 3))
        coords[:, :2] = atom.x[:n]
        seeds = random_park.geom_seeds(seed, coords)
        k0 = random_park.GEOM_WARMUP + 1
        draws = random_park.gaussians_per_seed(seeds, k0, 3) if gauss else \
            random_park.uniforms(seeds, k0, 3) - 0.5
    vnew = draws[:, :2] * (1.0 / np.sqrt(atom.rmass[:n]))[:, None]
    vhold = atom.v[:n][sel].copy() if opts["sum"] else None
    atom.v[:n][sel] = vnew[sel]
    if opts["mom"]:
        zero_momentum(sim, sel)
    if opts["rot"]:
        zero_rotation(sim, sel)
    scale(sim, sel, temp, temp_id=opts["temp"])
    if vhold is not None:
        atom.v[:n][sel] += vhold


def _loop_all(sim, seed, gauss):
    """(nlocal, 3) draws of LAMMPS's loop all: the stream over IDs 1..N."""
    atom = sim.atom
    n = atom.nlocal
    natoms = atom.count_global()
    maxtag = int(sim.world.allreduce(int(atom.tag[:n].max(initial=0)), op=_max()))
    if maxtag != natoms:
        raise DemError("Atom IDs must be consecutive for velocity create loop all")
    vals = random_park.gaussians(seed, 1, 3 * natoms) if gauss else \
        random_park.uniforms(seed, 1, 3 * natoms) - 0.5
    return vals.reshape(natoms, 3)[atom.tag[:n] - 1]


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
