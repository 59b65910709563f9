"""Every public call of dem2d.api checked against an independent reference, on
any number of ranks: in pytest (one rank, ``check_all``) and as a script under
``mpirun -np 2 python tests/api_check.py WORKDIR`` (prints ``API OK ranks=N``).

References: the ``write_data`` file (gathered arrays), closed-form sums over the
gathered arrays (ke, nematic S, gravity energy, fix external motion), the
thermo line the run printed, segment geometry (contact/local rows).  It also
runs ``in.same`` through ``file`` and ``commands_list`` (dumps ``api.*`` and
``list.*``), for the caller to compare with the command-line program's dumps.
"""

import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from lammps_ref import read_thermo  # noqa: E402
from scenes import data_sections  # noqa: E402

from dem2d import api  # noqa: E402
from dem2d.errors import DemError  # noqa: E402

SCENE = """units lj
dimension 2
atom_style line
boundary p p p
region box block 0 30 0 24 -0.5 0.5
create_box 2 box
create_lines 40 type 1 length 3.0 thickness 1.0 density 1.0 seed 7
create_lines 30 type 2 length 2.0 thickness 0.8 density 2.0 seed 8
pair_style line/gran/hooke/history 1.0e3 NULL 10.0 NULL 0.5 1
pair_coeff 1 1 1.0 1.0
pair_coeff 2 2 0.8 0.8
pair_coeff 1 2 1.0 0.8
velocity all create 3.0 5 rot yes
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
fix g all gravity 0.5 vector 0 -1 0
compute S all nematic
compute p all property/atom id x theta
compute c all contact/local id1 id2 fn
group one type 1
variable s equal c_S[1]
variable dbl atom 2*x
variable name string rods
thermo_style custom step ke pe c_S[1]
thermo_modify format float %.17g
thermo 50
timestep 0.002
dump d all custom 50 ${out}.dump id type x y vx vy omegaz theta length
dump_modify d sort id format float %.17g
dump g all gsd 50 ${out}.gsd
"""

FREE_RODS = """units lj
dimension 2
atom_style line
boundary p f p
region box block 0 40 0 40 -0.5 0.5
create_box 1 box
region mid block INF INF 10 30 -0.5 0.5
create_lines 6 type 1 length 2.0 thickness 0.5 density 1.0 seed 3 region mid
pair_style line/gran/hooke 1.0e3 NULL 0.0 NULL 0.0 1
pair_coeff * * 0.5 0.5
neigh_modify exclude type 1 1
velocity all set 7.0 0.0 0.0
fix 1 all nve/line
fix e all external pf/callback 10 1
fix a all external pf/array 1
fix w all wall/gran hooke 1.0e3 NULL 0.0 NULL 0.0 1 yplane 0.0 40.0
thermo 100
timestep 0.01
"""


def expect_error(call, *words):
    """``call()`` must raise DemError whose one line holds ``words``."""
    try:
        call()
    except DemError as err:
        text = str(err)
        assert text.startswith("ERROR: ") and "\n" not in text, text
        for w in words:
            assert w in text, (w, text)
        return err
    raise AssertionError(f"no DemError from {call}")


def segment_distance(p1, p2, q1, q2):
    """Distance between segments p1p2 and q1q2 (not crossing): the least of the
    four endpoint-to-segment distances."""
    def point_seg(a, b, c):
        ab = b - a
        t = np.clip(np.dot(c - a, ab) / np.dot(ab, ab), 0.0, 1.0)
        return np.linalg.norm(a + t * ab - c)
    return min(point_seg(q1, q2, p1), point_seg(q1, q2, p2),
               point_seg(p1, p2, q1), point_seg(p1, p2, q2))


