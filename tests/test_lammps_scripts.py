"""Real LAMMPS line scripts run unchanged and give LAMMPS's numbers (issue 14,
items 1-3): LAMMPS's command order, point particles (lineflag 0) mixed with
rods, ``fix nve`` / ``fix nve/line``, and ``velocity create`` reproducing
LAMMPS's random streams.  Every script runs in ``lmp`` and in dem2d on 1 and
2 ranks; thermo, dumps and error messages are compared."""

import functools

import numpy as np
import pytest
from lammps_ref import have_lmp, mpirun_path, read_dump, read_thermo, run_lmp
from scenes import run_dem2d

pytestmark = pytest.mark.skipif(not have_lmp(), reason="LAMMPS lmp not installed")
RANKS = [1, 2] if mpirun_path() else [1]


def _point_segment(p, a, b):
    d = np.dot(b - a, b - a)
    t = np.clip(np.dot(p - a, b - a) / d, 0.0, 1.0) if d > 0 else 0.0
    return np.linalg.norm(p - (a + t * (b - a)))


def _gap(p1, p2, q1, q2):
    """Distance of two segments (they never cross here: sampled apart)."""
    return min(_point_segment(p1, q1, q2), _point_segment(p2, q1, q2),
               _point_segment(q1, p1, p2), _point_segment(q2, p1, p2))


@functools.lru_cache(maxsize=1)
def mixed_scene():
    """Rods (type 1) on a jittered grid and pairs of point particles (type 2,
    lineflag 0) between them, in a periodic 40 x 40 box, sampled until no two
    are closer than 1.1 (images included) but close enough that line-line,
    line-point and point-point pairs all interact."""
    rng = np.random.default_rng(3)
    shifts = [np.array([sx, sy]) for sx in (-40, 0, 40) for sy in (-40, 0, 40)]
    atoms, segs = [], []

    def far(a, b):
        return all(_gap(a + s, b + s, q1, q2) > 1.1 for q1, q2 in segs for s in shifts)

    for ix in range(5):
        for iy in range(5):
            while True:
                c = np.array([4 + 8 * ix, 4 + 8 * iy]) + rng.uniform(-0.5, 0.5, 2)
                th = rng.uniform(-np.pi, np.pi)
                t = rng.uniform(2.0, 3.2) * np.array([np.cos(th), np.sin(th)])
                if far(c - t, c + t):
                    break
            segs.append((c - t, c + t))
            atoms.append((len(atoms) + 1, len(atoms) + 1, 1, 1, 1.0, *c))
    for ix in range(5):
        for iy in range(5):
            while True:
                c = np.array([8 * ix, 8 * iy]) + rng.uniform(4.0, 7.5, 2)
                pair = (c % 40, (c + [1.15, 0.1]) % 40)
                if all(far(p, p) for p in pair):
                    break
            for p in pair:
                atoms.append((len(atoms) + 1, 0, 2, 0, 1.0, *p))
    return atoms, [(k + 1, *a, *b) for k, (a, b) in enumerate(segs)]


def write_mixed(path, shuffle=False, drop_id=None):
    """The mixed scene as a data file, optionally in shuffled order or with
    one point particle's ID missing."""
    atoms, lines = mixed_scene()
    if drop_id is not None:
        atoms = [a for a in atoms if a[0] != drop_id]
    if shuffle:
        atoms = [atoms[k] for k in np.random.default_rng(8).permutation(len(atoms))]
    with open(path, "w") as f:
        f.write(f"rods and points\n\n{len(atoms)} atoms\n2 atom types\n{len(lines)} lines\n\n"
                "0 40 xlo xhi\n0 40 ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # line\n\n")
        f.writelines("%d %d %d %d %g %.16g %.16g 0\n" % a for a in atoms)
        f.write("\nLines\n\n")
        f.writelines("%d %.16g %.16g %.16g %.16g\n" % r for r in lines)


