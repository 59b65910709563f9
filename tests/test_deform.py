"""fix deform, triclinic boxes and the Lees-Edwards velocity remap; compute
nematic and stress/atom."""

import numpy as np
import pytest

from gran_scenes import Scene, rods_data
from lammps_ref import mpirun_path, read_dump
from scenes import jittered_rods, run_dem2d, write_scene

GAS = """pair_style line/gran/hooke 2000 NULL {gn} NULL {mu} 1
pair_coeff * * 0.5 0.5
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
timestep 0.002
"""


def test_orthogonal_deform_remap_x(tmp_path):
    """Box follows final/scale targets linearly; remap x keeps fractional
    coordinates of the centres; theta untouched; pressure uses the new area."""
    x = [(5.0, 5.0), (15.0, 12.0), (25.0, 30.0), (35.0, 18.0)]
    data = rods_data(tmp_path / "d", (0.0, 40.0, 0.0, 40.0), x,
                     [0.1, -0.4, 1.2, 2.0], 2.0)
    s = Scene(data, GAS.format(gn=0.0, mu=0.0) +
              "fix 2 all deform 1 x final -5 55 y scale 0.8 remap x\n"
              "compute p all pressure NULL\n", boundary="p p p")
    th0 = s.by_tag("theta")
    s.run(100)
    dom = s.sim.domain
    np.testing.assert_allclose(dom.boxlo, [-5.0, 4.0], atol=1e-12)
    np.testing.assert_allclose(dom.boxhi, [55.0, 36.0], atol=1e-12)
    lam = (np.array(x) - [0.0, 0.0]) / 40.0
    np.testing.assert_allclose(s.by_tag("x"), [-5.0, 4.0] + lam * [60.0, 32.0],
                               atol=1e-10)
    np.testing.assert_array_equal(s.by_tag("theta"), th0)
    assert dom.volume == pytest.approx(60.0 * 32.0)
    np.testing.assert_allclose(dom.h_rate[:2], [20.0 / 0.2, -8.0 / 0.2])
    # sub-domain follows the box
    np.testing.assert_allclose(s.sim.comm.sublo, dom.boxlo)
    np.testing.assert_allclose(s.sim.comm.subhi, dom.boxhi)


def test_erate_trate_and_remap_v_wraps_velocity(tmp_path):
    """erate/trate lengths; with remap v a rod wrapped across a shrinking
    periodic boundary gets its velocity shifted by -dL/dt (its velocity
    relative to the streaming velocity is kept)."""
    data = rods_data(tmp_path / "d", (0.0, 20.0, 0.0, 20.0), [(19.9, 10.0)], 0.0, 1.0,
                     v=[(2.0, 0.0)])
    s = Scene(data, GAS.format(gn=0.0, mu=0.0) +
              "fix 2 all deform 1 x erate -0.5 y trate 0.1 remap v\n", boundary="p p p")
    s.run(50)                       # t = 0.1
    dom = s.sim.domain
    assert dom.prd[0] == pytest.approx(20.0 * (1 - 0.5 * 0.1))
    assert dom.prd[1] == pytest.approx(20.0 * np.exp(0.1 * 0.1))
    assert dom.h_rate[0] == pytest.approx(-10.0)
    # crossed the right boundary once: v = 2 - dLx/dt
    assert s.by_tag("v")[0, 0] == pytest.approx(2.0 + 10.0)
    assert s.by_tag("x")[0, 0] < 3.0 and s.by_tag("image")[0, 0] == 1


# ---- triclinic shear -------------------------------------------------------------

def _tilted_gas(path, xy, rate=0.0, seed=5, temperature=1.0):
    """Elastic rod gas in a 48 x 48 box with tilt xy; vx += rate (y - 24)."""
    rods = jittered_rods(12, 16, 3.0, 0.25, seed=seed)
    write_scene(str(path), rods, temperature=temperature, seed=3)
    text = path.read_text()
    if rate:
        out, sec = [], None
        ys = {i + 1: y for i, y in enumerate(rods["x"][:, 1])}
        for line in text.splitlines():
            w = line.split()
            if len(w) == 1 and w[0].isalpha():
                sec = w[0]
            elif sec == "Velocities" and len(w) == 7:
                w[1] = f"{float(w[1]) + rate * (ys[int(w[0])] - 24.0):.17g}"
                line = " ".join(w)
            out.append(line)
        text = "\n".join(out) + "\n"
    text = text.replace("zlo zhi\n", f"zlo zhi\n{xy!r} 0 0 xy xz yz\n", 1)
    path.write_text(text)
    return rods


SHEAR = """units lj
dimension 2
atom_style line
boundary p p p
{procs}
read_data data.gas
""" + GAS + """fix 2 all deform 1 xy erate {rate} remap v
compute S all nematic
thermo_style custom step temp pe press pxy xy c_S[1]
thermo_modify format float %.16g
thermo 100
dump 1 all custom {every} shear.dump id x y vx vy fx fy
dump_modify 1 sort id format float %.17g
run {steps}
"""


