"""pair line/lj's per-step path, the list of sub-particle pairs (issue 19):
the same forces (and energy and virial on energy steps) as the rod-pair kernel that tests every sub-particle pair of
every listed rod pair, and LAMMPS's trajectory, for rods of two sub-particle
counts (one long enough for the index-range search), point particles, three
types with their own coefficients, and rod pairs that need the centre test."""

import numpy as np
import pytest

from lammps_ref import have_lmp, mpirun_path, read_dump, read_thermo, run_lmp
from scenes import run_dem2d
from tools import rodgen

RANKS = [1, 2, 3] if mpirun_path() else [1]


def write_mixed(path):
    """60 rods of length 13 at random (segments >= 1.2 apart); every third is
    type 2, every fifth a type 3 point particle at its centre (lineflag 0)."""
    rods = rodgen.random_rods(60, 13.0, 0.25, thickness=1.2, seed=17)
    xlo, xhi, ylo, yhi = rods["box"]
    e1, e2 = rodgen.rod_endpoints(rods["x"], rods["theta"], rods["length"])
    atoms, lines = [], []
    for k, c in enumerate(rods["x"]):
        kind = 3 if k % 5 == 0 else 2 if k % 3 == 0 else 1
        atoms.append("%d %d %d %d 1.0 %.17g %.17g 0" % (k + 1, k + 1, kind, kind != 3, *c))
        if kind != 3:
            lines.append("%d %.17g %.17g %.17g %.17g" % (k + 1, *e1[k], *e2[k]))
    with open(path, "w") as f:
        f.write(f"rods and points\n\n{len(atoms)} atoms\n3 atom types\n{len(lines)} lines\n\n"
                f"{xlo} {xhi} xlo xhi\n{ylo} {yhi} ylo yhi\n-0.5 0.5 zlo zhi\n\n"
                "Atoms # line\n\n" + "\n".join(atoms) + "\n\nLines\n\n"
                + "\n".join(lines) + "\n")


# sub-particle sizes: 1 for type 1 (14 per rod), 2 for type 2 (7), 0 for the
# points; the pair cutoff is so long that every term within a sub-cutoff has
# its centres within it (no centre test), except with {cut} = 8
SCRIPT = """units lj
atom_style line
dimension 2
boundary p p p
{newton}
read_data data.mixed
pair_style line/lj {cut}
pair_coeff 1 1 1.0 1.0 1.0 1.0 2.5
pair_coeff 2 2 2.0 2.0 0.7 0.9 2.2
pair_coeff 1 2 1.0 2.0 0.5 1.1 2.8
pair_coeff 1 3 1.0 0.0 1.2 1.0 2.5
pair_coeff 2 3 2.0 0.0 0.8 1.0 2.4
pair_coeff 3 3 0.0 0.0 1.0 1.0 0.0 3.0
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
velocity all create 0.5 4928 loop geom
group rods type 1 2
group points type 3
fix 1 rods nve/line
fix 2 points nve
timestep 0.002
thermo 100
thermo_style custom step temp ke pe etotal press
thermo_modify format float %.15g
dump 1 all custom 400 {dump} id x y vx vy fx fy tqz
dump_modify 1 sort id format float %.17g
run 400
"""


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    path = tmp_path_factory.mktemp("sublist")
    write_mixed(str(path / "data.mixed"))
    return path


def _sim(work, cut, steps):
    from mpi4py import MPI
    from dem2d import styles  # noqa: F401
    from dem2d.simulation import Simulation
    sim = Simulation(world=MPI.COMM_SELF, screen=None, logname=None)
    text = SCRIPT.format(cut=cut, newton="", dump=work / f"inproc{cut}.dump")
    for line in text.splitlines():
        line = line.replace("data.mixed", str(work / "data.mixed"))
        sim.input.one(line.replace("run 400", f"run {steps}"))
    return sim


