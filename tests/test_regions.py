"""Region shapes (cylinder z, sphere, plane, prism, union, intersect, side,
move, rotate) select the same rods as LAMMPS: ``group ... region`` counts on
one data file, dem2d against ``lmp`` running the same script."""

import os
import re
import tempfile

import pytest
from gran_scenes import Scene, rods_data
from lammps_ref import have_lmp, run_lmp
from scenes import jittered_rods, run_dem2d

from dem2d import rodgen
from dem2d.errors import DemError

pytestmark = pytest.mark.skipif(not have_lmp(), reason="LAMMPS lmp not installed")

REGIONS = """variable dx equal 7.5
variable dy equal -3.25
variable th equal 0.4
region cyl cylinder z 50 22 15 INF INF units box
region cylout cylinder z 50 22 15 -0.5 0.5 side out units box
region cylabove cylinder z 50 22 15 0.5 2 units box
region sph sphere 30 20 3.0 10 units box
region pl plane 50 20 0 1 2 0 units box
region pr prism 10 60 5 35 -0.5 0.5 15 0 0 units box
region prneg prism 10 60 5 35 -0.5 0.5 -20 0 0 side out units box
region blk block 20 70 10 30 INF INF units box
region un union 2 cyl pr
region it intersect 2 cyl pl side out
region un3 union 3 sph prneg blk
region mv cylinder z 50 22 10 INF INF move v_dx v_dy NULL units box
region rot prism 10 60 5 35 -0.5 0.5 15 0 0 rotate v_th 40 20 0 0 0 1 units box
region rotmv block 20 70 10 30 INF INF move v_dx NULL NULL rotate v_th 40 20 0 0 0 -1 units box
region rotpl plane 50 20 0 1 0 0 move NULL v_dy NULL rotate v_th 45 25 0 0 0 1 units box
region itmv intersect 2 rot mv
"""
NAMES = re.findall(r"^region (\S+)", REGIONS, re.MULTILINE)


def test_group_region_counts_match_lammps(tmp_path):
    rods = jittered_rods(18, 24, 5.0, 0.45, seed=5)
    rodgen.write_data(str(tmp_path / "data.rods"), rods, density=1.0)
    body = ("units lj\ndimension 2\natom_style line\nboundary p p p\n"
            "read_data data.rods\n" + REGIONS
            + "".join(f"group g{r} region {r}\n" for r in NAMES)
            + "".join(f'print "COUNT {r} $(count(g{r}))"\n' for r in NAMES))
    run_lmp(body, str(tmp_path), input_name="in.lmp", log_name="log.lmp")
    run_dem2d(body, str(tmp_path), input_name="in.dem")
    counts = {}
    for log in ("log.lmp", "log.dem2d"):
        text = (tmp_path / log).read_text()
        counts[log] = {m[0]: int(float(m[1]))
                       for m in re.findall(r"^COUNT (\S+) (\S+)$", text, re.MULTILINE)}
    assert sorted(counts["log.lmp"]) == sorted(NAMES)
    assert counts["log.dem2d"] == counts["log.lmp"]
    # every shape selects a proper subset: the comparison is not vacuous
    n = len(rods["x"])
    assert all(0 < c < n for k, c in counts["log.lmp"].items() if k != "cylabove")
    assert counts["log.lmp"]["cylabove"] == 0


@pytest.mark.parametrize("line,message", [
    ("region c cone z 0 0 1 2 0 1", "region cone is not supported"),
    ("region c cylinder x 0 0 1 INF INF", "only cylinder z is supported"),
    ("region c block 0 1 0 1 INF INF open 1", "open faces are not supported"),
    ("region c sphere 0 0 0 2 rotate v_t 0 0 0 1 0 0", "rotate axis must be along z"),
    ("region c plane 0 0 0 1 0 1", "plane normal must lie in the xy plane"),
    ("region c sphere 0 0 0 v_r", "a variable radius (v_r) is not supported"),
    ("region c prism 0 1 0 1 0 1 0.5 0.2 0", "prism xz and yz tilts must be 0"),
    ("region c union 2 a b move v_x NULL NULL", "region a does not exist"),
])
def test_refused_region_keywords_name_themselves(line, message):
    with tempfile.TemporaryDirectory() as tmp:
        path = rods_data(os.path.join(tmp, "d"), (0, 10, 0, 10), [[5.0, 5.0]], [0.0], 1.0)
        scene = Scene(path, "")
        with pytest.raises(DemError, match=re.escape(message)):
            scene.lines(line)
