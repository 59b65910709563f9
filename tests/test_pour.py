"""fix pour for rods: counts, length distributions, no overlaps at insertion,
the same rods on 1, 2 and 3 ranks, free fall, and restarts mid-pour.

The dumps are written at the insertion steps (the fix is defined at step
nfreq - 1, so insertions fall on multiples of nfreq): a rod inserted at step s
has not drifted yet at the end of step s, so the dumped positions are the
inserted ones.
"""

import math
import re

import numpy as np
import pytest

from lammps_ref import mpirun_path
from scenes import run_dem2d

needs_mpirun = pytest.mark.skipif(mpirun_path() is None, reason="no mpirun")

DT, G, VY, H_REGION = 0.004, 1.0, -1.0, 4.0


def nfreq_expected(vy=VY, g=G, height=H_REGION, dt=DT):
    """LAMMPS's fall time through the region from its top at vy, in steps."""
    t = (vy + math.sqrt(vy * vy + 2.0 * g * height)) / g
    return int(t / dt + 0.5)


NFREQ = nfreq_expected()          # 500
POLY = ((2.0, 0.25), (3.0, 0.45), (4.0, 0.30))

GRAN = """units lj
dimension 2
atom_style line
boundary {boundary} f p
region box block 0 {lx} 0 30 -0.5 0.5
create_box 1 box
region feed block {rx} 20 24 -0.5 0.5
"""
MODEL = """pair_style line/gran/hooke/history 1.0e3 NULL 20.0 NULL 0.5 1
pair_coeff * * 1.0 1.0
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
timestep {dt}
"""

# rods poured into a periodic-x box (the region spans x, so rods near x = 0
# and x = 80 see each other's periodic images), onto a frictional floor
POUR = GRAN.format(boundary="p", lx=80, rx="0 80") + "group poured empty\n" + \
    MODEL.format(dt=DT) + f"""fix 1 poured nve/line
fix 2 all gravity {G} vector 0 -1 0
fix 3 all wall/gran hooke/history 1.0e3 NULL 20.0 NULL 0.5 1 yplane 0 NULL
reset_timestep {NFREQ - 1}
fix ins poured pour 160 1 4767 region feed vol 0.2 50 vel -0.5 0.5 {VY} &
    dens 0.8 1.2 length poly 3 {' '.join(f'{l} {p}' for l, p in POLY)}
dump 1 all custom {NFREQ} pour.dump id type x y vx vy theta length mass
dump_modify 1 sort id format float %.17g
thermo_style custom step atoms
thermo {NFREQ}
run {{steps}}
"""

# 12 rods that never move (not integrated) sit in the insertion region:
# every insertion must avoid them and whatever has landed on them; walls at
# x = 0 and 60, the region 2..58 (whole rods inside it); lengths in a range.
# A faster feed (shorter nfreq) keeps the 3-rank run short.
VY_SHELF = -4.0
NFREQ_SHELF = nfreq_expected(vy=VY_SHELF)      # 225
SHELF = GRAN.format(boundary="f", lx=60, rx="2 58") + \
    "create_lines 12 type 1 length 3.0 thickness 1.0 density 1.0 region feed seed 7\n" + \
    "group poured empty\n" + MODEL.format(dt=DT) + f"""fix 1 poured nve/line
fix 2 all gravity {G} vector 0 -1 0
fix 3 all wall/gran hooke/history 1.0e3 NULL 20.0 NULL 0.5 1 xplane 0 60
fix 4 all wall/gran hooke/history 1.0e3 NULL 20.0 NULL 0.5 1 yplane 0 NULL
reset_timestep {NFREQ_SHELF - 1}
fix ins poured pour 200 1 99 region feed vol 0.25 50 vel -0.5 0.5 {VY_SHELF} &
    length range 1.5 4.5
dump 1 all custom {NFREQ_SHELF} shelf.dump id type x y vx vy theta length
dump_modify 1 sort id format float %.17g
thermo_style custom step atoms
thermo {NFREQ_SHELF}
run {2 * NFREQ_SHELF + 1}
"""


def read_dump(path):
    """{step: {field: array}} of a LAMMPS text dump."""
    frames = {}
    lines = open(path).read().splitlines()
    i = 0
    while i < len(lines):
        step = int(lines[i + 1])
        n = int(lines[i + 3])
        fields = lines[i + 8].split()[2:]
        rows = np.array([[float(w) for w in s.split()] for s in lines[i + 9:i + 9 + n]])
        rows = rows.reshape(n, len(fields))
        frames[step] = {f: rows[:, k] for k, f in enumerate(fields)}
        i += 9 + n
    return frames


