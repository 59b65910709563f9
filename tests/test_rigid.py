"""fix rigid and rigid/small: mass properties against closed forms, runs against
LAMMPS (same data file and script) on 1, 2 and 3 ranks, rods turning with their
bodies, energy conservation, and refusals.

LAMMPS 22Jul2025 treats a line particle in a rigid body as a sphere of radius
l/2 (own moment m l^2/10, angle never updated while the body turns).  The
parity scene therefore uses rods shorter than the line/lj sub-particle size
(one LJ site at the rod centre, so forces do not depend on rod angles) and an
``infile`` with the closed-form moments, which LAMMPS then takes as given.
"""

import io

import numpy as np
import pytest
from lammps_ref import have_lmp, read_dump, read_thermo, run_lmp
from mpi4py import MPI
from rigid_scenes import mass_properties, polygon_gas, write_infile
from scenes import run_dem2d

from dem2d import styles  # noqa: F401
from dem2d.errors import DemError
from dem2d.simulation import Simulation

NBODY, NFREE = 16, 10

SCRIPT = """units lj
dimension 2
atom_style line
{map}
boundary p p p
read_data data.gas
pair_style line/lj 2.5
pair_coeff * * 0.25 0.25 1.0 0.25 2.5
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes exclude molecule/intra all
group bodies molecule <= {nbody}
group free subtract all bodies
fix 1 bodies {style} molecule {extra}
fix 3 free nve/line
fix 2 all enforce2d
compute ke all ke
compute rot all erotate/asphere
timestep 0.002
thermo_style custom step c_ke c_rot pe temp {scalar}
thermo_modify format float %.16g
thermo 100
dump 1 all custom {steps} {dump} id x y vx vy omegaz
dump_modify 1 sort id format float %.17g
run {steps}
"""


def script(style, dump, steps, extra="", lammps=False):
    return SCRIPT.format(map="atom_modify map array" if lammps else "", nbody=NBODY,
                         style=style, extra=extra, steps=steps, dump=dump,
                         scalar="f_1" if style == "rigid" else "")


@pytest.fixture(scope="module")
def short_gas(tmp_path_factory):
    """Triangles and squares of 0.2-long rods (one LJ site each) plus free rods;
    some bodies straddle the periodic boundaries."""
    work = tmp_path_factory.mktemp("rigid")
    info = polygon_gas(str(work / "data.gas"), nbody=NBODY, nfree=NFREE, rod_length=0.2)
    assert info["straddle"]
    write_infile(str(work / "bodies.txt"), mass_properties(str(work / "data.gas")),
                 range(1, NBODY + 1))
    return work


def _dem2d(work, text, nprocs=1):
    run_dem2d(text, str(work), nprocs=nprocs, input_name=f"in.{nprocs}")
    return read_thermo(str(work / "log.dem2d"))[-1]


def _compare(tl, td, ref, got, steps):
    np.testing.assert_array_equal(tl["Step"], td["Step"])
    assert set(tl) == set(td)
    for key in tl:
        scale = np.abs(tl[key]).max()
        assert np.abs(tl[key] - td[key]).max() <= 1e-9 * scale, key
    np.testing.assert_array_equal(ref[:, 0], got[:, 0])
    assert np.abs(got[:, 1:] - ref[:, 1:]).max() <= 1e-8
    # the run did something: bodies moved and the pair energy changed
    assert np.ptp(tl["PotEng"]) > 10 * abs(tl["PotEng"][0])


@pytest.mark.skipif(not have_lmp(), reason="LAMMPS lmp not installed")
@pytest.mark.parametrize("style,ranks", [("rigid", (1, 2, 3)), ("rigid/small", (1, 3))])
def test_runs_match_lammps(short_gas, style, ranks):
    steps = 1000
    work = short_gas
    run_lmp(script(style, "lmp.dump", steps, "infile bodies.txt", lammps=True), str(work),
            input_name="in.lmp", log_name="log.lmp")
    tl = read_thermo(str(work / "log.lmp"))[-1]
    ref = read_dump(str(work / "lmp.dump"))[steps]["data"]
    for n in ranks:
        # one rank computes the mass properties itself; the others read them
        extra = "" if n == 1 else "infile bodies.txt"
        td = _dem2d(work, script(style, f"d{n}.dump", steps, extra), nprocs=n)
        got = read_dump(str(work / f"d{n}.dump"))[steps]["data"]
        _compare(tl, td, ref, got, steps)


