"""``dump gsd``: HOOMD-schema frames checked against ``dump custom`` of the same
run (sheared box, two types), read back with gsd.hoomd, freud and OVITO; a run
killed mid-way and restarted with ``append yes`` gives the uninterrupted file's
frames; bad uses are one-line errors."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from lammps_ref import read_dump, read_thermo
from scenes import ROOT, dem2d_cmd, run_dem2d

gsd_hoomd = pytest.importorskip("gsd.hoomd")
gsd_fl = pytest.importorskip("gsd.fl")

HEAD = """units lj
dimension 2
atom_style line
boundary p p p
region box block 0 30 0 24 -0.5 0.5
create_box 2 box
create_lines 30 type 1 length 3.0 thickness 1.0 density 1.0 seed 7
create_lines 20 type 2 length 1.5 dist uniform 1.0 2.0 thickness 0.6 density 2.0 seed 8
change_box all triclinic
change_box all xy final 4.0 remap
pair_style line/gran/hooke/history 1.0e3 NULL 10.0 NULL 0.5 1
pair_coeff 1 1 1.0 1.0
pair_coeff 2 2 0.6 0.6
pair_coeff 1 2 1.0 0.6
velocity all create 3.0 5 rot yes
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
timestep 0.002
"""
OUT = """fix 1 all nve/line
thermo 50
dump d all custom 50 rods.dump id type mol x y ix iy vx vy omegaz theta length mass
dump_modify d sort id format float %.17g
dump g all gsd 50 rods.gsd
"""


def _quat_mul(a, b):
    """Hamilton product of (N, 4) quaternions (real part first)."""
    w1, v1, w2, v2 = a[:, 0], a[:, 1:], b[:, 0], b[:, 1:]
    return np.column_stack([w1 * w2 - np.sum(v1 * v2, axis=1),
                            w1[:, None] * v2 + w2[:, None] * v1 + np.cross(v1, v2)])


@pytest.fixture(scope="module")
def sheared(tmp_path_factory):
    work = tmp_path_factory.mktemp("gsd")
    proc = run_dem2d(HEAD + OUT + "run 100\n", str(work))
    return work, proc


def test_frames_match_dump_custom(sheared):
    work, proc = sheared
    custom = read_dump(str(work / "rods.dump"))
    with gsd_hoomd.open(str(work / "rods.gsd")) as traj:
        assert [f.configuration.step for f in traj] == [0, 50, 100]
        frame = traj[2]
    cols = custom[100]["columns"]
    data = {c: custom[100]["data"][:, k] for k, c in enumerate(cols)}
    n = len(data["id"])
    lx, ly, xy = 30.0, 24.0, 4.0
    c, p = frame.configuration, frame.particles
    assert c.dimensions == 2 and p.N == n == 50
    np.testing.assert_allclose(c.box, [lx, ly, 0, xy / ly, 0, 0], rtol=1e-7)
    assert p.types == ["1", "2"]
    np.testing.assert_array_equal(p.typeid, data["type"] - 1)
    np.testing.assert_array_equal(frame.log["particles/id"], data["id"])
    np.testing.assert_array_equal(frame.log["particles/mol"], data["mol"])
    # wrap the dump's centres into the sheared box by fractional coordinates
    h = np.array([[lx, xy], [0.0, ly]])
    x = np.column_stack([data["x"], data["y"]])
    lam = np.linalg.solve(h, x.T).T
    k = np.floor(lam)
    wrapped = (lam - k) @ h.T
    image = np.column_stack([data["ix"], data["iy"]]) + k
    assert np.abs(p.position[:, :2] - (wrapped - 0.5 * (h[:, 0] + h[:, 1]))).max() < 1e-5
    assert not p.position[:, 2].any()
    np.testing.assert_array_equal(p.image[:, :2], image)
    # orientation turns the body x axis onto the rod axis
    q = p.orientation.astype(float)
    body_x = np.tile([0.0, 1.0, 0.0, 0.0], (n, 1))
    conj = q * [1, -1, -1, -1]
    axis = _quat_mul(_quat_mul(q, body_x), conj)[:, 1:]
    theta = data["theta"]
    assert np.abs(axis - np.column_stack([np.cos(theta), np.sin(theta), 0 * theta])).max() < 1e-6
    np.testing.assert_allclose(np.sum(q * q, axis=1), 1.0, rtol=1e-6)
    # HOOMD's angular momentum: S = im(q* P) / 2 is the body-frame I omega
    inertia = data["mass"] * data["length"] ** 2 / 12
    spin = 0.5 * _quat_mul(conj, p.angmom.astype(float))
    np.testing.assert_allclose(spin[:, 3], inertia * data["omegaz"], rtol=1e-5, atol=1e-6)
    assert np.abs(spin[:, :3]).max() < 1e-6
    np.testing.assert_allclose(p.moment_inertia[:, 1:], np.column_stack([inertia] * 2),
                               rtol=1e-6)
    np.testing.assert_allclose(p.velocity[:, :2],
                               np.column_stack([data["vx"], data["vy"]]), rtol=1e-6)
    np.testing.assert_allclose(p.mass, data["mass"], rtol=1e-6)
    np.testing.assert_allclose(frame.log["particles/length"], data["length"], rtol=1e-6)
    # each type a stadium of its thickness and (mean) length
    for t, d in ((1, 1.0), (2, 0.6)):
        shape = p.type_shapes[t - 1]
        verts = np.array(shape["vertices"])
        mean = data["length"][data["type"] == t].mean()
        assert shape["type"] == "Polygon" and len(verts) == 4
        half = np.abs(verts).max(axis=0) + shape["rounding_radius"]
        assert abs(half[1] - d / 2) < 1e-12 and abs(half[0] - (mean + d) / 2) < 1e-3 * d
    assert "rods of type 2 have lengths from" in proc.stdout
    assert "rods of type 1 have" not in proc.stdout


def test_freud_reads_the_box_and_positions(sheared):
    freud = pytest.importorskip("freud")
    work, _ = sheared
    with gsd_hoomd.open(str(work / "rods.gsd")) as traj:
        frame = traj[-1]
    box = freud.box.Box.from_box(frame.configuration.box, dimensions=2)
    assert box.is2D and box.Lx == pytest.approx(30) and box.xy * box.Ly == pytest.approx(4)
    frac = box.make_fractional(frame.particles.position)
    assert np.all((frac[:, :2] >= 0) & (frac[:, :2] < 1))


OVITO_CHECK = """
import json, sys
import numpy as np
from ovito.io import import_file
data = import_file(sys.argv[1]).compute(2)
ext = [list(np.ptp(t.mesh.get_vertices(), axis=0)) for t in data.particles.particle_types.types]
print(json.dumps(dict(is2D=bool(data.cell.is2D), cell=np.asarray(data.cell[...]).tolist(),
                      pos=np.asarray(data.particles.positions[...]).tolist(),
                      orient=np.asarray(data.particles["Orientation"][...]).tolist(),
                      extents=ext)))
