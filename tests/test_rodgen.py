"""tools/rodgen.py: non-crossing random rods, data files that LAMMPS reads back."""

import os
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
for p in (ROOT, os.path.dirname(os.path.abspath(__file__))):
    if p not in sys.path:
        sys.path.insert(0, p)

from tools import rodgen  # noqa: E402
from lammps_ref import have_lmp, run_lmp, read_dump, read_thermo, dump_column  # noqa: E402

needs_lmp = pytest.mark.skipif(not have_lmp(), reason="LAMMPS lmp not available")


# ---------------------------------------------------------------- geometry

def test_segment_distance_cases():
    sd = rodgen.segment_distance
    o, ex = np.array([0.0, 0.0]), np.array([1.0, 0.0])
    assert sd(o, ex, [0.5, -1.0], [0.5, 1.0]) == 0.0              # crossing
    assert sd(o, ex, [2.0, 0.0], [3.0, 0.0]) == pytest.approx(1.0)  # collinear gap
    assert sd(o, ex, [0.2, 0.0], [3.0, 0.0]) == 0.0              # collinear overlap
    assert sd(o, ex, [0.5, 0.7], [0.6, 2.0]) == pytest.approx(0.7)  # T shape
    assert sd(o, ex, [0.0, 2.0], [1.0, 2.0]) == pytest.approx(2.0)  # parallel
    assert sd(o, ex, [2.0, 1.0], [3.0, 5.0]) == pytest.approx(np.sqrt(2.0))
    assert sd(o, ex, [1.0, 0.0], [1.0, 3.0]) == 0.0              # touching
    # vectorised against a dense sampling of both segments
    rng = np.random.default_rng(5)
    p1, q1, p2, q2 = (rng.uniform(-2, 2, (400, 2)) for _ in range(4))
    d = sd(p1, q1, p2, q2)
    t = np.linspace(0, 1, 301)
    a = p1[:, None, :] + t[None, :, None] * (q1 - p1)[:, None, :]
    b = p2[:, None, :] + t[None, :, None] * (q2 - p2)[:, None, :]
    brute = np.sqrt(((a[:, :, None, :] - b[:, None, :, :]) ** 2).sum(-1)).min(axis=(1, 2))
    assert np.all(d <= brute + 1e-12)
    assert np.all(brute - d < 0.02)


def _brute_min_distance(r):
    """O(n^2) periodic minimum distance, computed independently of rodgen's
    RSA kernels (explicit 3x3 images, generic segment_distance)."""
    x, th, ln = r["x"], r["theta"], r["length"]
    xlo, xhi, ylo, yhi = r["box"]
    lx, ly = xhi - xlo, yhi - ylo
    e1, e2 = rodgen.rod_endpoints(x, th, ln)
    n = len(th)
    i, j = np.triu_indices(n, k=1)
    best = np.inf
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            s = np.array([sx * lx, sy * ly])
            d = rodgen.segment_distance(e1[i], e2[i], e1[j] + s, e2[j] + s)
            best = min(best, float(d.min()))
    return best


# ---------------------------------------------------------------- generator

@pytest.mark.parametrize("phi,gap", [(0.3, 0.0), (0.2, 0.25)])
def test_non_crossing_bruteforce(phi, gap):
    r = rodgen.random_rods(300, 5.0, phi, thickness=1.0, seed=11, min_gap=gap)
    assert r["x"].shape == (300, 2) and r["theta"].shape == (300,)
    assert _brute_min_distance(r) >= 1.0 + gap
    assert rodgen.min_pair_distance_bruteforce(r) >= 1.0 + gap


def test_tiny_box_images():
    # box side < 2 * (length + thickness): several images are in reach
    for seed in range(5):
        r = rodgen.random_rods(5, 4.0, 0.25, thickness=1.0, seed=seed)
        assert r["box"][1] < 2 * 5.0
        assert _brute_min_distance(r) >= 1.0
    with pytest.raises(ValueError):
        rodgen.random_rods(1, 5.0, 0.9)       # rod would touch its own image


def test_area_fraction_and_box():
    n, length, t, phi = 500, 5.0, 1.0, 0.3
    r = rodgen.random_rods(n, length, phi, thickness=t, seed=3)
    xlo, xhi, ylo, yhi = r["box"]
    assert xhi - xlo == pytest.approx(yhi - ylo)
    assert n * length * t / ((xhi - xlo) * (yhi - ylo)) == pytest.approx(phi, rel=1e-12)
    assert np.all(r["x"][:, 0] >= xlo) and np.all(r["x"][:, 0] < xhi)
    assert np.all(r["x"][:, 1] >= ylo) and np.all(r["x"][:, 1] < yhi)
    assert np.all(r["length"] == length)
    # thicker rods at the same phi: bigger box per rod area
    r2 = rodgen.random_rods(100, 5.0, 0.2, thickness=0.5, seed=3)
    assert 100 * 5.0 * 0.5 / (r2["box"][1] ** 2) == pytest.approx(0.2)
    assert _brute_min_distance(r2) >= 0.5