def check_scene(work, comm):
    me = comm.Get_rank()
    for bad, words in ((["-h"], "-h"), (["in.rods"], "call file(path)"),
                       (["-bogus"], "-bogus"), (["-echo", "loud"], "loud")):
        expect_error(lambda bad=bad: api.Dem2D(cmdargs=bad, comm=comm), words)
    lmp = api.Dem2D(cmdargs=["-log", os.path.join(work, f"scene{comm.Get_size()}.log"),
                             "-screen", "none", "-var", "out",
                             os.path.join(work, "scene")], comm=comm)
    lines = SCENE.splitlines()
    # commands_string (with a continuation), commands_list, command
    lmp.commands_string("\n".join(lines[:6]) + "\ncreate_lines 40 type 1 &\n"
                        "   length 3.0 thickness 1.0 density 1.0 seed 7")
    lmp.commands_list(lines[7:])
    assert lmp.get_natoms() == 70
    lmp.command("run 200")
    lmp.command(f"write_data {os.path.join(work, 'api.data')}")

    # gather_atoms == write_data on every rank
    comm.Barrier()
    sec = data_sections(os.path.join(work, "api.data"))
    atoms, ends, vel = sec["Atoms"], sec["Lines"], sec["Velocities"]
    ids = lmp.gather_atoms("id")
    np.testing.assert_array_equal(ids, atoms[:, 0])
    np.testing.assert_array_equal(lmp.gather_atoms("molecule"), atoms[:, 1])
    np.testing.assert_array_equal(lmp.gather_atoms("type"), atoms[:, 2])
    x, image = lmp.gather_atoms("x"), lmp.gather_atoms("image")
    lo, hi, xy, yz, xz, periodic, change = lmp.extract_box()
    box = np.array(hi[:2]) - np.array(lo[:2])
    assert (xy, yz, xz, periodic, change) == (0.0, 0.0, 0.0, [1, 1, 1], 0)
    # unwrapped centres agree (write_data wraps, the run state need not be wrapped)
    assert np.abs((x + image * box) - (atoms[:, 5:7] + atoms[:, 8:10] * box)).max() < 1e-12
    theta, length = lmp.gather_atoms("theta"), lmp.gather_atoms("length")
    t = np.column_stack([np.cos(theta), np.sin(theta)]) * (0.5 * length)[:, None]
    shift = atoms[:, 5:7] - x
    assert np.abs(x - t + shift - ends[:, 1:3]).max() < 1e-12
    assert np.abs(x + t + shift - ends[:, 3:5]).max() < 1e-12
    v, omega, mass = lmp.gather_atoms("v"), lmp.gather_atoms("omega"), lmp.gather_atoms("mass")
    np.testing.assert_array_equal(v, vel[:, 1:3])
    np.testing.assert_array_equal(omega, vel[:, 6])
    np.testing.assert_allclose(mass, atoms[:, 4] * length, rtol=1e-14)
    assert lmp.gather_atoms("f").shape == (70, 2) and lmp.gather_atoms("torque").shape == (70,)

    # extract_atom: this rank's rods, views
    n = lmp.extract_global("nlocal")
    assert int(comm.allreduce(n)) == 70
    xl = lmp.numpy.extract_atom("x")
    assert xl.shape == (n, 2) and np.shares_memory(xl, lmp.sim.atom.x)
    assert np.shares_memory(lmp.extract_atom("theta"), lmp.sim.atom.avec.theta)
    rows = np.searchsorted(ids, lmp.extract_atom("id"))
    np.testing.assert_array_equal(xl, x[rows])
    np.testing.assert_array_equal(lmp.extract_atom("theta"), theta[rows])

    # get_thermo: the printed thermo line and closed forms
    last = {k: val[-1] for k, val in
            read_thermo(os.path.join(work, f"scene{comm.Get_size()}.log"))[-1].items()} \
        if me == 0 else None
    last = comm.bcast(last)
    assert lmp.get_thermo("step") == 200 == lmp.extract_global("ntimestep")
    assert lmp.get_thermo("pe") == last["PotEng"] and lmp.get_thermo("ke") == last["KinEng"]
    ke = 0.5 * np.sum(mass * np.sum(v * v, axis=1)) / 70
    assert abs(lmp.get_thermo("ke") - ke) < 1e-13 * ke
    q = np.mean(np.exp(2j * theta))
    assert abs(lmp.get_thermo("c_S[1]") - abs(q)) < 1e-13
    assert lmp.get_thermo("atoms") == 70
    expect_error(lambda: lmp.get_thermo("bogus"), "bogus")

    # extract_compute: global, per-atom, local
    S = lmp.extract_compute("S", api.LMP_STYLE_GLOBAL, api.LMP_TYPE_VECTOR)
    assert abs(S[0] - abs(q)) < 1e-13 and abs(S[1] - np.angle(q) / 2) < 1e-12
    assert lmp.extract_compute("S", api.LMP_STYLE_GLOBAL, api.LMP_SIZE_VECTOR) == 2
    prop = lmp.extract_compute("p", api.LMP_STYLE_ATOM, api.LMP_TYPE_ARRAY)
    np.testing.assert_array_equal(prop[:, 0], lmp.extract_atom("id"))
    np.testing.assert_array_equal(prop[:, 1], xl[:, 0])
    np.testing.assert_array_equal(prop[:, 2], lmp.extract_atom("theta"))
    assert lmp.extract_compute("p", api.LMP_STYLE_ATOM, api.LMP_SIZE_COLS) == 3
    contacts = lmp.extract_compute("c", api.LMP_STYLE_LOCAL, api.LMP_TYPE_ARRAY)
    nrows = lmp.extract_compute("c", api.LMP_STYLE_LOCAL, api.LMP_SIZE_ROWS)
    assert contacts.shape == (nrows, 3)
    assert int(comm.allreduce(nrows)) >= 1            # the scene has contacts
    thick = np.array([0.0, 1.0, 0.8])[lmp.gather_atoms("type")]
    e1, e2 = x - t, x + t
    for i1, i2, fn in contacts:
        a, b = np.searchsorted(ids, [i1, i2])
        img = -np.round((x[b] - x[a]) / box) * box
        dist = segment_distance(e1[a], e2[a], e1[b] + img, e2[b] + img)
        assert i1 < i2 and fn != 0 and dist < 0.5 * (thick[a] + thick[b]), (i1, i2, dist, fn, x[a], x[b], thick[a], thick[b])
    expect_error(lambda: lmp.extract_compute("S", api.LMP_STYLE_GLOBAL,
                                             api.LMP_TYPE_ARRAY), "Compute S")
    expect_error(lambda: lmp.extract_compute("nope", api.LMP_STYLE_GLOBAL,
                                             api.LMP_TYPE_SCALAR), "nope")

    # extract_fix: gravity's energy is -sum m g.x (g = (0, -0.5))
    eg = lmp.extract_fix("g", api.LMP_STYLE_GLOBAL, api.LMP_TYPE_SCALAR)
    assert abs(eg - 0.5 * np.sum(mass * x[:, 1])) < 1e-12 * abs(eg)

    # extract_variable
    assert lmp.extract_variable("s") == lmp.get_thermo("c_S[1]")
    np.testing.assert_array_equal(lmp.extract_variable("dbl"), 2 * xl[:, 0])
    one = lmp.extract_atom("type") == 1
    np.testing.assert_array_equal(lmp.extract_variable("dbl", "one"),
                                  np.where(one, 2 * xl[:, 0], 0.0))
    assert lmp.extract_variable("name") == "rods"
    assert lmp.extract_variable("s", vartype=api.LMP_VAR_STRING) == f"{S[0]:.15g}"
    expect_error(lambda: lmp.extract_variable("missing"), "missing")

    # extract_global
    assert lmp.extract_global("units") == "lj" and lmp.extract_global("dimension") == 2
    assert lmp.extract_global("natoms") == 70 and lmp.extract_global("ntypes") == 2
    assert lmp.extract_global("dt") == 0.002 and lmp.extract_global("boxhi") == hi
    expect_error(lambda: lmp.extract_global("nope"), "nope")

    # scatter_atoms: shift every centre across the periodic boundary, turn theta
    # by whole turns, set two velocities; rods move to their new owners
    new_x = x + np.array([20.0, 13.0])
    lmp.scatter_atoms("x", new_x)
    got, got_image = lmp.gather_atoms("x"), lmp.gather_atoms("image")
    assert np.abs(got + got_image * box - (new_x + image * box)).max() < 1e-12
    assert np.all((got >= 0) & (got < box))
    lmp.scatter_atoms("theta", theta + 2 * np.pi * np.arange(-3, 67))
    assert np.abs(lmp.gather_atoms("theta") - theta).max() < 1e-12
    lmp.scatter_atoms("v", [[1.0, 2.0], [3.0, 4.0]], ids=[5, 9])
    vv = lmp.gather_atoms("v")
    np.testing.assert_array_equal(vv[[4, 8]], [[1.0, 2.0], [3.0, 4.0]])
    np.testing.assert_array_equal(np.delete(vv, [4, 8], 0), np.delete(v, [4, 8], 0))
    lmp.scatter_atoms("type", [2], ids=[1])
    assert lmp.gather_atoms("type")[0] == 2
    expect_error(lambda: lmp.scatter_atoms("v", [[0.0, 0.0]], ids=[999]), "not found")
    expect_error(lambda: lmp.scatter_atoms("v", [0.0, 1.0], ids=[1]), "shape")
    expect_error(lambda: lmp.scatter_atoms("length", [1.0], ids=[1]), "length")
    expect_error(lambda: lmp.scatter_atoms("type", [1.5], ids=[1]), "integers")
    lmp.command("run 10")                  # runs on after the rods moved ranks
    assert lmp.get_natoms() == 70

    # errors: one line with file:line, no exit, the instance goes on
    err = expect_error(lambda: lmp.command("fix 9 all nosuchstyle"), "nosuchstyle",
                       "(<string>:1)")
    assert err.message.startswith("Unknown fix style")
    expect_error(lambda: lmp.commands_string("print ok\nrun 5 bogus"), "(<string>:2)")
    expect_error(lambda: lmp.extract_atom("colour"), "colour")
    lmp.command("run 0")
    lmp.close()
    expect_error(lambda: lmp.command("run 0"), "closed")