DEFORM = """fix 4 all deform 1 x scale 1.08 y scale 1.08
run 500
unfix 4
undump 1
change_box all triclinic
fix 4 all deform 1 xy erate 0.05 units box
dump 1 all custom 100 {dump} id x y vx vy omegaz
dump_modify 1 sort id format float %.17g
run 200
"""


@pytest.mark.skipif(not have_lmp(), reason="LAMMPS lmp not installed")
@pytest.mark.parametrize("style,ranks", [("rigid", (1, 3)), ("rigid/small", (2,))])
def test_deform_and_shear_match_lammps(short_gas, style, ranks):
    """500 steps of box expansion (remap x moves the body centres) then 200 of
    triclinic shear (xy erate), bodies kept by reinit no: LAMMPS's thermo and
    rod trajectories.  (Under shear the two codes' round-off differences grow
    about tenfold per 25 steps after step 640: 1e-12 there, 3e-8 at step 790.)"""
    work = short_gas

    def text(dump, lammps):
        t = script(style, dump, 500, "infile bodies.txt reinit no", lammps=lammps)
        return t.replace("run 500\n", DEFORM.format(dump=dump))

    run_lmp(text("lmpdef.dump", True), str(work), input_name="in.lmp", log_name="log.lmp")
    thermo = read_thermo(str(work / "log.lmp"))
    ref = read_dump(str(work / "lmpdef.dump"))[700]["data"]
    assert len(thermo) == 2
    for n in ranks:
        run_dem2d(text(f"def{n}.dump", False), str(work), nprocs=n, input_name=f"in.{n}")
        mine = read_thermo(str(work / "log.dem2d"))
        got = read_dump(str(work / f"def{n}.dump"))[700]["data"]
        for tl, td in zip(thermo, mine):
            for key in tl:
                scale = np.abs(tl[key]).max()
                assert np.abs(tl[key] - td[key]).max() <= 1e-9 * scale, key
        assert np.abs(got[:, 1:] - ref[:, 1:]).max() <= 1e-8


def _last_local_frame(path):
    """Rows of the last frame of a dump local file."""
    with open(path) as fh:
        text = fh.read().split("ITEM: ENTRIES")[-1]
    return np.array([[float(w) for w in ln.split()] for ln in text.splitlines()[1:]
                     if ln.strip() and not ln.startswith("ITEM")])


BODIES = ("mol mass x y xu yu ix iy vx vy fx fy omegaz angmomz quatw quatk tqz "
          "inertiaz").split()


@pytest.mark.skipif(not have_lmp(), reason="LAMMPS lmp not installed")
def test_body_trajectories_match_lammps(short_gas):
    """compute rigid/local + dump local: every body's centre, image, velocity,
    force, spin, angular momentum, quaternion, torque and Izz after 1000 steps
    of rigid/small (dem2d on 2 ranks) against LAMMPS's."""
    work = short_gas
    out = ("compute b bodies rigid/local 1 " + " ".join(BODIES) + "\n"
           "dump b all local 1000 {name} " + " ".join(
               f"c_b[{k + 1}]" for k in range(len(BODIES))) + "\n"
           "dump_modify b format float %.17g\n")
    rows = {}
    for name, lammps in (("lmp", True), ("dem2d", False)):
        text = script("rigid/small", f"{name}.dump", 1000, "infile bodies.txt", lammps)
        text = text.replace("run 1000", out.format(name=f"{name}.bodies") + "run 1000")
        if lammps:
            run_lmp(text, str(work), input_name="in.lmp", log_name="log.lmp")
        else:
            run_dem2d(text, str(work), nprocs=2, input_name="in.bodies")
        data = _last_local_frame(str(work / f"{name}.bodies"))
        rows[name] = data[np.argsort(data[:, 0])]
    ref, got = rows["lmp"], rows["dem2d"]
    assert ref.shape == got.shape == (NBODY, len(BODIES))
    np.testing.assert_array_equal(got[:, [0, 6, 7]], ref[:, [0, 6, 7]])   # mol, images
    assert np.abs(ref[:, 4:6] - ref[0, 4:6]).max() > 1.0       # bodies moved apart
    for k, name in enumerate(BODIES):
        scale = max(np.abs(ref[:, k]).max(), 1e-3)
        assert np.abs(got[:, k] - ref[:, k]).max() <= 1e-8 * scale, name


