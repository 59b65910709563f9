"""Ghosts of swaps a rank sends to itself (AtomVecLine.copy_border, one
kernel) are the ghosts the buffer path (pack_border, then unpack_border)
makes from the same atoms: every border field, the bonus entries and their
owners, with and without ghost velocities."""

import numpy as np
import pytest

from test_line_lj_sublist import write_mixed

from dem2d.atom_vec_line import BONUS_FIELDS, FIELDS_BORDER_VEL

# every field a border carries (a field added there is compared here too)
FIELDS = tuple(f for f in FIELDS_BORDER_VEL if f not in BONUS_FIELDS) + ("line",)


def _sim(path, vel):
    from mpi4py import MPI
    from dem2d import styles  # noqa: F401
    from dem2d.simulation import Simulation
    sim = Simulation(world=MPI.COMM_SELF, screen=None, logname=None)
    for line in ["units lj", "atom_style line", "dimension 2", "boundary p p p",
                 f"read_data {path}", "pair_style line/lj 8.0",
                 "pair_coeff * * 1.0 1.0 1.0 1.0 2.5",
                 "velocity all create 0.5 4928 loop geom",
                 "comm_modify vel yes" if vel else "", "run 0"]:
        sim.input.one(line)
    return sim


def _ghosts(sim):
    atom, avec = sim.atom, sim.atom.avec
    n, nall = atom.nlocal, atom.nall
    got = {name: getattr(atom, name)[n:nall].copy() for name in FIELDS}
    rows = got["line"]
    has = rows >= 0
    got["length"] = avec.length[rows[has]]
    got["theta"] = avec.theta[rows[has]]
    got["owner"] = avec.ilocal[rows[has]]
    got["nghost_bonus"] = avec.nghost_bonus
    return got


@pytest.mark.parametrize("vel", [False, True])
def test_self_swaps_copy_the_ghosts_the_buffers_give(tmp_path, vel):
    path = tmp_path / "data.mixed"
    write_mixed(str(path))
    sim = _sim(path, vel)
    atom, avec = sim.atom, sim.atom.avec
    n = atom.nlocal
    assert atom.nall - n > 20 and np.any(atom.line[:n] < 0)
    rng = np.random.default_rng(5)             # every field distinct per atom
    atom.molecule[:n] = rng.permutation(n) + 1
    atom.mask[:n] = rng.integers(1, 1 << 20, n)
    atom.rmass[:n] = rng.random(n) + 0.5
    atom.radius[:n] = rng.random(n) + 0.5
    atom.v[:n] = rng.random((n, 2))
    atom.omega[:n] = rng.random(n)
    sim.comm.borders()
    kernel = _ghosts(sim)

    def buffered(idx, shift, vshift=None, vel=False):
        buf = avec.pack_border_vel(idx, shift, vshift) if vel else \
            avec.pack_border(idx, shift)
        avec.unpack_border(buf, vel=vel)
    avec.copy_border = buffered
    sim.comm.borders()
    ref = _ghosts(sim)
    assert ref["nghost_bonus"] == kernel["nghost_bonus"] > 10
    for name, want in ref.items():
        if vel or name not in ("v", "omega"):
            np.testing.assert_array_equal(kernel[name], want, err_msg=name)
    sim.close()
