"""compute contact/local, dump local and dump vtk/local (force chains).

Pressed rod pairs against the closed-form Hooke and Hertz laws; per-rod sums
of the contact forces against the pair forces (dump custom fx fy) and the
contact list on 1, 2 and 3 ranks; the time integral of the dissipated power
against the kinetic energy lost in a damped, frictional collision; a static
pile (sliding flags, force signs, pe) whose ParaView force-chain cells equal
the dump local rows.
"""

import io
import os
import subprocess
import sys

import numpy as np
import pytest
from mpi4py import MPI

from gran_scenes import Scene, rods_data
from lammps_ref import mpirun_path, read_dump
from scenes import ROOT

from dem2d.simulation import Simulation

vtk = pytest.importorskip("vtk")
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402

ALL = ("id1 id2 type1 type2 x y nx ny fn ft fx fy overlap slide power energy "
       "x1 y1 x2 y2").split()
KN = 1000.0


def read_local(path):
    """{step: (field names, rows)} of a LAMMPS dump local text file."""
    frames = {}
    lines = open(path).read().splitlines()
    i = 0
    while i < len(lines):
        assert lines[i] == "ITEM: TIMESTEP"
        assert lines[i + 2].startswith("ITEM: NUMBER OF ")
        assert lines[i + 4].startswith("ITEM: BOX BOUNDS")
        step, n = int(lines[i + 1]), int(lines[i + 3])
        label = lines[i + 2].split()[-1]
        head = lines[i + 8].split()
        assert head[:2] == ["ITEM:", label]
        fields = head[2:]
        rows = np.array([[float(w) for w in ln.split()]
                         for ln in lines[i + 9:i + 9 + n]]).reshape(n, len(fields))
        frames[step] = (fields, rows)
        i += 9 + n
    return frames


def by_pair(rows):
    """Rows sorted by (id1, id2)."""
    return rows[np.lexsort((rows[:, 1], rows[:, 0]))]


def local_dump_line(did, cid, n, every, path):
    cols = " ".join(f"c_{cid}[{k}]" for k in range(1, n + 1))
    return (f"dump {did} all local {every} {path} {cols}\n"
            f"dump_modify {did} format float %.17g\n")


# ---- pressed pairs: closed-form forces -------------------------------------------
@pytest.mark.parametrize("model", ["hooke", "hertz/history"])
def test_pressed_pairs_closed_form(tmp_path, model):
    """T (end on a side), end to end, side by side, at overlap delta, at rest."""
    d, delta, L = 1.0, 0.04, 5.0
    x = [(0.0, 0.0), (0.3, 0.5 * L + d - delta),          # T: end of 2 on 1
         (20.0, 0.0), (20.0 + L + d - delta, 0.0),        # end to end
         (40.0, 0.0), (40.0, d - delta)]                  # side by side
    theta = [0.0, np.pi / 2, 0.0, 0.0, 0.0, 0.0]
    data = rods_data(tmp_path / "data.p", (-10, 60, -10, 10), x, theta, L)
    dump = tmp_path / "c.dump"
    s = Scene(data, f"""pair_style line/gran/{model} {KN} NULL 10.0 NULL 0.5 1
pair_coeff * * {d} {d}
compute c all contact/local {' '.join(ALL)}
fix 1 all nve/line
{local_dump_line('d', 'c', len(ALL), 1, dump)}
thermo_style custom step pe
thermo_modify norm no
""")
    s.run(0)
    fields, rows = read_local(dump)[0]
    assert fields == [f"c_c[{k}]" for k in range(1, len(ALL) + 1)]
    got = {w: by_pair(rows)[:, k] for k, w in enumerate(ALL)}
    reff = 0.5 * 0.5 / 1.0
    poly = np.sqrt(delta * reff) if model != "hooke" else 1.0
    f1 = KN * delta * poly                                     # one touch
    e1 = (0.4 if model != "hooke" else 0.5) * KN * delta ** 2 * poly
    assert got["id1"].tolist() == [1, 3, 5] and got["id2"].tolist() == [2, 4, 6]
    # side by side touches at both ends: twice the force, one row
    np.testing.assert_allclose(got["fn"], [f1, f1, 2 * f1], rtol=1e-12)
    np.testing.assert_allclose(got["energy"], [e1, e1, 2 * e1], rtol=1e-12)
    np.testing.assert_allclose(got["overlap"], delta, rtol=1e-10)
    # normal from rod 2 to rod 1; contact point in the middle of the overlap
    np.testing.assert_allclose(np.c_[got["nx"], got["ny"]],
                               [(0, -1), (-1, 0), (0, -1)], atol=1e-12)
    mid = 0.5 * (d - delta)
    np.testing.assert_allclose(np.c_[got["x"], got["y"]],
                               [(0.3, mid), (20.0 + 0.5 * L + mid, 0.0), (40.0, mid)],
                               atol=1e-12)
    np.testing.assert_allclose(np.c_[got["fx"], got["fy"]],
                               [(0, -f1), (-f1, 0), (0, -2 * f1)], atol=1e-9)
    assert np.all(got["ft"] == 0) and np.all(got["power"] == 0)
    assert np.all(got["slide"] == 0)
    assert s.sim.output.thermo.keyword_value("pe") == pytest.approx(4 * e1, rel=1e-12)
    # the pair style applied exactly these forces
    f = s.by_tag("f")
    np.testing.assert_allclose(f[0::2], np.c_[got["fx"], got["fy"]], atol=1e-9)
    np.testing.assert_allclose(f[1::2], -np.c_[got["fx"], got["fy"]], atol=1e-9)