def test_reproducible_by_seed():
    a = rodgen.random_rods(400, 5.0, 0.3, seed=7)
    b = rodgen.random_rods(400, 5.0, 0.3, seed=7)
    c = rodgen.random_rods(400, 5.0, 0.3, seed=8)
    assert np.array_equal(a["x"], b["x"]) and np.array_equal(a["theta"], b["theta"])
    assert not np.array_equal(a["x"], c["x"])


def test_uniform_orientations():
    r = rodgen.random_rods(2000, 5.0, 0.1, seed=4)
    # nematic order parameter of an isotropic 2d set is O(1/sqrt(n))
    s = abs(np.mean(np.exp(2j * r["theta"])))
    assert s < 0.1


def test_too_dense_raises():
    with pytest.raises(RuntimeError):
        rodgen.random_rods(200, 5.0, 0.9, seed=1, max_attempts=20000)


def test_large_n_is_quick():
    import time
    t0 = time.perf_counter()
    r = rodgen.random_rods(20000, 5.0, 0.3, seed=1)
    assert time.perf_counter() - t0 < 30.0
    assert len(r["theta"]) == 20000


def test_thermal_velocities():
    n, T, m, length = 20000, 1.5, 5.0, 5.0
    v, w = rodgen.thermal_velocities(n, T, m, length, seed=9)
    assert v.shape == (n, 2) and w.shape == (n,)
    assert np.allclose((m * v).sum(axis=0), 0.0, atol=1e-9)
    assert 0.5 * m * (v ** 2).sum() / n == pytest.approx(T, rel=0.03)  # 2 dof
    inertia = m * length ** 2 / 12.0
    assert 0.5 * inertia * (w ** 2).mean() == pytest.approx(0.5 * T, rel=0.03)
    v2, w2 = rodgen.thermal_velocities(n, T, m, length, seed=9)
    assert np.array_equal(v, v2) and np.array_equal(w, w2)
    v3, w3 = rodgen.thermal_velocities(100, T, m, length, seed=9, exact=True)
    assert np.allclose(v3.sum(axis=0), 0.0, atol=1e-12)
    assert m * (v3 ** 2).sum() / (2 * 100 - 2) == pytest.approx(T, rel=1e-12)
    assert inertia * (w3 ** 2).sum() / 100 == pytest.approx(T, rel=1e-12)


def test_write_data_format(tmp_path):
    r = rodgen.random_rods(10, 5.0, 0.2, seed=1)
    v, w = rodgen.thermal_velocities(10, 1.0, 5.0, 5.0, seed=2)
    path = tmp_path / "data.rods"
    rodgen.write_data(path, r, velocities=v, omega=w, types=[1] * 9 + [2], density=2.0)
    text = path.read_text().splitlines()
    assert "10 atoms" in text and "10 lines" in text and "2 atom types" in text
    assert "-0.5 0.5 zlo zhi" in text
    a = text.index("Atoms # line")
    first = text[a + 2].split()
    assert first[:5] == ["1", "1", "1", "1", "2"] and first[7] == "0"
    li = text.index("Lines")
    e1, e2 = rodgen.endpoints_not_shorter(r["x"], r["theta"], r["length"])
    row = [float(s) for s in text[li + 2].split()]
    assert row == [1.0, e1[0, 0], e1[0, 1], e2[0, 0], e2[0, 1]]
    # centre written = midpoint of the written ends (what LAMMPS resets x to)
    assert float(first[5]) == 0.5 * (e1[0, 0] + e2[0, 0])
    assert float(first[6]) == 0.5 * (e1[0, 1] + e2[0, 1])
    assert abs(float(first[5]) - r["x"][0, 0]) < 1e-12
    vi = text.index("Velocities")
    vrow = [float(s) for s in text[vi + 2].split()]
    assert vrow == [1.0, v[0, 0], v[0, 1], 0.0, 0.0, 0.0, w[0]]


def test_written_length_not_below_nominal():
    # pair line/lj uses int(length/size) + 1 sub-particles: length 5, size 1
    # must give 6 for every rod, so the recomputed length must not be 5 - ulp
    r = rodgen.random_rods(2000, 5.0, 0.3, seed=1)
    e1, e2 = rodgen.rod_endpoints(r["x"], r["theta"], r["length"])
    raw = rodgen.line_geometry_from_ends(e1, e2)[0]
    assert (raw < 5.0).any()          # plain endpoints do fall short sometimes
    f1, f2 = rodgen.endpoints_not_shorter(r["x"], r["theta"], r["length"])
    length, theta, centre = rodgen.line_geometry_from_ends(f1, f2)
    assert np.all(length >= 5.0) and np.all(length - 5.0 < 1e-12)
    assert np.all(np.floor(length / 1.0).astype(int) + 1 == 6)
    assert np.max(np.abs(centre - r["x"])) < 1e-12
    dth = np.angle(np.exp(1j * (theta - r["theta"])))
    assert np.max(np.abs(dth)) < 1e-9


# ---------------------------------------------------------------- LAMMPS