class Scene:
    def __init__(self, data, body):
        self.sim = Simulation(world=MPI.COMM_SELF, screen=io.StringIO(), logname=None)
        for line in (f"units lj\ndimension 2\natom_style line\nboundary p p p\n"
                     f"read_data {data}\n"
                     # thermo without temp and ke: in scenes of bodies only the
                     # rods' compute temp has dof < 0 (an error, as in LAMMPS)
                     "thermo_style custom step pe\n" + body).strip().splitlines():
            self.sim.input.one(line)

    def run(self, n):
        self.sim.input.one(f"run {n} pre no post no")


def test_mass_properties_closed_form(tmp_path):
    """Mass, unwrapped centre, Izz (rods as uniform segments), vcm and angular
    momentum of bodies of 1-long rods straddling the boundaries, against
    numpy sums over the data file."""
    data = str(tmp_path / "data.long")
    polygon_gas(data, nbody=NBODY, nfree=0)
    props = mass_properties(data)
    s = Scene(data, "pair_style line/lj 2.5\npair_coeff * * 0.25 0.25 1.0 0.25 2.5\n"
              "neigh_modify exclude molecule/intra all\nfix 1 all rigid molecule\n")
    s.run(0)
    rows = s.sim.modify.get_fix("1").body_rows()
    for b, mol in enumerate(sorted(props)):
        p = props[mol]
        assert rows["mass"][b] == pytest.approx(p["mass"], rel=1e-14)
        np.testing.assert_allclose(rows["x"][b], p["xcm"], rtol=0, atol=1e-13)
        assert rows["izz"][b] == pytest.approx(p["izz"], rel=1e-13)
        np.testing.assert_allclose(rows["v"][b], p["vcm"], rtol=0, atol=1e-13)
        assert rows["omega"][b] == pytest.approx(p["lz"] / p["izz"], rel=1e-12)
    # f_1: translational + rotational kinetic energy over 3 dof per body
    twice_ke = sum(p["mass"] * p["vcm"] @ p["vcm"] + p["lz"] ** 2 / p["izz"]
                   for p in props.values())
    assert s.sim.modify.get_fix("1").scalar() == pytest.approx(twice_ke / (3 * NBODY),
                                                               rel=1e-12)


def _rod_ends(sim):
    atom = sim.atom
    n = atom.nlocal
    order = np.argsort(atom.tag[:n])
    e1, e2 = atom.avec.endpoints(n)
    img = sim.domain.image_shift(atom.image[:n])
    return (e1 + img)[order], (e2 + img)[order]