# ---- a landing pile on 1, 2 and 3 ranks --------------------------------------------
PILE = """units lj
dimension 2
atom_style line
boundary p f p
region box block 0 40 0 40 -0.5 0.5
create_box 1 box
region feed block 0 40 1 14 -0.5 0.5
create_lines 70 type 1 length 3.0 thickness 1.0 density 1.0 region feed seed 5
pair_style line/gran/hooke/history 1.0e4 NULL 100.0 NULL 0.5 1
pair_coeff * * 1.0 1.0
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
fix 2 all gravity 10.0 vector 0 -1 0
fix 3 all wall/gran hooke/history 1.0e4 NULL 100.0 NULL 0.5 1 yplane 0 NULL
compute c all contact/local {all}
{during}thermo 400
timestep 0.0015
run 800
undump l
unfix 2
unfix 3
dump a all custom 1 rods.dump id fx fy
dump_modify a sort id format float %.17g
{final}thermo_style custom step pe
thermo_modify norm no format float %.17g
run 0
"""


def run_pile(work, nprocs):
    work.mkdir()
    script = PILE.format(all=" ".join(ALL),
                         during=local_dump_line("l", "c", len(ALL), 200, "run.dump"),
                         final=local_dump_line("f", "c", len(ALL), 1, "final.dump"))
    (work / "in.pile").write_text(script)
    cmd = [sys.executable, "-m", "dem2d", "-in", "in.pile", "-log", "log.dem2d"]
    if nprocs > 1:
        cmd = [mpirun_path(), "-np", str(nprocs)] + cmd
    env = dict(os.environ, PYTHONPATH=ROOT)
    proc = subprocess.run(cmd, cwd=work, capture_output=True, text=True, env=env,
                          timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    pe = [ln.split() for ln in proc.stdout.splitlines() if ln.split()[:1] == ["800"]]
    return (read_local(work / "run.dump"), read_local(work / "final.dump")[800][1],
            read_dump(str(work / "rods.dump"))[800]["data"], float(pe[-1][1]))


@pytest.fixture(scope="module")
def piles(tmp_path_factory):
    base = tmp_path_factory.mktemp("pile")
    ranks = (1, 2, 3) if mpirun_path() else (1,)
    return {n: run_pile(base / f"np{n}", n) for n in ranks}


@pytest.mark.parametrize("nprocs", [1, 2, 3])
def test_contact_forces_sum_to_pair_forces(piles, nprocs):
    """At run 0 (no gravity, no walls) every rod's pair force is the sum of
    its contacts' forces (+ on rod 1, - on rod 2); pe is the sum of energies."""
    if nprocs not in piles:
        pytest.skip("no mpirun")
    _, rows, rods, pe = piles[nprocs]
    col = {w: rows[:, k] for k, w in enumerate(ALL)}
    assert len(rows) > 80
    total = np.zeros((int(rods[:, 0].max()) + 1, 2))
    fxy = np.c_[col["fx"], col["fy"]]
    np.add.at(total, col["id1"].astype(int), fxy)
    np.add.at(total, col["id2"].astype(int), -fxy)
    scale = np.abs(rods[:, 1:3]).max()
    assert np.abs(total[rods[:, 0].astype(int)] - rods[:, 1:3]).max() < 1e-12 * scale
    assert col["energy"].sum() == pytest.approx(pe, rel=1e-12)
    # fn, ft are the components of (fx, fy) along n and z x n
    np.testing.assert_allclose(np.hypot(col["fn"], col["ft"]), np.hypot(*fxy.T),
                               rtol=1e-12)
    # friction history is in use and some contacts slide while landing
    assert 0 < col["slide"].sum() < len(rows)


@pytest.mark.parametrize("nprocs", [2, 3])
def test_same_contacts_on_1_2_3_ranks(piles, nprocs):
    if nprocs not in piles:
        pytest.skip("no mpirun")
    ref, ref_final = piles[1][:2]
    got, got_final = piles[nprocs][:2]
    assert sorted(ref) == sorted(got) == list(range(0, 801, 200))
    frames = [(ref[s][1], got[s][1]) for s in ref] + [(ref_final, got_final)]
    assert sum(len(a) for a, _ in frames) > 250
    for a, b in frames:
        a, b = by_pair(a), by_pair(b)
        assert a.shape == b.shape
        assert np.array_equal(a[:, :4], b[:, :4])          # ids and types
        scale = np.maximum(np.abs(a).max(axis=0, initial=0), 1.0)   # per column
        assert np.all(np.abs(a - b) <= 1e-9 * scale)      # round-off of the run


# ---- energy balance of a damped, frictional collision -------------------------------------
def collide(tmp_path, model, dt, dump=True, newton="on"):
    """Oblique, spinning rods collide across a periodic boundary (rod 2 is
    seen through its image); returns (kinetic energy lost, trapezoidal
    integral of sum(power)) and the scene."""
    length, density = 3.0, 1.0
    x = [(4.3, 0.0), (-4.7 + 1.0, 2.45)]
    data = rods_data(tmp_path / "data.c", (-5, 5, -10, 10), x, [0.0, 1.2], length,
                     v=[(0.2, 0.0), (-0.5, -1.0)], omega=[0.0, 0.7], density=density)
    cdump, rdump = tmp_path / f"c{dt}{newton}.dump", tmp_path / f"r{dt}{newton}.dump"
    body = f"""pair_style line/gran/{model} 2000 NULL 10 NULL 0.4 1
pair_coeff * * 1.0 1.0
compute c all contact/local power slide x1 x2
fix 1 all nve/line
timestep {dt}
"""
    if dump:
        body += local_dump_line("d", "c", 4, 1, cdump) + \
            f"dump r all custom 1 {rdump} id vx vy omegaz\n" \
            "dump_modify r sort id format float %.17g\n"
    s = Scene(data, body, boundary="p f p", before_read=f"newton {newton}")
    nsteps = int(round(0.4 / dt))
    s.run(nsteps)
    if not dump:
        return None, None, s
    frames = read_local(cdump)
    power = np.array([frames[k][1][:, 0].sum() for k in range(nsteps + 1)])
    assert (power > 0).sum() * dt > 0.05                     # ~375 steps at 0.00025
    assert power[-1] == 0 and power.min() >= 0
    assert max(len(frames[k][1]) for k in frames) == 1     # the pair once
    rows = np.vstack([frames[k][1] for k in range(nsteps + 1)])
    assert np.all(np.abs(rows[:, 3] - rows[:, 2]) < 5)       # nearest image of rod 2
    assert rows[:, 1].max() == 1                             # it slides for a while
    rods = read_dump(str(rdump))
    m = density * length
    inertia = m * length ** 2 / 12
    ke = np.array([0.5 * m * (r[:, 1] ** 2 + r[:, 2] ** 2).sum()
                   + 0.5 * inertia * (r[:, 3] ** 2).sum()
                   for r in (rods[k]["data"] for k in range(nsteps + 1))])
    lost = ke[0] - ke[-1]
    assert lost > 0.1 * ke[0]
    return lost, np.trapezoid(power, dx=dt), s


def test_dissipated_power_integrates_to_energy_lost(tmp_path):
    """Hooke, damping and Coulomb-capped tangential damping: the integral of
    the power is the kinetic energy lost, to first order in dt (the pair style
    damps with half-step velocities, the output with full-step ones)."""
    lost, dissipated, s = collide(tmp_path, "hooke", 0.00025)
    err = dissipated / lost - 1
    assert abs(err) < 0.006
    lost2, dissipated2, _ = collide(tmp_path, "hooke", 0.0005)
    err2 = dissipated2 / lost2 - 1
    assert 1.6 < err2 / err < 2.4                            # O(dt)
    # output only reads the state: without the dumps the run ends bit-identical
    _, _, quiet = collide(tmp_path, "hooke", 0.00025, dump=False)
    for name in ("x", "v", "omega"):
        assert np.array_equal(s.by_tag(name), quiet.by_tag(name))


def test_dissipated_power_with_friction_history(tmp_path):
    """Cundall-Strack spring: its stored energy is not dissipation, so while a
    sliding spring loads and unloads the rate is approximate (measured +1.4%).
    With newton off the pair across the periodic boundary is listed from both
    rods; it is reported once, with the same values."""
    lost, dissipated, _ = collide(tmp_path, "hooke/history", 0.00025)
    assert dissipated == pytest.approx(lost, rel=0.025)
    lost_off, dissipated_off, _ = collide(tmp_path, "hooke/history", 0.00025,
                                          newton="off")
    assert lost_off == pytest.approx(lost, rel=1e-10)
    assert dissipated_off == pytest.approx(dissipated, rel=1e-10)


# ---- static pile and its ParaView force chains ----------------------------------------------
def test_static_pile_and_force_chain_file(tmp_path):
    """A pile settled on a floor (periodic in x): no contact pulls, |ft| <=
    xmu fn, few contacts at the Coulomb limit, dissipation has died out.
    Each contact is one vtk/local line cell from rod 1 to the nearest image
    of rod 2, with the dump local row as cell data."""
    (tmp_path / "chains").mkdir()
    sim = Simulation(world=MPI.COMM_SELF, screen=io.StringIO(), logname=None)
    script = PILE.split("{during}")[0].format(all=" ".join(ALL)) + f"""
thermo_style custom step ke pe
thermo_modify norm no format float %.17g
timestep 0.0015
run 800 post no
{local_dump_line('land', 'c', len(ALL), 1, tmp_path / 'land.dump')}
run 0 post no
undump land
fix 5 all viscous 5.0 angular 5.0
run 2500 post no
{local_dump_line('d', 'c', len(ALL), 1, tmp_path / 'c.dump')}
dump_modify d label CONTACTS
dump v all vtk/local 1 {tmp_path}/chains/fc_*.vtu c_c
run 0 post no
"""
    for line in script.strip().splitlines():
        sim.input.one(line)
    thermo = sim.output.thermo
    assert thermo.keyword_value("ke") < 1e-3           # at rest
    landing = read_local(tmp_path / "land.dump")[800][1]
    fields, rows = read_local(tmp_path / "c.dump")[3300]
    col = {w: rows[:, k] for k, w in enumerate(ALL)}
    assert len(rows) > 100
    assert col["fn"].min() > 0                         # every contact pushes
    ratio = np.abs(col["ft"]) / (0.5 * col["fn"])      # |ft| / (xmu fn)
    assert ratio.max() <= 1 + 1e-12
    # while landing many slide, and a pair at the Coulomb limit is flagged;
    # at rest few slide (with the spring slipping on its own at the limit,
    # issue 17, this pile comes to rest with none fully mobilised)
    slide = col["slide"] == 1
    lcol = {w: landing[:, k] for k, w in enumerate(ALL)}
    lratio = np.abs(lcol["ft"]) / (0.5 * lcol["fn"])
    at_limit = np.abs(lratio - 1) < 1e-9
    assert at_limit.sum() > 10 and np.all(lcol["slide"][at_limit] == 1)
    assert np.all(slide[ratio > 1 - 1e-9])
    sliding_landing = landing[:, ALL.index("slide")].mean()
    assert slide.mean() < 0.05 and sliding_landing > 0.2
    weight = 10.0 * 3.0 * 70                           # g m N
    assert col["fn"].max() < weight
    assert col["power"].min() >= 0
    assert col["power"].sum() < 1e-4 * landing[:, ALL.index("power")].sum()
    assert col["energy"].sum() == pytest.approx(thermo.keyword_value("pe"), rel=1e-12)

    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(tmp_path / "chains" / "fc_3300.vtu"))
    reader.Update()
    grid = reader.GetOutput()
    assert grid.GetNumberOfCells() == len(rows)
    rows = by_pair(rows)
    for k, w in enumerate(ALL):
        np.testing.assert_array_equal(vtk_to_numpy(grid.GetCellData().GetArray(w)),
                                      rows[:, k], err_msg=w)
    pts = vtk_to_numpy(grid.GetPoints().GetData())
    np.testing.assert_array_equal(pts[0::2, :2], rows[:, [ALL.index("x1"), ALL.index("y1")]])
    np.testing.assert_array_equal(pts[1::2, :2], rows[:, [ALL.index("x2"), ALL.index("y2")]])
    span = pts[1::2, 0] - pts[0::2, 0]
    assert np.abs(span).max() < 20.0                  # never across the box
    assert (np.abs(pts[1::2, 0] - 20.0) > 20.0).any()  # some chains use an image
    pvd = (tmp_path / "chains" / "fc.pvd").read_text()
    assert 'file="fc_3300.vtu"' in pvd