_READ = """units lj
dimension 2
atom_style line
boundary p p p
read_data data.rods
compute e all property/atom end1x end1y end2x end2y
compute m all property/atom mass
dump d all custom 1 dump.rods id type mol x y c_e[1] c_e[2] c_e[3] c_e[4] c_m vx vy omegaz
dump_modify d sort id format float %.17g
pair_style line/lj 7.5
pair_coeff * * 1.0 1.0 1.0 1.0 2.5
fix 2 all enforce2d
thermo_style custom step atoms temp pe
run 0
"""


@needs_lmp
def test_lammps_reads_data_file(tmp_path):
    n = 300
    r = rodgen.random_rods(n, 5.0, 0.3, seed=21)
    density = 1.3
    mass = density * r["length"]
    v, w = rodgen.thermal_velocities(n, 1.0, mass, r["length"], seed=22)
    rodgen.write_data(tmp_path / "data.rods", r, velocities=v, omega=w, density=density)
    proc = run_lmp(_READ, tmp_path)
    out = proc.stdout
    assert f"  {n} atoms" in out and f"  {n} lines" in out
    assert f"  {n} velocities" in out
    th = read_thermo(tmp_path / "log.lammps")
    assert th[-1]["Atoms"][0] == n

    frame = read_dump(tmp_path / "dump.rods")[0]
    assert frame["natoms"] == n
    assert np.array_equal(dump_column(frame, "id"), np.arange(1, n + 1))
    e1, e2 = rodgen.rod_endpoints(r["x"], r["theta"], r["length"])
    got = np.stack([dump_column(frame, f"c_e[{k}]") for k in (1, 2, 3, 4)], axis=1)
    assert np.max(np.abs(got - np.hstack([e1, e2]))) < 1e-12
    assert np.max(np.abs(dump_column(frame, "x") - r["x"][:, 0])) < 1e-12
    assert np.max(np.abs(dump_column(frame, "y") - r["x"][:, 1])) < 1e-12
    assert np.allclose(dump_column(frame, "c_m"), mass, rtol=1e-12)
    assert np.allclose(dump_column(frame, "vx"), v[:, 0], rtol=0, atol=1e-15)
    assert np.allclose(dump_column(frame, "omegaz"), w, rtol=0, atol=1e-15)
    bounds = frame["box"]["bounds"]
    assert np.allclose(bounds[:2], [[0, r["box"][1]], [0, r["box"][3]]], rtol=1e-15)
    assert np.allclose(bounds[2], [-0.5, 0.5])


@needs_lmp
def test_multiframe_dump_and_thermo(tmp_path):
    r = rodgen.random_rods(200, 5.0, 0.3, seed=5)
    v, w = rodgen.thermal_velocities(200, 1.0, 5.0, 5.0, seed=6, exact=True)
    rodgen.write_data(tmp_path / "data.rods", r, velocities=v, omega=w)
    script = _READ.replace("dump d all custom 1", "dump d all custom 5").replace(
        "run 0", "fix 1 all nve/line\nthermo 5\ntimestep 0.001\nrun 10\nrun 5")
    run_lmp(script, tmp_path, var={"unused": "1"})
    frames = read_dump(tmp_path / "dump.rods")
    assert sorted(frames) == [0, 5, 10, 15]
    assert all(f["data"].shape == (200, 13) for f in frames.values())
    blocks = read_thermo(tmp_path / "log.lammps")
    assert len(blocks) == 2
    assert list(blocks[0]["Step"]) == [0, 5, 10] and list(blocks[1]["Step"]) == [10, 15]
    assert blocks[0]["Step"].dtype.kind == "i" and blocks[0]["Temp"].dtype.kind == "f"
    assert blocks[0]["Temp"][0] == pytest.approx(1.0, abs=1e-6)


@needs_lmp
def test_default_scene_runs(tmp_path):
    inputs = os.path.join(ROOT, "inputs")
    data = os.path.join(inputs, "data.rods")
    if not os.path.exists(data):
        pytest.skip("inputs/data.rods not generated")
    with open(data) as fh:
        head = [next(fh) for _ in range(8)]
    assert "2000 atoms\n" in head and "2000 lines\n" in head
    with open(os.path.join(inputs, "in.rods")) as fh:
        script = fh.read()
    assert "read_data       ${datafile}" in script and "pair_style      line/lj 7.5" in script
    assert "run             1000" in script
    # same script, shorter run, data file passed by variable from another directory
    run_lmp(script.replace("run             1000", "run             200"), tmp_path,
            var={"datafile": data})
    t = read_thermo(tmp_path / "log.lammps")[0]
    assert list(t["Step"]) == [0, 100, 200]
    assert t["Temp"][0] == pytest.approx(1.0, abs=1e-7)
    assert t["c_rke"][0] == pytest.approx(0.5, abs=1e-7)
    e = t["KinEng"] + t["c_rke"] + t["PotEng"]
    assert abs(e[-1] - e[0]) < 0.01          # per atom, 200 steps of dt 0.001