def thermo_atoms(stdout):
    """(step, atoms) rows of the thermo output."""
    return [(int(a), int(b)) for a, b in re.findall(r"^\s+(\d+)\s+(\d+)\s*$", stdout,
                                                   re.M)]


def stadium_distances(fr, i, j, lx=None):
    """Segment distances between rods i[k] and j[k] (independent NumPy code:
    the four end-to-segment distances, 0 when the segments cross); periodic
    minimum image in x when lx is given."""
    x = np.column_stack([fr["x"], fr["y"]])
    t = np.column_stack([np.cos(fr["theta"]), np.sin(fr["theta"])]) * \
        (0.5 * fr["length"])[:, None]
    d = x[j] - x[i]
    if lx is not None:
        d[:, 0] -= lx * np.round(d[:, 0] / lx)
    a1, a2 = -t[i], t[i]
    b1, b2 = d - t[j], d + t[j]

    def point_seg(p, s1, s2):
        e = s2 - s1
        u = np.clip(np.einsum("ij,ij->i", p - s1, e) / np.einsum("ij,ij->i", e, e),
                    0.0, 1.0)
        return np.linalg.norm(p - s1 - u[:, None] * e, axis=1)

    dist = np.minimum.reduce([point_seg(a1, b1, b2), point_seg(a2, b1, b2),
                              point_seg(b1, a1, a2), point_seg(b2, a1, a2)])

    def side(p, s1, s2):
        e, w = s2 - s1, p - s1
        return e[:, 0] * w[:, 1] - e[:, 1] * w[:, 0]

    cross = (side(b1, a1, a2) * side(b2, a1, a2) < 0) & \
        (side(a1, b1, b2) * side(a2, b1, b2) < 0)
    return np.where(cross, 0.0, dist)


def new_rod_pairs(fr, before):
    """Index pairs (new rod, any other rod) of a frame; new = tag > before."""
    n = len(fr["id"])
    new = np.flatnonzero(fr["id"] > before)
    i, j = np.meshgrid(new, np.arange(n), indexing="ij")
    keep = i.ravel() != j.ravel()
    return i.ravel()[keep], j.ravel()[keep]


@pytest.fixture(scope="module")
def pour(tmp_path_factory):
    work = tmp_path_factory.mktemp("pour")
    proc = run_dem2d(POUR.format(steps=9 * NFREQ + 1), work)   # to step 10 NFREQ
    return proc.stdout, read_dump(work / "pour.dump")


@pytest.fixture(scope="module")
def shelf(tmp_path_factory):
    out = {}
    for n in (1, 2, 3):
        if n > 1 and mpirun_path() is None:
            continue
        work = tmp_path_factory.mktemp(f"shelf{n}")
        proc = run_dem2d(SHELF, work, nprocs=n)
        out[n] = (proc.stdout, read_dump(work / "shelf.dump"))
    return out