def test_rods_turn_with_free_body(tmp_path):
    """A lone square of 1-long rods spinning freely: its angle grows as w t, every
    rod's angle with it, the corners stay joined, and the kinetic energy stays
    1/2 M v^2 + 1/2 Izz w^2 with Izz = 4 (m (1/2)^2 + m/12) (rods: ke + erotate)."""
    data = str(tmp_path / "data.one")
    polygon_gas(data, nbody=2, box=20.0, seed=5, speed=3.0)
    s = Scene(data, "pair_style line/lj 2.5\npair_coeff * * 0.25 0.25 0.0 0.25 2.5\n"
              "group sq molecule 2\nfix 1 sq rigid single\ntimestep 0.001\n"
              "compute ke sq ke\ncompute rot sq erotate/asphere\n")
    fix = s.sim.modify.get_fix("1")
    s.run(0)
    w = fix.omega[0]
    ekin = 0.5 * fix.masstotal[0] * fix.vcm[0] @ fix.vcm[0] + 0.5 * fix.izz[0] * w * w
    assert fix.izz[0] == pytest.approx(4 * (0.25 + 1 / 12), rel=1e-14)
    e1, e2 = _rod_ends(s.sim)
    theta0 = np.arctan2(*(e2 - e1)[3:7].T[::-1])
    s.run(2000)
    e1, e2 = _rod_ends(s.sim)
    theta = np.arctan2(*(e2 - e1)[3:7].T[::-1])
    turn = np.angle(np.exp(1j * (theta - theta0)))
    assert abs(w) > 0.1
    np.testing.assert_allclose(turn, np.angle(np.exp(1j * w * 2.0)), atol=1e-9)
    np.testing.assert_allclose(e2[3:7], np.roll(e1[3:7], -1, axis=0), atol=1e-12)
    assert fix.omega[0] == pytest.approx(w, rel=1e-13)
    # the body's own angle (quaternion) is w t up to the Richardson update's
    # O((w dt)^2) relative error per turn (LAMMPS's integrator; 1.7e-9 rad here)
    angle = fix.body_rows()["angle"][0]
    err = abs(np.angle(np.exp(1j * (angle - 2.0 * w))))
    assert err <= abs(w) * 2.0 * (w * 0.001) ** 2 / 12, err
    np.testing.assert_allclose(np.angle(np.exp(1j * (theta - theta0 - angle))), 0.0,
                               atol=1e-12)
    # its kinetic energy (rods: translation + spin) is the closed form
    total = s.sim.modify.get_compute("ke").scalar() + s.sim.modify.get_compute("rot").scalar()
    assert total == pytest.approx(ekin, rel=1e-13)


def test_long_rod_gas_conserves_energy(tmp_path):
    """line/lj gas of rigid triangles and squares of 1-long rods: total energy
    (translation + rotation + pair) drifts by less than 1% of the kinetic energy
    over 2000 steps (LAMMPS 22Jul2025, whose rods do not turn, gains 5x)."""
    data = str(tmp_path / "data.long")
    polygon_gas(data, nbody=NBODY, nfree=NFREE)
    s = Scene(data, "pair_style line/lj 2.5\npair_coeff * * 0.25 0.25 1.0 0.25 2.5\n"
              "neigh_modify exclude molecule/intra all\ngroup bodies molecule <= 16\n"
              "group free subtract all bodies\nfix 1 bodies rigid molecule\n"
              "fix 2 free nve/line\ncompute ke all ke\ncompute rot all erotate/asphere\n"
              "compute pe all pe\ntimestep 0.001\n"
              "variable e equal c_ke+c_rot+c_pe\nvariable k equal c_ke+c_rot\n")
    energies = []
    for _ in range(10):
        s.run(200)
        energies.append((s.sim.variable.compute_equal("e"),
                         s.sim.variable.compute_equal("k")))
    e = np.array(energies)
    assert np.ptp(e[:, 1]) > 0.3 * e[0, 1]          # the gas really interacts
    assert np.ptp(e[:, 0]) < 0.01 * e[:, 1].mean()


@pytest.mark.parametrize("args,message", [
    ("rigid molecule temp 1 1 1", "keyword temp is not supported"),
    ("rigid molecule iso 0 0 1", "keyword iso is not supported"),
    ("rigid/small single", "bodystyle must be one of molecule, custom"),
    ("rigid molecule force * on on on", "z force cannot be on"),
    ("rigid molecule torque 1 on off on", "xy torque cannot be on"),
    ("rigid molecule langevin 1 1 0 5", "Tperiod must be >"),
    ("rigid custom i_b", "custom i_b is not supported"),
])
def test_refusals(tmp_path, args, message):
    data = str(tmp_path / "data.two")
    polygon_gas(data, nbody=2)
    with pytest.raises(DemError, match=message):
        s = Scene(data, "pair_style line/lj 2.5\npair_coeff * * 0.25 0.25 1.0 0.25 2.5\n"
                  f"fix 1 all {args}\n")
        s.run(0)


LANGEVIN = """units lj
dimension 2
atom_style line
boundary p p p
read_data data.free
fix 1 all rigid molecule langevin 1.0 1.0 0.5 4821 {extra}
timestep 0.005
thermo_style custom step f_1
thermo_modify format float %.16g
thermo 10
run 300
"""