def check_external(work, comm):
    """fix external on free rods: v = v0 + F t/m and omega = tau t/I exactly
    (constant force, velocity Verlet), with per-rod torques that must stay with
    their rods while they cross rank boundaries."""
    lmp = api.lammps(cmdargs=["-log", "none", "-screen", "none"], comm=comm)
    lmp.commands_string(FREE_RODS)
    calls, seen = [], set()

    def callback(caller, step, nlocal, tag, x, fext):
        assert caller == "me" and x.shape == (nlocal, 2) and fext.shape == (nlocal, 3)
        calls.append(step)
        seen.update(tag.tolist())
        fext[:, 0] = 0.3
        fext[:, 1] = -0.2
        fext[:, 2] = 0.01 * tag

    lmp.set_fix_external_callback("e", callback, "me")
    lmp.fix_external_get_force("a")[:] = [0.1, 0.0, 0.0]
    lmp.fix_external_set_energy_global("e", 2.5)
    lmp.command("run 200")                     # x moves 7 * 2 + ... : crosses ranks
    assert calls == list(range(0, 201, 10)), calls
    assert lmp.extract_fix("e", api.LMP_STYLE_GLOBAL, api.LMP_TYPE_SCALAR) == 2.5
    # the walls' vector: no force (never touched), positions 0 and 40, at rest
    wall = lmp.extract_fix("w", api.LMP_STYLE_GLOBAL, api.LMP_TYPE_VECTOR)
    np.testing.assert_array_equal(wall, [0, 0, 0, 0, 0, 40, 0, 0])
    assert lmp.extract_fix("w", api.LMP_STYLE_GLOBAL, api.LMP_TYPE_VECTOR, 5) == 40.0
    expect_error(lambda: lmp.extract_fix("w", api.LMP_STYLE_GLOBAL,
                                         api.LMP_TYPE_VECTOR, 8), "out of range")
    tag = lmp.gather_atoms("id")
    m, length = lmp.gather_atoms("mass"), lmp.gather_atoms("length")
    t = 200 * 0.01
    v = lmp.gather_atoms("v")
    # pf/array's force travels too (it was set once, before the run)
    assert np.abs(v[:, 0] - (7.0 + 0.4 * t / m)).max() < 1e-12
    assert np.abs(v[:, 1] - (-0.2 * t / m)).max() < 1e-12
    inertia = m * length ** 2 / 12
    assert np.abs(lmp.gather_atoms("omega") - 0.01 * tag * t / inertia).max() < 1e-12
    owners = comm.allgather(seen)           # a rod seen on two ranks migrated
    migrated = set.intersection(*owners) if len(owners) > 1 else {0}
    assert migrated, owners

    def broken(*args):
        raise ValueError("bad value")
    lmp.set_fix_external_callback("e", broken)
    expect_error(lambda: lmp.command("run 1"), "Fix external e", "ValueError", "bad value")
    expect_error(lambda: lmp.set_fix_external_callback("1", callback), "not of style external")
    lmp.close()


