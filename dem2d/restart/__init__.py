"""Restart files (HDF5 through h5py): ``write_restart``, ``restart``, ``read_restart``.

Modules: ``format`` (constants, per-rod columns, JSON of states), ``writer``,
``reader``, ``handshake`` (exact continuation).  Each subsystem gives and takes
its own state: ``Domain.restart_attrs``/``read_restart_attrs``,
``Neighbor.restart_settings``/``restore_build``, the fix and pair methods below.

Format ``dem2d restart`` version 1, self-describing:

* root attributes: ``format``, ``version``, ``units``, ``dimension``, box
  (``boxlo``, ``boxhi``, ``zlo``, ``zhi``), ``boundary``, ``ntimestep``,
  ``atime``, ``atimestep``, ``dt``, ``ntypes``, ``natoms``, ``nprocs`` and
  ``procgrid`` of the writer and its cut fractions ``xsplit``/``ysplit``
  (restored when read on the same grid), ``groups`` (JSON list of names, mask bit k =
  name k), ``newton_pair``, ``comm_vel``, ``comm_cutoff``, ``pair_style``
  (JSON ``[style, args...]``) and ``pair_coeffs`` (JSON list of the
  ``pair_coeff`` argument lists, replayed on reading), ``complete`` (written
  last);
* ``atoms/<field>``: one dataset per field of ``AtomVecLine.pack_restart``
  (x, tag, type, mask, image, v, molecule, rmass, radius, omega, lineflag,
  length, theta) plus f and torque, rows ordered rank by rank, each rank's rows
  in its own owned order; ``atoms/rank_counts`` gives the rows per rank;
* ``neighbor/``: the neighbor-list state of the writer (attributes ``ago``,
  ``skin``, ... and per-rod ``xhold`` [, ``thetahold``]) when the lists were
  current for the owned rods;
* ``extra/<fix-ID>/<key>``: per-rod state of each fix in ``sim.atom.extra``
  (contact history ...), a table of records with a ``tag`` column (the rod
  each record belongs to); attributes ``style`` and ``kind``;
* ``fixes/<fix-ID>``, ``pair_state``: JSON text of ``write_restart_state()``.

Protocols for styles that have state (methods of the ``Fix`` and ``Pair``
bases with do-nothing defaults; a style overrides the ones it needs):

* fixes in ``sim.atom.extra`` (per-rod state): ``pack_restart() -> dict`` of
  equal-length arrays, one record per entry, with a ``tag`` column (the owning
  rod's tag); not collective; and ``unpack_restart(data)``, which replaces
  the fix's state by ``data`` (same keys), holding the records of at least
  the rods this rank owns (records of other rods may be present: ignore them).
  It is called at the setup of the first run after ``read_restart``, before
  rods migrate, and again at the end of that setup.  A fix whose
  ``pack_restart()`` gives None (the default) has its ``pack_exchange`` rows (one per owned rod) written
  instead and given back through ``unpack_exchange(0, rows)``;
* any fix: ``write_restart_state() -> dict`` (None, the default: nothing; arrays, numbers, strings, nested
  dicts, e.g. ``generator.bit_generator.state``; called on every rank, rank 0's
  value is written) and ``read_restart_state(d)``, called on every rank when a
  fix with the same ID and style is defined after ``read_restart`` (as LAMMPS
  does), and once more at the end of the first run's setup; it must be
  idempotent.  The pair style may implement the same two methods.

Exact continuation: when the first run after ``read_restart`` starts at the
restart's step, on the writer's number of ranks and processor grid, with the
same timestep, pair style and coefficients, neighbor and comm settings, its
setup rebuilds ghosts and neighbor lists from the positions at the writer's
last neighbor build (so lists, ghost order and summation order are the
writer's), skips pbc/exchange, and ends by putting back the written forces,
torques, per-rod fix state and fix/pair state.  The run then continues bit for
bit.  Otherwise setup reneighbors as usual (results agree to round-off).

Writing never holds all rods on one rank: rank 0 receives each rank's rows in
chunks of at most ``CHUNK_ROWS`` and writes them to a temporary file in the
target's folder, renamed over the target when complete.
"""

from .format import dumps_state, loads_state  # noqa: F401