def assert_list_gives_rod_pair_forces(sim, eflag=False):
    """pair.compute on a plain step (forced to build its list anew, so that
    the list path is seen to run) gives the rod-pair kernel's forces and
    torques on every listed rod pair, to 1e-12 of the largest of each; with
    ``eflag`` also its energy (to 1e-12) and virial (the sum of centre x
    force over the rods against the sum over rod pairs: to 1e-10 of the
    largest component)."""
    from dem2d.kernels import line_lj
    pair, atom = sim.force.pair, sim.atom
    pair.sublist.key = None
    out = []
    for fn in (lambda: pair.compute(eflag),
               lambda: pair._call(line_lj.compute, atom.nlocal, atom.nall, eflag,
                                  drift=np.inf)):
        atom.f[:] = 0.0
        atom.torque[:] = 0.0
        pair.out[:] = np.nan
        fn()
        out.append((atom.f[:atom.nall].copy(), atom.torque[:atom.nall].copy(),
                    pair.out[:4].copy()))
    assert pair.sublist.key == (sim.neighbor.ncalls, atom.nall)      # the list ran
    for got, ref in list(zip(*out))[:2]:
        assert np.abs(ref).max() > 0.1
        assert np.abs(got - ref).max() <= 1e-12 * np.abs(ref).max()
    if eflag:
        got, ref = out[0][2], out[1][2]
        assert abs(ref[0]) > 0.1 and abs(got[0] - ref[0]) <= 1e-12 * abs(ref[0])
        assert np.abs(got[1:] - ref[1:]).max() <= 1e-10 * np.abs(ref[1:]).max()


@pytest.mark.parametrize("cut, tested", [(20.0, False), (8.0, True)])
def test_sub_particle_list_gives_the_rod_pair_kernels_forces(work, cut, tested):
    """At several points of the run (so at several drifts since the build,
    which choose how many tiers of each rod's rows a step reads)."""
    from dem2d.kernels import line_lj
    sim = _sim(work, cut, 0)
    pair, atom, nb = sim.force.pair, sim.atom, sim.neighbor
    tiers = set()
    for k in range(8):
        sim.input.one("run 60")
        assert nb.drift <= nb.skin_seg
        assert_list_gives_rod_pair_forces(sim, eflag=k % 2 == 1)
        tiers.update(pair.sublist.tier.tolist())
    assert len(tiers) >= 3
    lst = pair.sublist
    assert len(lst.coeffs[0]) > 1 and len(lst.plain.kind) == len(lst.plain.partner)
    assert lst.plain.start[-1] > 0 and (lst.tested.start[-1] > 0) == tested
    dnum = pair._subparticles(atom.nall)[0]
    assert dnum.max() >= line_lj.PRUNE_MIN and 1 in dnum[:atom.nlocal]
    sim.close()


def test_without_a_distance_check_all_tiers_are_read(work):
    """``delay``: no check between builds, so the drift is unknown; the list
    is read whole and still gives the rod-pair kernel's forces."""
    from dem2d.kernels import line_lj_sublist
    sim = _sim(work, 20.0, 0)
    sim.input.one("neigh_modify delay 50 every 1 check yes")
    sim.input.one("run 30")
    nb = sim.neighbor
    assert nb.drift == nb.drift_one == np.inf
    assert_list_gives_rod_pair_forces(sim)
    assert np.all(sim.force.pair.sublist.tier == line_lj_sublist.TIERS - 1)
    sim.close()


def test_the_list_is_the_one_of_the_neighbor_build_whenever_it_is_built(work):
    """Built on a later step than the neighbor build (a thermo step there
    takes the rod-pair kernel; a restart's first run builds it at its
    setup), the list still holds the entries, in the order, that the rods'
    positions at the build give: a restarted run then sums in the order of
    the run it continues.  From the rods' positions on the later step
    instead, some entries would change tier, and so place, in their row."""
    sim = _sim(work, 20.0, 0)
    pair, atom, nb = sim.force.pair, sim.atom, sim.neighbor
    lst = pair.sublist
    built = []
    build = lst.build

    def recorded(*args):
        build(*args)
        built.append((nb.ncalls, [a.copy() for a in lst.plain.arrays()]))
    lst.build = recorded
    sim.input.one("neighbor 1.5 bin")
    sim.input.one("run 60")
    calls, lists = built[-1]
    assert nb.ncalls == calls and nb.drift > 0.05 * nb.skin_seg   # drifted, no build
    build(pair, atom.nall)
    for a, b in zip(lists, lst.plain.arrays()):
        np.testing.assert_array_equal(a, b)
    lst._build(pair, atom.nall)                # from the positions of now
    assert any(not np.array_equal(a, b) for a, b in zip(lists, lst.plain.arrays()))
    sim.close()


