"""``dump image`` against LAMMPS: the same script and data in ``lmp`` (PPM frames;
the pip build has no PNG/JPEG) and in dem2d (1 and 2 ranks).  LAMMPS shades its
rods as 3D cylinders, dem2d draws them flat, so the comparison is geometric:
same image size, box outline on the same pixel rows and columns, and each
type's pixels (classified by their largest colour channel) where LAMMPS's are."""

import os

import numpy as np
import pytest
from lammps_ref import have_lmp, run_lmp
from PIL import Image
from scenes import jittered_rods, run_dem2d

from tools import rodgen

pytestmark = pytest.mark.skipif(not have_lmp(), reason="LAMMPS lmp not installed")

HEAD = """units lj
dimension 2
atom_style line
boundary p p p
read_data data.rods
"""

# rods of types 1-3 (red, green, blue) at non-integer ends, and two points
DATA = """dem2d dump image test scene

7 atoms
5 lines
3 atom types
0 30 xlo xhi
0 17 ylo yhi
-0.5 0.5 zlo zhi

Atoms # line

1 1 1 1 1.0 5.3 4.1 0
2 1 2 1 1.0 21.7 11.2 0
3 1 3 1 1.0 14.2 3.3 0
4 1 1 1 1.0 8.6 12.7 0
5 1 3 1 1.0 25.1 5.6 0
6 1 2 0 1.0 16.3 9.4 0
7 1 1 0 1.0 27.2 14.1 0

Lines

1 2.1 1.7 8.5 6.5
2 17.9 13.3 25.5 9.1
3 10.3 3.1 18.1 3.5
4 8.1 9.2 9.1 16.2
5 23.2 2.1 27.0 9.1
"""


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    w = tmp_path_factory.mktemp("image")
    (w / "data.rods").write_text(DATA)
    return w


def folder(work, name):
    d = work / name
    d.mkdir(exist_ok=True)
    if not (d / "data.rods").exists():
        os.symlink(work / "data.rods", d / "data.rods")
    return d


def run_all(work, name, body):
    dirs = {"lmp": folder(work, name + "_lmp")}
    run_lmp(body, str(dirs["lmp"]))
    for n in (1, 2):
        dirs[n] = folder(work, f"{name}_{n}")
        run_dem2d(body, str(dirs[n]), nprocs=n)
    return dirs


def pixels(path):
    return np.asarray(Image.open(path).convert("RGB")).astype(int)


def yellow(img):
    """Box pixels: red and green alike, little blue (a red rod's highlight is not)."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (r > 10) & (np.abs(g - r) < 0.1 * r) & (b < 0.5 * r)


def dominant(img, ch):
    """Drawn pixels (not background, not box) whose largest channel is ch; LAMMPS's
    white specular highlights keep their base colour's channel on top."""
    drawn = (img.max(-1) > 10) & ~yellow(img)
    return drawn & (img.argmax(-1) == ch)


def iou(a, b):
    return (a & b).sum() / max(1, (a | b).sum())


def compare(ref, mine, min_iou=0.9):
    assert ref.shape == mine.shape
    ry, my = yellow(ref), yellow(mine)
    for axis in (0, 1):     # rows, then columns, holding a box edge (> 20 box pixels)
        r = np.flatnonzero(ry.sum(axis) > 20)
        m = np.flatnonzero(my.sum(axis) > 20)
        assert len(r) >= 1 and len(m) >= 1
        assert abs(r.min() - m.min()) <= 1 and abs(r.max() - m.max()) <= 1, (r, m)
    scores = []
    for ch in range(3):
        a, b = dominant(ref, ch), dominant(mine, ch)
        assert a.sum() > 40
        scores.append(iou(a, b))
        ca, cb = np.argwhere(a).mean(0), np.argwhere(b).mean(0)
        print("type", ch + 1, "IoU", round(scores[-1], 3), "centroid shift", ca - cb)
        assert np.abs(ca - cb).max() < 2.0, (ch, ca, cb)
    print("IoU per type", np.round(scores, 3))
    assert min(scores) > min_iou, scores


@pytest.mark.parametrize("opts", ["line type 0.6 size 600 400",
                                  "line type 0.8 size 500 500 zoom 1.7 center s 0.4 0.55 0.5",
                                  "line type 0.5 size 400 300 view 0 0 adiam 1.6 box yes 0.03"])
def test_static_scene_matches_lammps(work, opts):
    body = HEAD + f"dump 1 all image 1 f.*.ppm type type {opts}\nrun 0\n"
    dirs = run_all(work, "s" + str(abs(hash(opts)) % 10**6), body)
    ref = pixels(dirs["lmp"] / "f.0.ppm")
    compare(ref, pixels(dirs[1] / "f.0.ppm"))
    assert (dirs[1] / "f.0.ppm").read_bytes() == (dirs[2] / "f.0.ppm").read_bytes()


def test_png_jpeg_and_dump_modify(work):
    """PNG holds the PPM's pixels; JPEG is close; dump_modify colours and pad."""
    body = HEAD + """dump 1 all image 1 a.*.ppm type type line type 0.6 size 300 200
dump 2 all image 1 a.*.png type type line type 0.6 size 300 200
dump 3 all image 1 a.*.jpg type type line type 0.6 size 300 200
dump 4 all image 1 b.*.ppm type type line type 0.6 size 300 200
dump_modify 4 backcolor white boxcolor black acolor 1*2 blue/orange adiam 1 2.0 pad 4
run 0
"""
    d = folder(work, "formats")
    run_dem2d(body, str(d))
    ppm = pixels(d / "a.0.ppm")
    assert np.array_equal(ppm, pixels(d / "a.0.png"))
    assert np.abs(pixels(d / "a.0.jpg") - ppm).mean() < 8
    b = pixels(d / "b.0000.ppm")
    assert tuple(b[0, 0]) == (255, 255, 255)
    assert (b == [255, 165, 0]).all(-1).sum() > 30        # type 2 now orange
    assert (ppm == [255, 0, 0]).all(-1).sum() > 30 and (b == [255, 0, 0]).all(-1).sum() == 0