def run_same(work, comm):
    """in.same through file() and commands_list(): dumps api.* and list.*."""
    path = os.path.join(work, "in.same")
    with api.Dem2D(cmdargs=["-log", "none", "-screen", "none", "-var", "out", "api"],
                   comm=comm) as lmp:
        lmp.file(path)
    with open(path) as fh:
        lines = fh.read().splitlines()
    with api.Dem2D(cmdargs=["-log", "none", "-screen", "none", "-var", "out", "list"],
                   comm=comm) as lmp:
        lmp.commands_list(lines)


def check_own_communicator(comm):
    """Each rank runs its own one-rank simulation on MPI.COMM_SELF; ``quit``
    ends a script, not the process."""
    from mpi4py import MPI
    lmp = api.Dem2D(cmdargs=["-log", "none", "-screen", "none"], comm=MPI.COMM_SELF)
    lmp.commands_string(FREE_RODS + "quit\nvariable after equal 1")
    expect_error(lambda: lmp.extract_variable("after"), "does not exist")
    lmp.command(f"create_lines {comm.Get_rank() + 1} type 1 length 2.0 thickness 0.5 "
                "density 1.0 seed 4 region mid")
    assert lmp.get_natoms() == lmp.extract_global("nlocal") == 7 + comm.Get_rank()
    expect_error(lambda: lmp.command("run 0"), "Fix external e callback function not set")
    lmp.commands_string("unfix e\nfix a all external pf/array 2\nrun 0")
    assert lmp.extract_global("ntimestep") == 0
    carried = [f.id for f in lmp.sim.atom.extra]     # a redefined fix replaces its state
    assert carried.count("a") == 1 and "e" not in carried, carried
    lmp.close()


def check_all(work, comm):
    check_scene(work, comm)
    check_external(work, comm)
    check_own_communicator(comm)
    if os.path.exists(os.path.join(work, "in.same")):
        run_same(work, comm)


if __name__ == "__main__":
    from mpi4py import MPI
    world = MPI.COMM_WORLD
    os.chdir(sys.argv[1])
    check_all(sys.argv[1], world)
    if world.Get_rank() == 0:
        print(f"API OK ranks={world.Get_size()}")