def _half_means(t, f):
    """Means of f over the two halves of t >= 0.25."""
    return np.array([b.mean() for b in np.array_split(f[t >= 0.25], 2)])


@pytest.mark.skipif(not have_lmp(), reason="LAMMPS lmp not installed")
def test_langevin_relaxation_matches_closed_form_and_lammps(tmp_path):
    """1000 free triangles and squares of short rods, from rest, thermostatted to
    T = 1 with Tperiod 0.5: each in-plane dof relaxes as <K> = T/2 (1 - e^(-2t/0.5)).
    dem2d's f_1 and LAMMPS's (given the closed-form moments by an infile) follow
    that curve within 4% (their random numbers differ)."""
    nb = 1000
    data = str(tmp_path / "data.free")
    polygon_gas(data, nbody=nb, box=110.0, speed=0.0, rod_length=0.2)
    write_infile(str(tmp_path / "bodies.txt"), mass_properties(data), range(1, nb + 1))
    run_lmp(LANGEVIN.format(extra="infile bodies.txt"), str(tmp_path), input_name="in.lmp",
            log_name="log.lmp")
    tl = read_thermo(str(tmp_path / "log.lmp"))[-1]
    td = _dem2d(tmp_path, LANGEVIN.format(extra=""))
    t = tl["Step"] * 0.005
    expect = 1.0 - np.exp(-2.0 * t / 0.5)
    for f in (td["f_1"], tl["f_1"]):
        assert f[0] == 0.0
        ratio = _half_means(t, f / np.where(expect > 0, expect, 1.0))
        np.testing.assert_allclose(ratio, 1.0, atol=0.04)


RESTART_HEAD = """units lj
dimension 2
atom_style line
boundary p p p
read_data data.gas
"""
RESTART_SETTINGS = """neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes exclude molecule/intra all
group bodies molecule <= 16
group free subtract all bodies
fix 1 bodies rigid/small molecule langevin 1.0 1.0 1.0 77 reinit {reinit}
fix 3 free nve/line
timestep 0.002
"""
PAIR = "pair_style line/lj 2.5\npair_coeff * * 0.25 0.25 1.0 0.25 2.5\n"
DUMP = ("dump d all custom 200 {name} id x y vx vy omegaz c_e[1] c_e[2]\n"
        "compute e all property/atom end1x end1y\n"
        "dump_modify d sort id format float %.17g\n")


@pytest.mark.parametrize("reinit", ["yes", "no"])
def test_restart_continues_exactly(tmp_path, reinit):
    """100 + 100 steps through write_restart/read_restart give the 200-step run
    bit for bit: body centres, angles, velocities and the thermostat."""
    polygon_gas(str(tmp_path / "data.gas"), nbody=NBODY, nfree=NFREE)
    settings = RESTART_SETTINGS.format(reinit=reinit)
    head = RESTART_HEAD + PAIR + settings
    run_dem2d(head + DUMP.format(name="full.dump") + "run 200\n", str(tmp_path))
    run_dem2d(head + "run 100\nwrite_restart r.h5\n", str(tmp_path))
    run_dem2d("read_restart r.h5\n" + settings + DUMP.format(name="second.dump")
              + "run 100\n", str(tmp_path))
    a = read_dump(str(tmp_path / "full.dump"))[200]["data"]
    b = read_dump(str(tmp_path / "second.dump"))[200]["data"]
    assert np.ptp(a[:, 5]) > 0.1            # bodies spin
    assert np.array_equal(a, b), f"max diff {np.abs(a - b).max()}"