def test_insertion_schedule_and_count(pour):
    stdout, frames = pour
    # LAMMPS's nfreq (fall time through the region) and nper (area fraction
    # of the region over the area of a mean poly rod of thickness 1)
    area_one = sum(p * l for l, p in POLY) * 1.0 + math.pi / 4
    nper = int(0.2 * 80 * H_REGION / area_one)
    assert f"Particle insertion: {nper} every {NFREQ} steps, 160 by step " \
           f"{NFREQ + (160 - 1) // nper * NFREQ}" in stdout
    counts = dict(thermo_atoms(stdout))
    for k in range(1, 160 // nper + 1):
        assert counts[k * NFREQ] == k * nper, counts
    assert max(counts) == 10 * NFREQ and counts[10 * NFREQ] == 160
    assert "WARNING" not in stdout
    fr = frames[10 * NFREQ]
    assert np.array_equal(np.sort(fr["id"]), np.arange(1, 161))


def test_lengths_densities_velocities(pour):
    _, frames = pour
    last = frames[10 * NFREQ]
    lengths = last["length"]
    values = np.array([l for l, _ in POLY])
    assert np.all(np.min(np.abs(lengths[:, None] - values[None, :]), axis=1) == 0)
    n = len(lengths)
    for l, p in POLY:
        frac = np.mean(lengths == l)
        assert abs(frac - p) < 3.5 * math.sqrt(p * (1 - p) / n), (l, frac, p)
    dens = last["mass"] / lengths
    assert dens.min() >= 0.8 and dens.max() <= 1.2 and dens.std() > 0.05
    # at each insertion: vx in [vxlo, vxhi], vy = the fall from the region's
    # top at VY, plus the half kick of the insertion step; angles uniform
    prev, cos2 = 0, []
    for step in sorted(frames)[:10]:
        fr = frames[step]
        new = fr["id"] > prev
        prev = fr["id"].max()
        assert np.all(np.abs(fr["vx"][new]) <= 0.5)
        vy = -np.sqrt(VY * VY + 2 * G * (24.0 - fr["y"][new])) - 0.5 * G * DT
        assert np.allclose(fr["vy"][new], vy, rtol=0, atol=1e-12)
        assert np.all((fr["y"][new] >= 20.0) & (fr["y"][new] <= 24.0))
        cos2.extend(np.cos(2 * fr["theta"][new]))
    assert abs(np.mean(cos2)) < 4 / math.sqrt(len(cos2))


def test_no_overlap_at_insertion_periodic(pour):
    _, frames = pour
    prev, closest = 0, np.inf
    for step in sorted(frames)[:10]:
        fr = frames[step]
        i, j = new_rod_pairs(fr, prev)
        dist = stadium_distances(fr, i, j, lx=80.0)
        closest = min(closest, dist.min())
        prev = fr["id"].max()
    assert closest >= 1.0, closest
    assert closest < 1.1          # rods do come close: the check is exercised


def test_no_overlap_with_resting_rods_and_walls(shelf):
    stdout, frames = shelf[1]
    assert "Less insertions than requested" in stdout    # the region fills up
    prev, closest, near_static = 12, np.inf, 0
    for step in sorted(frames):
        fr = frames[step]
        if fr["id"].max() == prev:
            continue
        i, j = new_rod_pairs(fr, prev)
        dist = stadium_distances(fr, i, j)
        closest = min(closest, dist.min())
        near_static += int(np.sum((fr["id"][j] <= 12) & (dist < 1.5)))
        new = fr["id"] > prev
        # whole rods inside the region's x range (walls at 0 and 60)
        ext = 0.5 * fr["length"][new] * np.abs(np.cos(fr["theta"][new])) + 0.5
        assert np.all(fr["x"][new] - ext >= 2.0) and np.all(fr["x"][new] + ext <= 58.0)
        assert np.all((fr["length"][new] >= 1.5) & (fr["length"][new] <= 4.5))
        prev = fr["id"].max()
    assert closest >= 1.0, closest
    assert near_static > 5           # new rods were placed close to the fixed ones


@needs_mpirun
@pytest.mark.parametrize("nprocs", [2, 3])
def test_same_rods_on_1_2_3_ranks(shelf, nprocs):
    ref, got = shelf[1][1], shelf[nprocs][1]
    assert sorted(ref) == sorted(got)
    for step in ref:
        a, b = ref[step], got[step]
        assert np.array_equal(a["id"], b["id"])          # sorted by id
        for f in ("x", "y", "theta", "length", "vx", "vy"):
            assert np.allclose(a[f], b[f], rtol=0, atol=1e-9), (step, f)
    assert dict(thermo_atoms(shelf[1][0])) == dict(thermo_atoms(shelf[nprocs][0]))


FALL = GRAN.format(boundary="p", lx=80, rx="0 80") + MODEL.format(dt=DT) + f"""\
fix 1 all nve/line
fix 2 all gravity {G} vector 0 -1 0
fix ins all pour 6 1 5 region feed vol 0.08 50 vel -0.3 0.3 -2.0 length one 3 &
    theta fixed 30
dump 1 all custom 10 fall.dump id x y vx vy theta
dump_modify 1 sort id format float %.17g
run 400
"""


def test_free_fall(tmp_path):
    """No contacts: every rod follows y0 + v0 t - g t^2/2 and x0 + vx t from
    the insertion step (velocity Verlet is exact under constant force)."""
    run_dem2d(FALL, tmp_path)
    frames = read_dump(tmp_path / "fall.dump")
    assert len(frames[0]["id"]) == 0             # nothing before the first step
    steps = sorted(frames)[1:]
    first = frames[10]
    assert len(first["id"]) == 6
    assert np.allclose(first["theta"], math.radians(30), rtol=0, atol=1e-15)
    # inserted at step 1 at y0 with vy = -sqrt(2^2 + 2 g (top - y0)); the
    # dumps show the velocity after the half kick: v0 = vy - g dt/2
    t10 = 9 * DT
    v0 = first["vy"] + G * t10
    y0 = first["y"] - v0 * t10 + 0.5 * G * t10 ** 2
    assert np.allclose(v0, -np.sqrt(4.0 + 2 * G * (24.0 - y0)) - 0.5 * G * DT,
                       rtol=0, atol=1e-12)
    assert np.all((y0 >= 20.0) & (y0 <= 24.0))
    for step in steps:
        fr = frames[step]
        t = (step - 1) * DT
        assert np.allclose(fr["y"], y0 + v0 * t - 0.5 * G * t * t, rtol=0, atol=1e-10)
        assert np.allclose(fr["vy"], v0 - G * t, rtol=0, atol=1e-12)
        dx = fr["x"] - (first["x"] + first["vx"] * (t - t10))
        assert np.allclose(dx - 80.0 * np.round(dx / 80.0), 0.0, rtol=0, atol=1e-10)
    assert frames[steps[-1]]["y"].min() > 1.0        # never reached the floor


SETTINGS = MODEL.format(dt=DT).split("pair_style")[0] + """\
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
timestep {dt}
fix 1 poured nve/line
fix 2 all gravity {g} vector 0 -1 0
fix 3 all wall/gran hooke/history 1.0e3 NULL 20.0 NULL 0.5 1 yplane 0 NULL
{reset}fix ins poured pour 160 1 4767 region feed vol 0.2 50 vel -0.5 0.5 {vy} &
    dens 0.8 1.2 length poly 3 {poly}
dump 1 all custom {every} {dump} id x y vx vy theta length omegaz
dump_modify 1 sort id format float %.17g
thermo 100
"""


def test_restart_mid_pour(tmp_path):
    """A restart file written by ``restart N`` one step before the third
    insertion, read in a new process: the run goes on inserting the same rods
    at the same places as the uninterrupted run (bit for bit)."""
    poly = " ".join(f"{l} {p}" for l, p in POLY)
    mid, end = 3 * NFREQ - 1, 4 * NFREQ + 200
    common = dict(dt=DT, g=G, vy=VY, poly=poly, every=100)
    head = POUR.split("pair_style")[0] + "pair_style" + \
        MODEL.split("neighbor")[0].split("pair_style")[1]
    full = head + SETTINGS.format(reset=f"reset_timestep {NFREQ - 1}\n",
                                  dump="full.dump", **common) + \
        f"restart {mid} mid.*.h5\nrun {end - NFREQ + 1}\n"
    second = f"read_restart mid.{mid}.h5\nregion feed block 0 80 20 24 -0.5 0.5\n" + \
        SETTINGS.format(reset="", dump="second.dump", **common) + f"run {end - mid}\n"
    run_dem2d(full, tmp_path, input_name="in.full")
    proc = run_dem2d(second, tmp_path, input_name="in.second")
    assert "Particle insertion" in proc.stdout
    ref = read_dump(tmp_path / "full.dump")
    got = read_dump(tmp_path / "second.dump")
    assert sorted(got) == list(range(1500, end + 1, 100))
    assert len(ref[end]["id"]) == 4 * 16
    for step in got:
        assert np.array_equal(ref[step]["id"], got[step]["id"])
        for f in ("x", "y", "vx", "vy", "theta", "length", "omegaz"):
            assert np.array_equal(ref[step][f], got[step][f]), (step, f)


def test_pile_rods_never_interpenetrate(pour):
    """The box starts empty: the neighbor cutoff must already allow the
    longest rod pour inserts (else landed rods sink into each other)."""
    _, frames = pour
    fr = frames[10 * NFREQ]
    landed = np.flatnonzero(fr["y"] < 15.0)
    assert len(landed) > 60
    i, j = np.triu_indices(len(landed), 1)
    dist = stadium_distances(fr, landed[i], landed[j], lx=80.0)
    assert dist.min() > 0.9, dist.min()        # contact overlaps stay small
    assert np.sum(dist < 1.0) > 20             # a pile: many touching pairs