@pytest.mark.skipif(mpirun_path() is None, reason="no mpirun")
def test_sheared_gas_same_on_1_2_3_ranks(tmp_path):
    """Lees-Edwards shear with a tilt flip inside the 500 steps: 1, 2 (sheared
    x-slabs) and 3 ranks (y-slabs) agree to round-off."""
    _tilted_gas(tmp_path / "data.gas", 23.0, rate=0.05)
    res = {}
    for n, procs in ((1, ""), (2, "processors 2 1"), (3, "processors 1 3")):
        work = tmp_path / f"np{n}"
        work.mkdir()
        (work / "data.gas").write_text((tmp_path / "data.gas").read_text())
        text = SHEAR.format(procs=procs, gn=5.0, mu=0.5, rate=0.05, every=500,
                            steps=500)
        proc = run_dem2d(text, str(work), nprocs=n)
        frames = read_dump(str(work / "shear.dump"))
        res[n] = frames[500]["data"]
        log = proc.stdout
    assert "xy xz yz" in (tmp_path / "np1" / "shear.dump").read_text()
    # the tilt flipped: 23 + 0.05 * 48 * 1.0 = 25.4 > 24  ->  25.4 - 48
    last = [l for l in log.splitlines() if l.strip().startswith("500 ")][0].split()
    assert float(last[5]) == pytest.approx(25.4 - 48.0)
    for n in (2, 3):
        a, b = res[1], res[n]
        np.testing.assert_array_equal(a[:, 0], b[:, 0])
        assert np.abs(a[:, 1:5] - b[:, 1:5]).max() <= 1e-9
        scale = np.abs(a[:, 5:7]).max()
        assert np.abs(a[:, 5:7] - b[:, 5:7]).max() <= 1e-8 * scale


def test_steady_shear_linear_profile(tmp_path):
    """Elastic rod gas sheared at a constant rate (Lees-Edwards): the mean
    streaming velocity <vx>(y) is linear with slope = the imposed rate."""
    rate = 0.02
    _tilted_gas(tmp_path / "data.gas", 0.0, rate=rate, seed=7)
    text = SHEAR.format(procs="", gn=0.0, mu=0.0, rate=rate, every=50, steps=3000)
    text = text.replace("read_data data.gas\n", "read_data data.gas\n")
    run_dem2d(text, str(tmp_path))
    frames = read_dump(str(tmp_path / "shear.dump"))
    nb = 6
    sums, sq, cnt = np.zeros(nb), np.zeros(nb), np.zeros(nb)
    for step, fr in frames.items():
        if step < 1000:
            continue
        d = fr["data"]
        b = np.clip((d[:, 2] / 48.0 * nb).astype(int), 0, nb - 1)
        np.add.at(sums, b, d[:, 3])
        np.add.at(sq, b, d[:, 3] ** 2)
        np.add.at(cnt, b, 1)
    mean = sums / cnt
    nframes = sum(1 for step in frames if step >= 1000)
    # a dilute gas keeps its velocities for the whole run: count each rod once
    err = np.sqrt((sq / cnt - mean ** 2) / (cnt / nframes))
    yc = (np.arange(nb) + 0.5) * 48.0 / nb
    A = np.vstack([yc, np.ones(nb)]).T
    Aw = A / err[:, None]
    (slope, icpt), *_ = np.linalg.lstsq(Aw, mean / err, rcond=None)
    slope_err = float(np.sqrt(np.linalg.inv(Aw.T @ Aw)[0, 0]))
    chi2 = float(np.sum(((A @ [slope, icpt]) - mean) ** 2 / err ** 2))
    assert abs(slope - rate) < 3.0 * slope_err and slope_err < 0.5 * rate
    assert chi2 < 3.0 * (nb - 2) + 6.0


def _pair_distances(sim):
    """All centre-centre minimum-image distances, by tag pair."""
    atom, dom = sim.atom, sim.domain
    n = atom.nlocal
    order = np.argsort(atom.tag[:n])
    x = atom.x[:n][order]
    dx = x[:, None, :] - x[None, :, :]
    # minimum image by brute force over the image lattice (tilt included)
    best = np.full(dx.shape[:2], np.inf)
    for ix in (-2, -1, 0, 1, 2):
        for iy in (-1, 0, 1):
            d = dx + dom.image_shift(np.array([ix, iy]))
            best = np.minimum(best, np.hypot(d[..., 0], d[..., 1]))
    return best