# LAMMPS's order: atom_style before dimension; pair_style, neighbor,
# neigh_modify, timestep, comm_modify, newton, units, compute and dump before
# the box; sub-particle size 0.0 for the point type and sub-cutoff 0.0 for
# point-point (which then interact through the pair cutoff); fix nve on all.
ORDER = """units lj
atom_style line
dimension 2
boundary p p p
pair_style line/lj 2.5
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
timestep 0.002
comm_modify mode single
newton on
compute ends all property/atom end1x end1y end1z end2x end2y end2z
dump 1 all custom 50 {dump} id type x y vx vy fx fy tqz c_ends[1] c_ends[2] c_ends[3] c_ends[4] c_ends[5] c_ends[6]
dump_modify 1 sort id format float %.17g
read_data data.mixed
pair_coeff 1 1 1.0 1.0 1.0 0.8 2.0
pair_coeff 1 2 1.0 0.0 1.0 1.0 2.5
pair_coeff 2 2 0.0 0.0 1.0 1.0 0.0
velocity all create 1.0 4928 loop geom
{fixes}
thermo 25
thermo_style custom step temp ke pe etotal press
thermo_modify format float %.15g
run 200
"""
FIXES = {"nve_all": "fix 1 all nve",
         "nve_line_and_nve": ("group rods type 1\ngroup points type 2\n"
                              "fix 1 rods nve/line\nfix 2 points nve")}


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    path = tmp_path_factory.mktemp("scripts")
    write_mixed(str(path / "data.mixed"))
    write_mixed(str(path / "data.shuffled"), shuffle=True)
    write_mixed(str(path / "data.gap"), drop_id=30)
    return path


@pytest.mark.parametrize("fixes", sorted(FIXES))
def test_command_order_and_point_particles_as_lammps(work, fixes):
    script = ORDER.replace("{fixes}", FIXES[fixes])
    run_lmp(script.format(dump=f"{fixes}.lmp"), str(work), log_name=f"{fixes}.log.lmp")
    ref_thermo = read_thermo(str(work / f"{fixes}.log.lmp"))[0]
    ref = read_dump(str(work / f"{fixes}.lmp"))
    last = ref[200]
    cols = last["columns"]
    kind = last["data"][:, cols.index("type")]
    f = np.hypot(last["data"][:, cols.index("fx")], last["data"][:, cols.index("fy")])
    tq = np.abs(last["data"][:, cols.index("tqz")])
    # the scene exercises every pair kind: rods feel torques, points forces
    assert np.count_nonzero(tq[kind == 1]) >= 3 and np.count_nonzero(f[kind == 2]) >= 10
    ends = last["data"][:, cols.index("c_ends[1]"):]
    assert np.all(ends[kind == 2] == 0.0) and np.all(ends[:, [2, 5]] == 0.0)
    for nprocs in RANKS:
        name = f"{fixes}.{nprocs}"
        run_dem2d(script.format(dump=f"{name}.dem"), str(work), nprocs=nprocs,
                  args=("-log", f"{name}.log"))
        got_thermo = read_thermo(str(work / f"{name}.log"))[0]
        for key in ("Temp", "KinEng", "PotEng", "TotEng", "Press"):
            np.testing.assert_allclose(got_thermo[key], ref_thermo[key], rtol=1e-10,
                                       atol=1e-12, err_msg=f"{key} on {nprocs} ranks")
        got = read_dump(str(work / f"{name}.dem"))
        assert sorted(got) == sorted(ref)
        for step in ref:
            assert got[step]["columns"] == ref[step]["columns"]
            np.testing.assert_allclose(got[step]["data"], ref[step]["data"], rtol=0,
                                       atol=1e-9, err_msg=f"step {step}, {nprocs} ranks")


VELOCITY = [
    "",
    "loop all dist gaussian",
    "loop local",
    "loop local dist gaussian mom no",
    "loop geom",
    "loop geom dist gaussian rot yes",
    "mom no rot yes temp tnew",
    "loop geom sum yes",
]


def velocity_script(data):
    lines = ["units lj", "atom_style line", "dimension 2", "boundary p p p",
             f"read_data {data}", "group some id 3:60:2", "compute tnew some temp",
             "velocity all set 0.25 -0.5 0.0"]
    for k, opts in enumerate(VELOCITY):
        lines += [f"velocity some create 1.5 87287 {opts}",
                  f"dump d{k} all custom 1 vel{k}.$w id vx vy",
                  f"dump_modify d{k} sort id format float %.17g", "run 0", f"undump d{k}"]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("data", ["data.mixed", "data.shuffled"])