def test_moving_rods_frames_match_lammps(tmp_path):
    """Frames written during a run follow the rods as LAMMPS's do."""
    rods = jittered_rods(5, 6, 4.0, 0.3, seed=4)
    n = len(rods["x"])
    vel, omega = rodgen.thermal_velocities(n, 1.0, rods["length"], rods["length"], seed=2)
    types = np.random.default_rng(5).integers(1, 4, n)
    dirs = {}
    body = HEAD + """pair_style line/lj 6.0
pair_coeff * * 1.0 1.0 1.0 1.0 2.5
fix 1 all nve/line
timestep 0.005
dump 1 all image 50 m.*.ppm type type line type 0.7 size 500 420
run 100
"""
    dirs["lmp"] = tmp_path / "lmp"
    dirs["lmp"].mkdir()
    rodgen.write_data(str(dirs["lmp"] / "data.rods"), rods, velocities=vel, omega=omega,
                      types=types, density=1.0)
    run_lmp(body.replace("read_data data.rods", "read_data data.rods\nneighbor 0.5 bin"),
            str(dirs["lmp"]))
    for k in (1, 2):
        dirs[k] = tmp_path / str(k)
        dirs[k].mkdir()
        os.symlink(dirs["lmp"] / "data.rods", dirs[k] / "data.rods")
        run_dem2d(body.replace("read_data data.rods", "read_data data.rods\nneighbor 0.5 bin"),
                  str(dirs[k]), nprocs=k)
    for step in (0, 50, 100):
        ref = pixels(dirs["lmp"] / f"m.{step}.ppm")
        compare(ref, pixels(dirs[1] / f"m.{step}.ppm"))
        assert (dirs[1] / f"m.{step}.ppm").read_bytes() == \
            (dirs[2] / f"m.{step}.ppm").read_bytes()


def test_center_dynamic_follows_a_deforming_box(work):
    """``center d`` reframes every frame, ``center s`` keeps the first view (LAMMPS)."""
    body = HEAD + """fix 2 all deform 1 x scale 1.4 y scale 0.8 remap x
dump 1 all image 50 d.*.ppm type type line type 0.6 size 500 400 center d 0.5 0.5 0.5
dump 2 all image 50 s.*.ppm type type line type 0.6 size 500 400 atom no
run 100
"""
    dirs = run_all(work, "deform", body)
    for name in ("d.100.ppm", "s.100.ppm", "d.50.ppm"):
        compare(pixels(dirs["lmp"] / name), pixels(dirs[1] / name))
        assert (dirs[1] / name).read_bytes() == (dirs[2] / name).read_bytes()
    assert not np.array_equal(pixels(dirs[1] / "d.100.ppm"), pixels(dirs[1] / "s.100.ppm"))


CROSSING = """crossing rods owned by different ranks

2 atoms
2 lines
2 atom types
0 30 xlo xhi
0 17 ylo yhi
-0.5 0.5 zlo zhi

Atoms # line

1 1 1 1 1.0 16.5 8.5 0
2 1 2 1 1.0 13.5 8.5 0

Lines

1 13.5 5.5 19.5 11.5
2 10.5 11.5 16.5 5.5
"""


def test_overlap_painted_alike_on_any_rank_count(tmp_path):
    """Where rods cross, the higher id is on top, however the rods are split
    over ranks (rank 1 owns id 1 here, rank 0 id 2)."""
    body = HEAD + "dump 1 all image 1 x.*.ppm type type line type 1.0 size 300 200\nrun 0\n"
    frames = []
    for n in (1, 2):
        d = tmp_path / str(n)
        d.mkdir()
        (d / "data.rods").write_text(CROSSING)
        run_dem2d(body, str(d), nprocs=n)
        frames.append((d / "x.0.ppm").read_bytes())
    assert frames[0] == frames[1]
    img = pixels(tmp_path / "1" / "x.0.ppm")
    assert tuple(img[104, 150]) == (0, 128, 0)      # the crossing (15, 7): type 2 green


@pytest.mark.parametrize("line,text", [
    ("dump 1 all image 1 f.ppm type type", "one snapshot per file"),
    ("dump 1 all image 1 f.*.ppm type type ssao yes 123 0.5", "ssao"),
    ("dump 1 all image 1 f.*.ppm type type view 60 30", "view"),
    ("dump 1 all image 1 f.*.ppm type type line atom 0.5", "line color"),
    ("dump 1 all image 1 f.*.ppm type type bogus 1", "bogus"),
    ("dump 1 all image 1 f.*.ppm type type size 0 100", "width"),
    ("dump 1 all image 1 f.*.ppm type type\ndump_modify 1 amap min max cf 0.0 2 min blue max red",
     "amap"),
    ("dump 1 all image 1 f.*.ppm type type\ndump_modify 1 acolor 9 red", "out of bounds"),
    ("dump 1 all image 1 f.*.ppm type type\ndump_modify 1 backcolor nocolor", "nocolor"),
])
def test_errors(work, line, text):
    d = folder(work, "errors")
    proc = run_dem2d(HEAD + line + "\nrun 0\n", str(d), check=False)
    err = [ln for ln in (proc.stdout + proc.stderr).splitlines() if ln.startswith("ERROR")]
    assert proc.returncode != 0 and len(err) == 1, proc.stdout[-800:] + proc.stderr[-800:]
    assert text in err[0] and "Traceback" not in proc.stderr
    assert not list(d.glob("f.*"))