"""


def test_ovito_draws_stadiums_in_the_sheared_cell(sheared):
    pytest.importorskip("ovito")
    work, _ = sheared
    proc = subprocess.run([sys.executable, "-c", OVITO_CHECK, str(work / "rods.gsd")],
                          capture_output=True, text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    with gsd_hoomd.open(str(work / "rods.gsd")) as traj:
        frame = traj[2]
    cell = np.array(got["cell"])
    assert got["is2D"]
    np.testing.assert_allclose(cell[:2, :3], [[30, 4, 0], [0, 24, 0]], atol=1e-5)
    np.testing.assert_allclose(cell[:2, 3], [-17, -12], atol=1e-5)   # centred box
    np.testing.assert_allclose(got["pos"], frame.particles.position, atol=1e-6)
    q = frame.particles.orientation                  # OVITO orders (x, y, z, w)
    np.testing.assert_allclose(got["orient"], q[:, [1, 2, 3, 0]], atol=1e-6)
    length = frame.log["particles/length"]
    types = frame.particles.typeid
    for t, d in ((0, 1.0), (1, 0.6)):
        ex = got["extents"][t]
        assert abs(ex[0] - (length[types == t].mean() + d)) < 2e-3 * d
        assert abs(ex[1] - d) < 1e-6 and ex[2] == 0


def _frames(path):
    """Every chunk of every frame, as {frame: {name: array}}."""
    with gsd_fl.open(str(path), "r") as f:
        names = f.find_matching_chunk_names("")
        return {k: {nm: f.read_chunk(k, nm) for nm in names if f.chunk_exists(k, nm)}
                for k in range(f.nframes)}


def test_killed_run_restarted_with_append_gives_the_uninterrupted_frames(tmp_path):
    full, crash = tmp_path / "full", tmp_path / "crash"
    full.mkdir()
    crash.mkdir()
    settings = ("fix 1 all nve/line\nthermo 50\n"
                "dump d all custom 10 progress.dump id\n"
                "dump g all gsd 20 rods.gsd\ndump_modify g append yes\n")
    script = HEAD + settings + "restart 100 rst.*.h5\nrun 300\n"
    run_dem2d(script, str(full))
    (crash / "in.run").write_text(script)
    proc = subprocess.Popen(dem2d_cmd(1) + ["in.run", "-log", "none"], cwd=crash,
                            env=dict(os.environ, PYTHONPATH=ROOT),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        deadline = time.time() + 300
        marker = b"ITEM: TIMESTEP\n250\n"
        while not ((crash / "progress.dump").exists()
                   and marker in (crash / "progress.dump").read_bytes()):
            assert proc.poll() is None and time.time() < deadline
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    with gsd_hoomd.open(str(crash / "rods.gsd")) as traj:   # readable after the kill
        steps = [f.configuration.step for f in traj]
    assert steps[:13] == list(range(0, 241, 20)) and steps[-1] >= 240
    proc = run_dem2d("read_restart rst.200.h5\n" + settings.replace("thermo 50\n", "")
                     + "run 300 upto\n", str(crash))
    assert "rods.gsd keeps its 10 frame(s) before step 200" in proc.stdout
    got, want = _frames(crash / "rods.gsd"), _frames(full / "rods.gsd")
    assert sorted(got) == sorted(want) == list(range(16))
    for k in want:
        assert sorted(got[k]) == sorted(want[k]), k
        for name, value in want[k].items():
            np.testing.assert_array_equal(got[k][name], value, err_msg=f"{k} {name}")


@pytest.mark.parametrize("line, words", [
    ("dump g all gsd 10 rods*.gsd", "no '*'"),
    ("dump g all gsd 10 rods.gsd x y", "no fields"),
    ("dump g all gsd 10 rods.gsd\ndump_modify g format float %g", "format for dump gsd"),
    ("dump g all gsd 10 nodir/rods.gsd", "Cannot write dump file nodir/rods.gsd"),
])
def test_bad_uses_are_one_line_errors(tmp_path, line, words):
    proc = run_dem2d(HEAD + "fix 1 all nve/line\n" + line + "\nrun 10\n", str(tmp_path),
                     check=False)
    assert proc.returncode == 1
    errors = [ln for ln in proc.stderr.splitlines() if ln.startswith("ERROR")]
    assert len(errors) == 1 and words in errors[0], proc.stderr
    assert "Traceback" not in proc.stderr


def test_thermo_unchanged_by_the_dump(tmp_path, sheared):
    """Writing GSD frames does not touch the run."""
    work, _ = sheared
    run_dem2d(HEAD + "fix 1 all nve/line\nthermo 50\nrun 100\n", str(tmp_path))
    a = read_thermo(str(work / "log.dem2d"))[-1]
    b = read_thermo(str(tmp_path / "log.dem2d"))[-1]
    for key in a:
        np.testing.assert_array_equal(a[key][:3], b[key][:3])


def test_full_disk_is_one_error_line_and_keeps_the_complete_frames(tmp_path):
    disk = tmp_path / "disk"
    disk.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(disk)],
                      capture_output=True, check=False).returncode:
        pytest.skip("cannot mount a tmpfs here")
    try:
        script = HEAD + "fix 1 all nve/line\ndump g all gsd 1 disk/rods.gsd\nrun 40\n"
        proc = run_dem2d(script.replace("create_lines 30 ", "create_lines 90 "),
                         str(tmp_path), check=False)
        assert proc.returncode == 1
        errors = [ln for ln in proc.stderr.splitlines() if ln.startswith("ERROR")]
        assert len(errors) == 1 and "Cannot write dump file disk/rods.gsd" in errors[0]
        assert "No space left on device" in errors[0]
        with gsd_hoomd.open(str(disk / "rods.gsd")) as traj:
            assert 1 <= len(traj) < 41
            for k, frame in enumerate(traj):
                assert frame.configuration.step == k and frame.particles.N == 110
                assert frame.particles.position.shape == (110, 3)
    finally:
        # lazy: the mount can still read as busy for a moment after the run's
        # process has exited
        subprocess.run(["umount", "-l", str(disk)], check=True)


def test_centres_on_a_face_stay_inside_the_float32_box():
    """HOOMD refuses particles outside [-L/2, L/2): a wrapped centre a hair below
    an upper face must not round up onto it in float32."""
    from dem2d.dump.gsd import inside_float32
    lx, ly, xy = 30.0, 24.0, 4.0
    pos = np.array([[15 - 1e-12, 0.0], [-13.0, 12 - 1e-13], [0.0, -12.0],
                    [1.0, 2.0], [17.0 - 1e-13, 12 - 1e-14], [-15.0, 0.0]])
    p = inside_float32(pos, lx, ly, xy / ly)
    f32 = np.float32
    fy = p[:, 1].astype(float) / f32(ly)
    fx = (p[:, 0] - f32(xy / ly) * p[:, 1].astype(float)) / f32(lx)
    assert np.all((fx >= -0.5) & (fx < 0.5) & (fy >= -0.5) & (fy < 0.5))
    assert np.float32(15 - 1e-12) == 15.0 and np.abs(p - pos).max() < 4e-6
    np.testing.assert_array_equal(p[[2, 3, 5]], pos[[2, 3, 5]].astype(np.float32))