def test_velocity_create_gives_lammps_velocities(work, data):
    """Every loop mode and distribution, on 1 and 2 ranks (loop local depends
    on the decomposition and the atoms' order in the file, as in LAMMPS)."""
    script = velocity_script(data)
    for nprocs in RANKS:
        tag = f"{data}.{nprocs}"
        run_lmp(script, str(work), nprocs=nprocs, var={"w": f"{tag}.lmp"})
        run_dem2d(script, str(work), nprocs=nprocs, args=("-var", "w", f"{tag}.dem"))
        for k, opts in enumerate(VELOCITY):
            ref = read_dump(str(work / f"vel{k}.{tag}.lmp"))[0]["data"]
            got = read_dump(str(work / f"vel{k}.{tag}.dem"))[0]["data"]
            assert np.abs(ref[:, 1:]).max() > 0.5
            np.testing.assert_allclose(got, ref, rtol=0, atol=1e-14,
                                       err_msg=f"velocity create {opts!r}, {nprocs} ranks")


ERRORS = {
    "bad_loop": ("read_data data.mixed\nvelocity all create 1.0 5 loop bogus\n",
                 "Unknown velocity loop argument: bogus"),
    "bad_dist": ("read_data data.mixed\nvelocity all create 1.0 5 dist foo\n",
                 "Unknown velocity dist argument: foo"),
    "bad_keyword": ("read_data data.mixed\nvelocity all create 1.0 5 frob 1\n",
                    "Unknown velocity keyword: frob"),
    "bias_without_temp": ("read_data data.mixed\nvelocity all create 1.0 5 bias yes\n",
                          "Cannot use velocity bias command without temp keyword"),
    "no_temp_compute": ("read_data data.mixed\nvelocity all create 1.0 5 temp nosuch\n",
                        "Could not find velocity temperature compute ID: nosuch"),
    "temp_not_a_temperature": ("read_data data.mixed\ncompute k all ke\n"
                               "velocity all create 1.0 5 temp k\n",
                               "Velocity temperature compute k does not compute temperature"),
    "ids_not_consecutive": ("read_data data.gap\nvelocity all create 1.0 5\n",
                            "Atom IDs must be consecutive for velocity create loop all"),
    "nve_line_on_points": ("read_data data.mixed\nfix 1 all nve/line\nrun 0\n",
                           "Fix nve/line requires line particles"),
    "fix_before_box": ("fix 1 all nve\n", "Fix nve command before simulation box is defined"),
    "pair_coeff_before_box": ("pair_style line/lj 2.5\npair_coeff * * 1 1 1 1 1\n",
                              "Pair_coeff command before simulation box is defined"),
    "velocity_before_box": ("velocity all create 1.0 5\n",
                            "Velocity command before simulation box is defined"),
    "thermo_style_before_box": ("thermo_style custom step\n",
                                "Thermo_style command before simulation box is defined"),
    "group_before_box": ("group a type 1\n", "Group command before simulation box is defined"),
    "dimension_after_box": ("read_data data.mixed\ndimension 2\n",
                            "Dimension command after simulation box is defined"),
}


@pytest.mark.parametrize("case", sorted(ERRORS))
def test_refused_as_lammps_refuses(work, case):
    body, message = ERRORS[case]
    script = "units lj\natom_style line\ndimension 2\nboundary p p p\n" + body
    with pytest.raises(RuntimeError) as lmp_err:
        run_lmp(script, str(work), input_name=f"in.{case}", log_name="none")
    assert message in str(lmp_err.value)
    proc = run_dem2d(script, str(work), check=False, input_name=f"in.{case}")
    errors = [ln for ln in proc.stderr.splitlines() if ln.startswith("ERROR")]
    assert proc.returncode != 0 and len(errors) == 1, proc.stderr
    assert message in errors[0] and f"in.{case}:" in errors[0]
    assert "Traceback" not in proc.stderr


def test_refused_by_name_where_dem2d_cannot(work):
    """Keywords LAMMPS has and dem2d cannot honour are errors naming them."""
    head = ("units lj\natom_style line\ndimension 2\nboundary p p p\n"
            "read_data data.mixed\ncompute t all temp\n")
    for words, name in (("bias yes temp t", "bias"), ("rigid 1", "rigid")):
        proc = run_dem2d(head + f"velocity all create 1.0 5 {words}\n", str(work),
                         check=False, input_name="in.refuse")
        assert proc.returncode != 0 and f"velocity {name}" in proc.stderr, proc.stderr
    # size 0.0 marks a point type; on a type with lines it has no meaning
    # (LAMMPS divides by it), so it is refused at the run
    proc = run_dem2d(head + "pair_style line/lj 2.5\npair_coeff * * 0.0 0.0 1.0 1.0 2.5\n"
                     "fix 1 all nve\nrun 0\n", str(work), check=False, input_name="in.size0")
    assert proc.returncode != 0 and "size is 0.0 for atom type 1" in proc.stderr, proc.stderr
