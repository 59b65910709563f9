"""Helpers shared by the scene-building commands (create_atoms, delete_atoms,
displace_atoms, replicate, reset_atoms): every rank computes the same global
answer in LAMMPS's one-rank order, then keeps the atoms its subdomain owns, so
the result does not depend on the number of ranks."""

import numpy as np
from mpi4py import MPI

from ..errors import DemError


def clear_ghosts(sim):
    """Forget ghosts before owned atoms are added, removed or moved (the next
    run's setup rebuilds them), as LAMMPS's commands do."""
    atom = sim.atom
    atom.nghost = 0
    atom.avec.clear_bonus()


def refuse_renumber(sim, what):
    """New IDs would orphan the partner IDs that contact-history fixes store."""
    if sim.atom.extra:
        raise DemError(f"{what}: cannot renumber atom IDs while fixes store per-atom "
                       "contact history (use compress no, or renumber before them)")


def max_tag(sim):
    atom = sim.atom
    return int(sim.world.allreduce(int(atom.tag[:atom.nlocal].max(initial=0)), op=MPI.MAX))


def owned(sim, x):
    """Mask of centres x (n, 2), already inside the box, that this rank owns."""
    comm = sim.comm
    if sim.nprocs == 1:
        return np.ones(len(x), bool)
    return comm.owner_ranks(x) == comm.cart.Get_rank()


def add_points(sim, x, types, tags):
    """Append LAMMPS's created particles at centres x: points (lineflag 0) of
    diameter 1 and density 1, molecule 0, at rest; only the owned ones."""
    keep = owned(sim, x)
    n = int(keep.sum())
    values = np.zeros((n, 4))
    values[:, 1] = np.asarray(types)[keep]
    values[:, 3] = 1.0
    sim.atom.avec.data_atom(np.asarray(tags)[keep], values, x[keep])
    sim.atom.count_global()


def gather_rows(sim):
    """Exchange rows (with their columns) of every atom, on every rank, sorted by tag."""
    from ..atom_vec_line import FIELDS_EXCHANGE, layout
    atom = sim.atom
    rows = atom.avec.pack_exchange(np.arange(atom.nlocal))
    if sim.nprocs > 1:
        rows = np.concatenate(sim.world.allgather(rows))
    cols = layout(FIELDS_EXCHANGE)[0]
    order = np.argsort(rows[:, cols["tag"]], kind="stable")
    return rows[order], cols


def replace_all(sim, rows, cols):
    """Make ``rows`` (every atom, the same on every rank) the whole system:
    each rank keeps those whose centre it owns (centres must be in the box)."""
    atom = sim.atom
    clear_ghosts(sim)
    atom.avec.copy(np.zeros(0, np.int64))
    keep = owned(sim, rows[:, cols["x"]])
    atom.avec.unpack_exchange(np.ascontiguousarray(rows[keep]))
    atom.count_global()


def wrap_and_migrate(sim, what):
    """After owned centres moved: wrap them into periodic boxes, send each to
    its owner, and fail as LAMMPS does if any left a non-periodic box."""
    atom = sim.atom
    before = atom.count_global()
    clear_ghosts(sim)
    for _ in range(1000):           # as LAMMPS's remap: one box length at a time
        image = atom.image[:atom.nlocal].copy()
        sim.domain.pbc(vremap=False)
        if np.array_equal(image, atom.image[:atom.nlocal]):
            break
    n = atom.nlocal
    inside = sim.domain.inside(atom.x[:n])
    if not inside.all():
        atom.avec.copy(np.flatnonzero(inside))
    sim.comm.migrate()
    if atom.count_global() != before:
        raise DemError(f"Lost atoms via {what}: original {before} current {atom.natoms}")
