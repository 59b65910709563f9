"""The binned half list against its definition, by brute force over all
owned-(owned + ghost) pairs: the centre cutoff of the type pair, the half rule
(smaller tag keeps the pair; a rod and its own image: the image above), the
segment-distance pruning (distances from tools/rodgen, an independent NumPy
implementation), type and molecule exclusions, newton off; and the order of
each row, that of a plain loop over the 3 x 3 bins around the rod (bins of the
neighbor cutoff), so forces are summed in the same order as before."""

import numpy as np
import pytest

from dem2d.api import Dem2D
from tools import rodgen


def scene(path, n=400, seed=5, types=False):
    rods = rodgen.random_rods(n, 5.0, 0.35, thickness=0.8, seed=seed)
    v, w = rodgen.thermal_velocities(n, 0.5, rods["length"], rods["length"], seed=seed)
    rng = np.random.default_rng(seed)
    kinds = rng.integers(1, 3, n) if types else None
    mols = rng.integers(1, n // 4, n) if types else None
    rodgen.write_data(path, rods, velocities=v, omega=w, types=kinds, molecules=mols)


def run(data, extra="", coeffs="pair_coeff * * 1.0 1.0 1.0 1.0 2.5", pre=""):
    lmp = Dem2D(["-screen", "none", "-log", "none"])
    lmp.commands_string(f"""units lj
dimension 2
atom_style line
boundary p p p
{pre}
read_data {data}
pair_style line/lj 7.5
{coeffs}
neighbor 0.4 bin
neigh_modify delay 0 every 1 check yes
{extra}
fix 1 all nve/line
timestep 0.002
thermo 0
run 40""")
    return lmp


def reference(sim):
    """(rows, segd2 per row) by the definition, each row in bin order."""
    atom, nb = sim.atom, sim.neighbor
    n, nall = atom.nlocal, atom.nall
    x, tag, typ = atom.x[:nall], atom.tag[:nall], atom.type[:nall]
    mol, mask = atom.molecule[:nall], atom.mask[:nall]
    half = np.zeros(nall)
    theta = np.zeros(nall)
    rod = atom.line[:nall] >= 0
    half[rod] = 0.5 * atom.avec.length[atom.line[:nall][rod]]
    theta[rod] = atom.avec.theta[atom.line[:nall][rod]]
    t = np.stack([np.cos(theta), np.sin(theta)], 1) * half[:, None]
    e1, e2 = x - t, x + t
    lo = x.min(axis=0) - 1e-9
    span = x.max(axis=0) - lo + 1e-9
    binsize = nb.cutneighmax
    nbin = np.maximum(np.ceil(span / binsize).astype(int), 1)
    while nbin[0] * nbin[1] > 4 * nall + 64:
        binsize *= 2.0
        nbin = np.maximum(np.ceil(span / binsize).astype(int), 1)
    cell = np.clip(((x - lo) / binsize).astype(int), 0, nbin - 1)
    rows, dists = [], []
    for i in range(n):
        j = np.arange(nall)
        same = tag == tag[i]
        above = (x[:, 1] > x[i, 1]) | ((x[:, 1] == x[i, 1]) & (x[:, 0] > x[i, 0]))
        keep = np.where(same, above, tag > tag[i])
        if not nb.newton:
            keep |= j >= n
        keep &= np.all(np.abs(cell - cell[i]) <= 1, axis=1)
        keep &= ((x - x[i]) ** 2).sum(1) < nb.cutneighsq[typ[i], typ]
        keep &= ~nb.exclude_type[typ[i], typ]
        d2 = rodgen.segment_distance(e1[i], e2[i], e1, e2) ** 2
        segcut = nb.cutsegsq[typ[i], typ]
        pruned = (segcut > 0) & ((half[i] > 0) | (half > 0))
        keep &= ~pruned | (d2 < segcut)
        bits = nb.exclude_mol_bits
        if bits:
            keep &= ~((mol == mol[i]) & (mask[i] & bits != 0) & (mask & bits != 0))
        j = j[keep]
        j = j[np.lexsort((j, cell[j, 0], cell[j, 1]))]
        rows.append(j)
        dists.append(np.where(pruned[j], d2[j], 0.0))
    return rows, dists


def check(lmp):
    sim = lmp.sim
    nb = sim.neighbor
    nb.build()          # on the positions now (ghosts refreshed by the last step)
    rows, dists = reference(sim)
    assert sum(len(r) for r in rows) == nb.nneigh > 0
    for i, (row, d2) in enumerate(zip(rows, dists)):
        a = nb.firstneigh[i]
        got = nb.neigh[a:a + nb.numneigh[i]]
        assert np.array_equal(got, row), f"row {i}"
        if nb.track_segments:
            np.testing.assert_allclose(nb.segd2[a:a + nb.numneigh[i]], d2,
                                       rtol=1e-10, atol=1e-12)


def test_half_list_is_the_brute_force_list_in_bin_order(tmp_path):
    data = tmp_path / "rods.data"
    scene(data)
    with run(data) as lmp:
        assert lmp.sim.neighbor.track_segments and lmp.sim.atom.nghost > 0
        check(lmp)


@pytest.mark.parametrize("newton", ["on", "off"])
def test_half_list_with_types_exclusions_and_newton(tmp_path, newton):
    data = tmp_path / "rods.data"
    scene(data, types=True)
    coeffs = ("pair_coeff 1 1 1.0 1.0 1.0 1.0 2.5\npair_coeff 1 2 1.0 1.0 1.0 1.0 1.5\n"
              "pair_coeff 2 2 1.0 1.0 1.0 1.0 2.0")
    extra = "group low id <= 200\nneigh_modify exclude molecule/intra low exclude type 2 2"
    with run(data, extra=extra, coeffs=coeffs, pre=f"newton {newton}") as lmp:
        nb = lmp.sim.neighbor
        assert nb.exclude_mol_bits and nb.exclude_type.any()
        assert nb.newton == (newton == "on")
        check(lmp)