@pytest.mark.skipif(not have_lmp(), reason="LAMMPS lmp not installed")
@pytest.mark.parametrize("cut", [20.0, 8.0])
def test_mixed_scene_matches_lammps(work, cut):
    run_lmp(SCRIPT.format(cut=cut, newton="", dump=f"lmp{cut}.dump"), str(work),
            log_name=f"lmp{cut}.log")
    ref = read_dump(str(work / f"lmp{cut}.dump"))[400]["data"]
    ref_thermo = read_thermo(str(work / f"lmp{cut}.log"))[0]
    assert np.abs(ref[:, 5:8]).max() > 0.1            # the scene interacts
    for nprocs, newton in [(n, "") for n in RANKS] + [(min(RANKS[-1], 2), "newton off")]:
        name = f"{cut}.{nprocs}.{bool(newton)}"
        run_dem2d(SCRIPT.format(cut=cut, newton=newton, dump=f"{name}.dump"), str(work),
                  nprocs=nprocs, args=("-log", f"{name}.log"))
        got = read_dump(str(work / f"{name}.dump"))[400]["data"]
        np.testing.assert_array_equal(got[:, 0], ref[:, 0])
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9 * np.abs(ref).max(),
                                   err_msg=name)
        thermo = read_thermo(str(work / f"{name}.log"))[0]
        for key in ("PotEng", "TotEng", "Press"):
            np.testing.assert_allclose(thermo[key], ref_thermo[key], rtol=1e-10,
                                       atol=1e-12, err_msg=f"{key}, {name}")


def test_one_type_of_rods_stores_no_slot_per_term(tmp_path):
    """Monodisperse rods: one coefficient set, so no entry carries a slot;
    the forces are still the rod-pair kernel's."""
    from mpi4py import MPI
    from dem2d import styles  # noqa: F401
    from dem2d.simulation import Simulation
    from scenes import LJ_SCRIPT, jittered_rods, write_scene
    write_scene(str(tmp_path / "data.rods"), jittered_rods(12, 16, 5.0, 0.45, seed=4),
                temperature=0.6, seed=5)
    sim = Simulation(world=MPI.COMM_SELF, screen=None, logname=None)
    text = LJ_SCRIPT.format(data=tmp_path / "data.rods", dt=0.002, thermo=1000,
                            dump_every=1000, dump=tmp_path / "d.dump", steps=100)
    for line in text.splitlines():
        sim.input.one(line)
    lst = sim.force.pair.sublist
    assert len(lst.plain.kind) == 1 and len(lst.coeffs[0]) == 1
    assert_list_gives_rod_pair_forces(sim)
    sim.close()


def test_coincident_sub_particles_give_nan_on_the_list_path(tmp_path):
    """Two crossing rods, then one moved (within the list's reach, no
    rebuild) so that their middle sub-particles coincide: the list path gives
    them a NaN force (what the run's finite-force check catches) and the pair
    style names the cause from the positions that path placed."""
    from mpi4py import MPI
    from dem2d import styles  # noqa: F401
    from dem2d.errors import DemError
    from dem2d.simulation import Simulation
    from test_runtime_faults import script, two_rods
    (tmp_path / "data.rods").write_text(two_rods((3, 5, 7, 5), (5, 3.5, 5, 7.5)))
    sim = Simulation(world=MPI.COMM_SELF, screen=None, logname=None)
    for line in script(run=0).splitlines():
        sim.input.one(line.replace("data.rods", str(tmp_path / "data.rods")))
    pair, atom, nb = sim.force.pair, sim.atom, sim.neighbor
    assert nb.drift == 0.0 and np.isfinite(atom.f[:atom.nlocal]).all()
    atom.x[np.flatnonzero(atom.tag[:atom.nlocal] == 2), 1] -= 0.5
    sim.comm.forward_comm()
    atom.f[:] = 0.0
    atom.torque[:] = 0.0
    pair.sublist.key = None
    pair.compute(False)
    assert pair.sublist.key is not None                    # the list path ran
    assert np.isnan(atom.f[:atom.nlocal]).all()
    with pytest.raises(DemError, match="zero distance"):
        pair.explain_nonfinite(MPI.COMM_SELF)
    sim.close()
