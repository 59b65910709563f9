"""``delete_atoms group ID | region ID | overlap cutoff group1 group2 [compress yes|no] [mol yes|no] [message yes|no]``.

LAMMPS's delete_atoms.  ``overlap`` deletes, for each pair of centres closer
than the cutoff (periodic images included) with one atom in group1 and the
other in group2, one of the two: atoms are visited in ID order and an atom of
group1 goes if one of its partners in group2 is still there (LAMMPS's rule
on one rank; for ``all all`` it is the lower ID of each pair, on any rank
count).  ``mol yes`` also deletes every atom sharing a non-zero molecule ID
with a deleted atom.  ``compress yes`` (default) renumbers IDs 1..N in the
order LAMMPS's one-rank deletion leaves the atoms (each deleted atom's slot
is filled by the last atom).  ``random``, ``porosity``, ``variable`` and
``bond`` are refused by name.
"""

import numpy as np

from ..args import Args
from .build import clear_ghosts, refuse_renumber
from ..errors import DemError
from ..registry import register


def _pairs(sim, x, cut):
    """Index pairs (i, j), i != j, both directions, of centres closer than cut
    (minimum image), found on a grid of cells at least cut wide."""
    dom = sim.domain
    n = len(x)
    if n < 2:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    if dom.triclinic or cut <= 0.0:
        return _pairs_all(dom, x, cut)
    lo, prd = dom.boxlo, dom.prd
    nc = np.maximum(np.floor(prd / cut).astype(np.int64), 1)
    nc = np.where(nc < 3, 1, nc)          # fewer than 3 cells: one, no repeats
    cell = np.clip(np.floor((x - lo) / prd * nc).astype(np.int64), 0, nc - 1)
    flat = cell[:, 1] * nc[0] + cell[:, 0]
    order = np.argsort(flat, kind="stable")
    count = np.bincount(flat, minlength=int(nc[0] * nc[1]))
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    out_i, out_j = [], []
    steps = [(-1, 0, 1) if nc[d] > 1 else (0,) for d in range(2)]
    for oy in steps[1]:
        for ox in steps[0]:
            nb = cell + (ox, oy)
            ok = np.ones(n, bool)
            for d in range(2):
                if dom.periodicity[d]:
                    nb[:, d] %= nc[d]
                else:
                    ok &= (nb[:, d] >= 0) & (nb[:, d] < nc[d])
            src = np.flatnonzero(ok)
            c = nb[src, 1] * nc[0] + nb[src, 0]
            cnt = count[c]
            i = np.repeat(src, cnt)
            offs = np.arange(int(cnt.sum())) - np.repeat(np.cumsum(cnt) - cnt, cnt)
            j = order[np.repeat(start[c], cnt) + offs]
            out_i.append(i)
            out_j.append(j)
    i, j = np.concatenate(out_i), np.concatenate(out_j)
    return _within(dom, x, i, j, cut)


def _pairs_all(dom, x, cut):
    n = len(x)
    i, j = np.divmod(np.arange(n * n, dtype=np.int64), n)
    return _within(dom, x, i, j, cut)


def _within(dom, x, i, j, cut):
    keep = i != j
    i, j = i[keep], j[keep]
    d = dom.minimum_image(x[i] - x[j])
    close = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] < cut * cut
    return i[close], j[close]


@register("command", "delete_atoms")
def delete_atoms(sim, args):
    if not sim.domain.box_exist:
        raise DemError("Delete_atoms command before simulation box is defined")
    a = Args(args, "delete_atoms")
    atom = sim.atom
    style = a.word("style")
    spec = None
    if style == "group":
        spec = sim.group.bitmask(a.word("group ID"))
    elif style == "region":
        rid = a.word("region ID")
        spec = sim.domain.regions.get(rid)
        if spec is None:
            raise DemError(f"Could not find delete_atoms region ID {rid}")
    elif style == "overlap":
        if sim.force.pair is None:
            raise DemError("Delete_atoms requires a pair style be defined")
        spec = (a.number("cutoff", lo=0.0),
                sim.group.bitmask(a.word("group1 ID")), sim.group.bitmask(a.word("group2 ID")))
    elif style in ("random", "porosity", "variable"):
        raise a.error(f"style '{style}' is not supported by dem2d")
    else:
        raise a.error(f"unknown style '{style}'")
    compress, molflag = True, False
    while a.more():
        key = a.word("keyword")
        if key == "compress":
            compress = a.yes_no("compress")
        elif key == "mol":
            molflag = a.yes_no("mol")
        elif key == "message":
            a.yes_no("message")
        elif key in ("bond", "condense"):
            raise a.error(f"keyword '{key}' is not supported by dem2d")
        else:
            a.unknown(key)
    if compress:
        refuse_renumber(sim, "delete_atoms compress yes")
    clear_ghosts(sim)
    n = atom.nlocal
    rows = np.column_stack([atom.tag[:n], atom.mask[:n], atom.molecule[:n], atom.x[:n]])
    rows = np.concatenate(sim.world.allgather(rows)) if sim.nprocs > 1 else rows
    rows = rows[np.argsort(rows[:, 0], kind="stable")]
    tags = rows[:, 0].astype(np.int64)
    mask = rows[:, 1].astype(np.int64)
    mol = rows[:, 2].astype(np.int64)
    x = rows[:, 3:5]
    if style == "group":
        dead = (mask & spec) != 0
    elif style == "region":
        dead = spec.match(x)
    else:
        dead = _overlap(sim, x, mask, *spec)
    if molflag:
        hit = np.unique(mol[dead & (mol != 0)])
        dead |= np.isin(mol, hit) & (mol != 0)
    newtag = None
    if compress:
        newtag = np.zeros(len(tags), np.int64)
        newtag[_lammps_order(dead)] = np.arange(1, int((~dead).sum()) + 1)
    mine = np.searchsorted(tags, atom.tag[:n])
    keep = np.flatnonzero(~dead[mine])
    atom.avec.copy(keep)
    if newtag is not None:
        atom.tag[:atom.nlocal] = newtag[mine[keep]]
    before = len(tags)
    atom.count_global()
    sim.message(f"Deleted {before - atom.natoms} atoms, new total = {atom.natoms}")


def _overlap(sim, x, mask, cut, g1, g2):
    """LAMMPS's one-rank overlap rule over atoms in ID order."""
    i, j = _pairs(sim, x, cut)
    ok = ((mask[i] & g1) != 0) & ((mask[j] & g2) != 0)
    i, j = i[ok], j[ok]
    dead = np.zeros(len(x), bool)
    if not len(i):
        return dead
    order = np.lexsort((j, i))
    i, j = i[order], j[order]
    starts = np.flatnonzero(np.r_[True, i[1:] != i[:-1]])
    ends = np.r_[starts[1:], len(i)]
    for s, e in zip(starts.tolist(), ends.tolist()):     # atoms with partners only
        if not dead[j[s:e]].all():
            dead[i[s]] = True
    return dead


def _lammps_order(dead):
    """Indices of the survivors in the storage order LAMMPS's deletion leaves
    on one rank (from ID order: a deleted slot takes the last atom)."""
    order = np.arange(len(dead))
    flag = dead.copy()
    n = len(order)
    k = 0
    while k < n:
        if flag[k]:
            order[k] = order[n - 1]
            flag[k] = flag[n - 1]
            n -= 1
        else:
            k += 1
    return order[:n]