def test_tilt_flip_keeps_distances(tmp_path):
    """Crossing xy = Lx/2 flips the tilt to xy - Lx: the rods are re-wrapped,
    their unwrapped positions shift by whole lattice vectors only, every
    rod-rod distance is unchanged and the neighbor list is rebuilt."""
    _tilted_gas(tmp_path / "data.gas", 23.9, temperature=0.0)
    s = Scene(str(tmp_path / "data.gas"), GAS.format(gn=0.0, mu=0.0) +
              "fix 2 all deform 1 xy vel 1.0 remap x\n", boundary="p p p")
    s.run(49)                       # xy = 23.998 < 24
    sim = s.sim
    assert sim.domain.xy == pytest.approx(23.998)
    before = _pair_distances(sim)
    builds = sim.neighbor.ncalls
    s.run(5)                        # xy = 24.008 > Lx/2 -> flips to -23.992
    assert sim.domain.xy == pytest.approx(23.998 + 0.010 - 48.0, abs=1e-9)
    after = _pair_distances(sim)
    lam = sim.domain.x2lamda(sim.atom.x[:sim.atom.nlocal])
    assert lam.min() >= 0.0 and lam.max() < 1.0
    # remap x shears the rods by the tilt change of five steps (0.01)
    np.testing.assert_allclose(after, before, atol=0.011)
    s.run(1)
    assert sim.neighbor.ncalls > builds


def test_flip_alone_leaves_distances_unchanged(tmp_path):
    """The flip itself (no deformation in between): distances identical to
    round-off, unwrapped positions identical."""
    _tilted_gas(tmp_path / "data.gas", 20.0, temperature=0.0)
    s = Scene(str(tmp_path / "data.gas"), GAS.format(gn=0.0, mu=0.0) +
              "fix 2 all deform 1 xy final 20.0\n", boundary="p p p")
    s.run(0)
    sim = s.sim
    before = _pair_distances(sim)
    unwrapped = sim.domain.unmap(s.by_tag("x"), s.by_tag("image"))
    sim.modify.get_fix("2").flip_tilt(1, 20.0 - 48.0)
    assert sim.domain.xy == -28.0 + 0.0
    np.testing.assert_allclose(_pair_distances(sim), before, atol=1e-10)
    np.testing.assert_allclose(sim.domain.unmap(s.by_tag("x"), s.by_tag("image")),
                               unwrapped, atol=1e-10)
    lam = sim.domain.x2lamda(sim.atom.x[:sim.atom.nlocal])
    assert lam.min() >= 0.0 and lam.max() < 1.0
    s.run(10)                       # and the run goes on in the flipped box


def test_contact_force_continuous_across_sheared_boundary(tmp_path):
    """Rod A rides the top of a Lees-Edwards box with the streaming velocity
    there (vx = dxy/dt), touching rod B at rest at the bottom through the
    y boundary; A crosses the boundary (wrapped, velocity remapped by -dxy/dt).
    The damped frictional contact force on B has no jump at the crossing, and
    none of it is sliding friction (the images do not slip)."""
    rate, L = 0.5, 20.0
    x = [(10.0, 19.97), (10.0, 0.42)]
    data = rods_data(tmp_path / "d", (0.0, L, 0.0, L), x, 0.0, 4.0,
                     v=[(rate * L, 0.4), (0.0, 0.4)])
    text = open(data).read()
    open(data, "w").write(text.replace("zlo zhi\n", "zlo zhi\n0 0 0 xy xz yz\n", 1))
    s = Scene(data, """pair_style line/gran/hooke/history 20 NULL 2.0 NULL 0.5 1
pair_coeff * * 0.5 0.5
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
fix 2 all deform 1 xy erate {rate} remap v
timestep 0.002
""".format(rate=rate), boundary="p p p")
    s.run(0)
    fs, ys = [], []
    for _ in range(120):
        s.run(1)
        fs.append(s.by_tag("f")[1])
        ys.append(s.by_tag("x")[0, 1])
    fs, ys = np.array(fs), np.array(ys)
    cross = int(np.flatnonzero(np.diff(ys) < -10)[0])     # A wrapped to the bottom
    assert 20 < cross < 100
    assert s.by_tag("v")[0, 0] == pytest.approx(0.0, abs=1e-3)   # remapped
    fy = fs[:, 1]
    assert fy.min() > 0.1                     # in contact all along
    d1 = np.abs(np.diff(fs, axis=0)).max(axis=1)
    assert d1[cross - 2:cross + 3].max() <= 2.0 * np.median(d1) + 1e-12
    # (a ghost without the velocity shift would slide at dxy/dt: mu fn ~ fy/2)
    assert np.abs(fs[:, 0]).max() < 1e-2 * fy.max()


def test_compute_nematic(tmp_path):
    x = [(5.0 + 6 * i, 5.0 + 7 * j) for i in range(4) for j in range(4)]
    for theta, S, phi in (([0.3] * 16, 1.0, 0.3),
                          ([0.3, 0.3 + np.pi / 2] * 8, 0.0, None),
                          ([np.pi - 0.1, -0.1] * 8, 1.0, -0.1)):
        th = np.array(theta)
        th = np.where(th > np.pi, th - 2 * np.pi, th)
        data = rods_data(tmp_path / "d", (0.0, 30.0, 0.0, 30.0), x, th, 2.0)
        s = Scene(data, GAS.format(gn=0.0, mu=0.0) + "compute S all nematic\n",
                  boundary="p p p")
        s.run(0)
        val = s.sim.modify.get_compute("S").vector()
        assert val[0] == pytest.approx(S, abs=1e-12)
        if phi is not None:
            assert val[1] == pytest.approx(phi, abs=1e-12)