def test_bodystyles_define_the_same_bodies(tmp_path):
    """molecule, group, custom v_name and single (one fix per body) give the
    same bodies and the same trajectory of body 2 (a square)."""
    data = str(tmp_path / "data.three")
    polygon_gas(data, nbody=3, box=12.0, seed=9, speed=1.0)
    pair = ("pair_style line/lj 2.5\npair_coeff * * 0.25 0.25 1.0 0.25 2.5\n"
            "neigh_modify exclude molecule/intra all\ntimestep 0.002\n")
    groups = "group b1 molecule 1\ngroup b2 molecule 2\ngroup b3 molecule 3\n"
    ways = {"molecule": "fix 1 all rigid molecule\n",
            "group": groups + "fix 1 all rigid group 3 b1 b2 b3\n",
            "custom": "variable m atom 10*mol+1\nfix 1 all rigid custom v_m\n",
            "single": groups + "fix 1 b1 rigid single\nfix 2 b2 rigid single\n"
                      "fix 3 b3 rigid single\n"}
    ends = {}
    for name, fix in ways.items():
        s = Scene(data, pair + fix)
        s.run(300)
        ends[name] = np.concatenate(_rod_ends(s.sim), axis=1)
    assert np.ptp(ends["molecule"][:, 0]) > 0
    for name in ("group", "custom", "single"):
        np.testing.assert_allclose(ends[name], ends["molecule"], rtol=0, atol=1e-12)


TEMPS = """group part id <= 30
group mixed union part free
compute t1 mixed temp
compute t2 all temp
compute_modify t2 extra/dof 5
compute t4 mixed temp
compute_modify t4 extra/dof 0
"""


def _with_temps(style, name, lammps, temps=TEMPS, columns="c_t1 c_t2 c_t4", steps=200):
    text = script(style, f"{name}.t.dump", steps, "infile bodies.txt", lammps)
    return text.replace("timestep 0.002", temps + "timestep 0.002").replace(
        "pe temp", "pe temp " + columns)


@pytest.mark.skipif(not have_lmp(), reason="LAMMPS lmp not installed")
@pytest.mark.parametrize("style,nprocs", [("rigid", 2), ("rigid/small", 1)])
def test_temperature_dof_of_partial_bodies_match_lammps(short_gas, style, nprocs):
    """compute temp of a group with part of a body (rods 1-30: the first 8
    bodies and 2 of the 3 rods of body 9) and the free rods, of all rods with
    compute_modify extra/dof 5, and with extra/dof 0: the same temperatures
    (hence dof) as LAMMPS, which removes 3M - 3 of the group's 2 per rod for
    each body whose M rods are all in the group and nothing for a partial
    body, with the same warning."""
    work = short_gas
    out = {}
    for name, lammps in (("lmp", True), ("dem2d", False)):
        text = _with_temps(style, name, lammps)
        if lammps:
            run_lmp(text, str(work), input_name="in.lmp", log_name="log.lmp")
            log = work / "log.lmp"
        else:
            run_dem2d(text, str(work), nprocs=nprocs, input_name="in.temps")
            log = work / "log.dem2d"
        assert "WARNING: Computing temperature of portions of rigid bodies" in \
            log.read_text(), name
        out[name] = read_thermo(str(log))[-1]
    ref, got = out["lmp"], out["dem2d"]
    for key in ("c_t1", "c_t2", "c_t4", "Temp"):
        assert np.abs(got[key] - ref[key]).max() <= 1e-9 * np.abs(ref[key]).max(), key
    # dof: mixed 2*40 - 2 - (4*6 + 4*9) = 18, all 2*66 - 5 - 120 = 7, extra 0: 20
    ke = ref["c_t1"][0] * 18
    assert ref["c_t4"][0] == pytest.approx(ke / 20, rel=1e-12)


@pytest.mark.skipif(not have_lmp(), reason="LAMMPS lmp not installed")
def test_temperature_of_body_rods_only_is_refused_as_lammps(short_gas):
    """A group of only the bodies' rods has 2 dof per rod but loses 3M - 3 per
    body: 2*56 - 2 - 120 < 0, which LAMMPS (and dem2d) stop on."""
    work = short_gas
    temps = "compute t3 bodies temp\n"
    for name, lammps in (("lmp", True), ("dem2d", False)):
        text = _with_temps("rigid", name, lammps, temps, "c_t3", steps=10)
        if lammps:
            with pytest.raises(RuntimeError, match="degrees of freedom < 0"):
                run_lmp(text, str(work), input_name="in.lmp", log_name="log.lmp")
        else:
            proc = run_dem2d(text, str(work), input_name="in.t3", check=False)
            assert proc.returncode != 0
            assert "ERROR: Temperature compute degrees of freedom < 0 (compute t3: " \
                "2 x 56 rods - 2 extra - 120 removed by fixes = -10;" in \
                proc.stdout + proc.stderr
