"""Restart files (HDF5 through h5py): ``write_restart``, ``restart``, ``read_restart``.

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

Protocols for styles that have state (all optional):

* fixes in ``sim.atom.extra`` (per-rod state): ``pack_restart() -> dict`` of
  equal-length arrays, one record per entry, with a ``tag`` column (the owning
  rod's tag); not collective; and ``unpack_restart(data)``, which replaces
  the fix's state by ``data`` (same keys), holding the records of at least
  the rods this rank owns (records of other rods may be present: ignore them).
  It is called at the setup of the first run after ``read_restart``, before
  rods migrate, and again at the end of that setup.  A fix without
  ``pack_restart`` has its ``pack_exchange`` rows (one per owned rod) written
  instead and given back through ``unpack_exchange(0, rows)``;
* any fix: ``write_restart_state() -> dict`` (arrays, numbers, strings, nested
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

import json
import os
import time

import numpy as np
from mpi4py import MPI

from .args import integer
from .atom_vec_line import FIELDS_RESTART, WIDTH, layout
from .errors import DemError
from . import files
from .files import real_target, remove_quietly, space_error, temporary_name
from .registry import register

FORMAT = "dem2d restart"
VERSION = 1
CHUNK_ROWS = 1 << 19
INT_FIELDS = {"tag": np.int64, "type": np.int32, "mask": np.int32,
              "image": np.int32, "molecule": np.int64, "lineflag": np.int8}
TAG_TOKEN, TAG_ROWS = 7301, 7302


PAUSE = 0.0          # seconds between chunks: tests slow the writer down to kill it


def _chunk_rows():
    """Rows per message and per read (module attributes, so tests can shrink them)."""
    return max(int(CHUNK_ROWS), 1)


# ---- JSON with numpy arrays (fix and RNG states) ------------------------------
def _encode(obj):
    if isinstance(obj, np.ndarray):
        return {"__ndarray__": obj.tolist(), "dtype": obj.dtype.str,
                "shape": list(obj.shape)}
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, dict):
        return {str(k): _encode(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_encode(v) for v in obj]
    return obj


def _decode(obj):
    if isinstance(obj, dict):
        if "__ndarray__" in obj:
            return np.array(obj["__ndarray__"], dtype=np.dtype(obj["dtype"])).reshape(
                obj["shape"])
        return {k: _decode(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_decode(v) for v in obj]
    return obj


def dumps_state(state):
    return json.dumps(_encode(state))


def loads_state(text):
    return _decode(json.loads(text))


# ---- per-rod columns ------------------------------------------------------------
class Schema:
    """Per-rod datasets: (name, dtype, column or slice of a restart row)."""

    def __init__(self, neighbor_state, rotation):
        cols, m = layout(FIELDS_RESTART)
        self.entries = [(f"atoms/{name}", INT_FIELDS.get(name, np.float64),
                         cols[name]) for name in FIELDS_RESTART]
        self.width = m
        self._add("atoms/f", 2)
        self._add("atoms/torque", 1)
        if neighbor_state:
            self._add("neighbor/xhold", 2)
            if rotation:
                self._add("neighbor/thetahold", 1)

    def _add(self, name, width):
        col = slice(self.width, self.width + width) if width > 1 else self.width
        self.entries.append((name, np.float64, col))
        self.width += width

    def columns(self, sim, start, stop, neighbor_state, rotation):
        """Datasets' values for owned rods start..stop-1."""
        atom = sim.atom
        idx = np.arange(start, stop)
        base = atom.avec.pack_restart(idx)
        parts = [base, atom.f[idx], atom.torque[idx, None]]
        if neighbor_state:
            parts.append(sim.neighbor.xhold[idx])
            if rotation:
                parts.append(sim.neighbor.thetahold[idx, None])
        rows = np.hstack(parts)
        return {name: rows[:, col].astype(dtype) for name, dtype, col in self.entries}


def _extra_tables(sim):
    """One table of records per fix in atom.extra: (fix, kind, dict of arrays).

    ``pack_restart()`` records (with a ``tag`` column) where the fix has it;
    else one row per owned rod from ``pack_exchange`` (called once on every
    rank: it may be collective), zero-padded to the widest rank.
    """
    atom, world = sim.atom, sim.world
    n = atom.nlocal
    tables = []
    for fix in atom.extra:
        records = fix.pack_restart()
        if records is not None:
            data = {k: np.asarray(v) for k, v in records.items()}
            if "tag" not in data:
                raise DemError(f"Fix {fix.id}: pack_restart() must give a tag column")
            tables.append((fix, "records", data))
        else:
            rows = np.asarray(fix.pack_exchange(np.arange(n)), np.float64).reshape(n, -1)
            width = int(world.allreduce(rows.shape[1], op=MPI.MAX))
            pad = np.zeros((n, width))
            pad[:, :rows.shape[1]] = rows
            tables.append((fix, "rows", dict(tag=atom.tag[:n].astype(np.int64),
                                             rows=pad)))
    return tables


# ---- writing ----------------------------------------------------------------------
def _json_attr(value):
    return json.dumps(value)


def _header(sim, fh, counts, neighbor_state, rotation):
    dom, update, comm, nb = sim.domain, sim.update, sim.comm, sim.neighbor
    force = sim.force
    from . import __version__
    a = fh.attrs
    a["format"] = FORMAT
    a["version"] = VERSION
    a["dem2d_version"] = __version__
    a["units"] = sim.units
    a["dimension"] = sim.dimension
    a["boxlo"] = dom.boxlo
    a["boxhi"] = dom.boxhi
    a["triclinic"] = int(dom.triclinic)
    a["xy"] = float(dom.xy)
    a["zlo"] = dom.zlo
    a["zhi"] = dom.zhi
    a["boundary"] = _json_attr(dom.boundary)
    a["ntimestep"] = update.ntimestep
    a["atime"] = update.atime
    a["atimestep"] = update.atimestep
    a["nextsort"] = sim.atom.nextsort
    a["sortfreq"] = sim.atom.sortfreq
    a["dt"] = update.dt
    a["ntypes"] = sim.atom.ntypes
    a["natoms"] = int(sum(counts))
    a["nprocs"] = sim.nprocs
    a["procgrid"] = np.array(comm.procgrid)
    a["xsplit"] = np.asarray(comm.splits[0], float)
    a["ysplit"] = np.asarray(comm.splits[1], float)
    a["groups"] = _json_attr(sim.group.names)
    a["newton_pair"] = int(force.newton_pair)
    a["comm_vel"] = int(comm.ghost_velocity)
    a["comm_cutoff"] = comm.cutghostuser
    style, coeffs = pair_signature(sim)
    a["pair_style"] = _json_attr(style)
    a["pair_coeffs"] = _json_attr(coeffs)
    fh.create_dataset("atoms/rank_counts", data=np.array(counts, np.int64))
    g = fh.require_group("neighbor")
    g.attrs["valid"] = int(neighbor_state)
    g.attrs["rotation"] = int(rotation)
    if neighbor_state:
        g.attrs["ago"] = nb.ago
        g.attrs["lastcall"] = nb.lastcall
        g.attrs["settings"] = _json_attr(nb.restart_settings())
    fixes = fh.require_group("fixes")
    for fid, fix in sim.modify.fixes.items():
        state = fix.write_restart_state()
        if state is not None:
            ds = fixes.create_dataset(fid, data=dumps_state(state))
            ds.attrs["style"] = fix.style
    state = None if force.pair is None else force.pair.write_restart_state()
    if state is not None:
        fh.create_dataset("pair_state", data=dumps_state(state))


def pair_signature(sim):
    force = sim.force
    style = None
    if force.pair is not None:
        style = [force.pair_style] + list(force.pair_args)
    return style, [list(c) for c in force.pair_coeffs]


class _Table:
    """Rows of one table, rank by rank: ``counts`` per rank, ``get(start, stop)``
    gives this rank's rows as {dataset: array}; ``specs`` (dataset, dtype,
    trailing shape) is the same on every rank."""

    def __init__(self, counts, specs, get):
        self.counts, self.specs, self.get = counts, specs, get


def _specs_of(sim, data, prefix):
    """(dataset, dtype, trailing shape) of a dict of arrays, as on rank 0."""
    local = [(f"{prefix}/{k}", v.dtype.str, v.shape[1:]) for k, v in sorted(data.items())]
    return sim.world.bcast(local)


def write_restart(sim, path):
    """Write the whole state to ``path`` (collective; rank 0 does the I/O)."""
    import h5py
    atom, world, nb = sim.atom, sim.world, sim.neighbor
    atom.require_writable("restart")
    me = sim.me
    n = atom.nlocal
    counts = world.allgather(n)
    neighbor_state = bool(world.allreduce(
        int(len(nb.xhold) == n and nb.ncalls > 0 and nb.ago >= 0), op=MPI.MIN))
    rotation = neighbor_state and bool(world.allreduce(
        int(nb.rotation and len(nb.thetahold) == n),
        op=MPI.MIN))
    schema = Schema(neighbor_state, rotation)
    tables = [_Table(counts, [(name, np.dtype(dt).str, ()) if isinstance(col, int)
                              else (name, np.dtype(dt).str, (col.stop - col.start,))
                              for name, dt, col in schema.entries],
                     lambda a, b: schema.columns(sim, a, b, neighbor_state, rotation))]
    extra_attrs = []
    for fix, kind, data in _extra_tables(sim):
        prefix = f"extra/{fix.id}"
        k = len(data["tag"])
        specs = _specs_of(sim, data, prefix)
        for name, dt, trail in specs:
            key = name[len(prefix) + 1:]
            if key not in data:
                raise DemError(f"Fix {fix.id}: restart records differ across ranks",
                               collective=False)
            data[key] = np.ascontiguousarray(data[key], dtype=np.dtype(dt)).reshape(
                (k,) + tuple(trail))
        tables.append(_Table(world.allgather(k), specs,
                             lambda a, b, d=data, p=prefix: {
                                 f"{p}/{key}": v[a:b] for key, v in d.items()}))
        extra_attrs.append((prefix, fix.style, kind))
    chunk = _chunk_rows()
    pause = PAUSE
    fh, err, tmp, real = None, None, None, None
    if me == 0:
        try:
            real = real_target(path)          # a link stays a link
            tmp = temporary_name(real)
            err = _space_check(path, tables)
        except OSError as exc:
            err = f"Cannot write restart file {path}: {exc.strerror}"
    if me == 0 and err is None:
        try:
            files.track(tmp)
            fh = h5py.File(tmp, "w")
            _header(sim, fh, counts, neighbor_state, rotation)
            for table in tables:
                total = int(sum(table.counts))
                for name, dt, trail in table.specs:
                    fh.create_dataset(name, shape=(total,) + tuple(trail), dtype=dt)
            for prefix, style, kind in extra_attrs:
                fh.require_group(prefix).attrs["style"] = style
                fh[prefix].attrs["kind"] = kind
        except (OSError, ValueError, TypeError) as exc:
            err = f"Cannot write restart file {path}: {_one_line(exc)}"
            if fh is not None:
                fh.close()
            remove_quietly(tmp)
            files.done(tmp)
            fh = None
    err = world.bcast(err)
    if err:
        raise DemError(err)
    try:
        for table in tables:
            _stream(sim, fh, table, chunk, pause)
        if me == 0:
            fh.attrs["complete"] = 1
            fh.close()
            fh = None
            os.replace(tmp, real)
            files.done(tmp)
    except OSError as exc:
        if fh is not None:
            try:
                fh.close()
            except (OSError, RuntimeError):
                pass
        remove_quietly(tmp)
        files.done(tmp)
        raise DemError(f"Cannot write restart file {path}: {_one_line(exc)}",
                       collective=False)
    world.Barrier()


def _stream(sim, fh, table, chunk, pause):
    """Rank 0 writes the table's rows rank by rank, at most ``chunk`` at a time."""
    world, me = sim.world, sim.me
    if me != 0:
        count = table.counts[me]
        if not count:
            return
        world.recv(source=0, tag=TAG_TOKEN)
        for start in range(0, count, chunk):
            cols = table.get(start, min(start + chunk, count))
            for name, dt, trail in table.specs:
                world.Send(np.ascontiguousarray(cols[name], dtype=dt), dest=0,
                           tag=TAG_ROWS)
        return
    row = 0
    for rank, count in enumerate(table.counts):
        if count and rank:
            world.send(True, dest=rank, tag=TAG_TOKEN)
        for start in range(0, count, chunk):
            k = min(chunk, count - start)
            if rank == 0:
                cols = table.get(start, start + k)
            else:
                cols = {}
                for name, dt, trail in table.specs:
                    buf = np.empty((k,) + tuple(trail), dtype=dt)
                    world.Recv(buf, source=rank, tag=TAG_ROWS)
                    cols[name] = buf
            for name, dt, trail in table.specs:
                fh[name][row:row + k] = cols[name]
            row += k
            if pause:
                fh.flush()
                time.sleep(pause)


def _space_check(path, tables):
    """An error message when the folder cannot hold the file."""
    need = 1 << 20
    for table in tables:
        rows = int(sum(table.counts))
        for _, dt, trail in table.specs:
            need += rows * np.dtype(dt).itemsize * int(np.prod(trail, dtype=np.int64))
    return space_error(path, "restart", need)


def _one_line(exc):
    return " ".join(str(exc).split())


@register("command", "write_restart")
def write_restart_command(sim, args):
    sim.require_box("Write_restart")
    if len(args) != 1:
        raise DemError("Illegal write_restart command: expected FILE "
                       "(fileper/nfile are not needed: dem2d writes one HDF5 file)")
    path = args[0].replace("*", str(sim.update.ntimestep))
    write_restart(sim, path)


class RestartSchedule:
    """``restart N FILE`` (``*`` -> step) or ``restart N FILE1 FILE2`` (alternating)."""

    def __init__(self, every, files):
        self.every = every
        self.files = files
        self.toggle = 0

    def due(self, step):
        return step % self.every == 0

    def write(self, sim):
        if len(self.files) == 1:
            path = self.files[0].replace("*", str(sim.update.ntimestep))
        else:
            path = self.files[self.toggle]
            self.toggle = 1 - self.toggle
        write_restart(sim, path)


@register("command", "restart")
def restart_command(sim, args):
    if not args:
        raise DemError("Illegal restart command: expected N FILE [FILE2]")
    every = integer(args[0], "frequency", "restart", lo=0)
    if every == 0:
        if len(args) != 1:
            raise DemError("Illegal restart command: restart 0 takes no file")
        sim.output.restart = None
        return
    files = args[1:]
    if len(files) not in (1, 2):
        raise DemError("Illegal restart command: expected N FILE or N FILE1 FILE2")
    if len(files) == 1 and "*" not in files[0]:
        files = [files[0] + ".*"]
    sim.output.restart = RestartSchedule(every, files)


# ---- reading ------------------------------------------------------------------------
def _read_header(path):
    """Validate the file on rank 0; returns the header dict (or raises DemError)."""
    import h5py
    if not os.path.exists(path):
        raise DemError(f"Cannot open restart file {path}: No such file or directory")
    if not h5py.is_hdf5(path):
        raise DemError(f"Invalid restart file {path}: not a dem2d restart file "
                       "(not an HDF5 file)")
    try:
        fh = h5py.File(path, "r")
    except (OSError, ValueError) as exc:
        raise DemError(f"Invalid restart file {path}: damaged or truncated "
                       f"({_one_line(exc)})")
    try:
        with fh:
            a = fh.attrs
            if a.get("format") != FORMAT:
                raise DemError(f"Invalid restart file {path}: not a dem2d restart file")
            if int(a.get("version", -1)) != VERSION:
                raise DemError(f"Invalid restart file {path}: format version "
                               f"{a.get('version')} (this dem2d reads version {VERSION})")
            if int(a.get("complete", 0)) != 1:
                raise DemError(f"Invalid restart file {path}: incomplete (writer "
                               "stopped before the end)")
            head = {k: (v.item() if isinstance(v, np.generic) else v)
                    for k, v in a.items()}
            head["boxlo"] = np.array(a["boxlo"], float)
            head["boxhi"] = np.array(a["boxhi"], float)
            head["procgrid"] = [int(p) for p in a["procgrid"]]
            if "xsplit" in a:
                head["splits"] = [np.array(a["xsplit"], float),
                                  np.array(a["ysplit"], float)]
            for key in ("boundary", "groups", "pair_style", "pair_coeffs"):
                head[key] = json.loads(a[key])
            natoms = int(a["natoms"])
            head["rank_counts"] = _check_atoms(path, fh, head)
            g = fh["neighbor"]
            head["neighbor"] = {k: (v.item() if isinstance(v, np.generic) else v)
                                for k, v in g.attrs.items()}
            if "settings" in head["neighbor"]:
                head["neighbor"]["settings"] = json.loads(head["neighbor"]["settings"])
            head["fix_states"] = {fid: (ds.attrs["style"], loads_state(_text(ds[()])))
                                  for fid, ds in fh["fixes"].items()}
            head["pair_state"] = loads_state(_text(fh["pair_state"][()])) \
                if "pair_state" in fh else None
            head["extras"] = []
            for fid, g in (fh["extra"].items() if "extra" in fh else ()):
                keys = sorted(g)
                if "tag" not in keys or len({len(g[k]) for k in keys}) != 1:
                    raise DemError(f"Invalid restart file {path}: damaged (extra/{fid})")
                head["extras"].append((fid, _text(g.attrs["style"]),
                                       _text(g.attrs["kind"]), keys))
                if len(g["tag"]):
                    for k in keys:
                        g[k][len(g[k]) - 1]
            head["datasets"] = _dataset_names(fh)
            # the last row of every dataset must be readable (catches truncation)
            for name in head["datasets"]:
                if natoms:
                    fh[name][natoms - 1]
            return head
    except DemError:
        raise
    except Exception as exc:  # h5py raises many kinds for a damaged file
        raise DemError(f"Invalid restart file {path}: damaged or truncated "
                       f"({_one_line(exc)})")


def _check_atoms(path, fh, head):
    """Validate the per-rod datasets as strictly as a data file: every field
    present with its shape and kind, rows per rank summing to ``natoms``,
    unique positive IDs, types in 1..ntypes, lineflag 0 or 1, finite numbers,
    positive masses.  Returns the rows per rank."""
    def bad(why):
        return DemError(f"Invalid restart file {path}: {why}")

    natoms, ntypes = int(head["natoms"]), int(head["ntypes"])
    box = np.concatenate([head["boxlo"], head["boxhi"]])
    if natoms < 0 or ntypes < 1 or not np.isfinite(box).all() or \
            not (head["boxhi"] > head["boxlo"]).all() or \
            not (np.isfinite(float(head["dt"])) and float(head["dt"]) > 0):
        raise bad("invalid header (natoms, ntypes, box or timestep)")
    counts = fh.get("atoms/rank_counts")
    if counts is None or counts.dtype.kind not in "iu" or \
            counts.shape != (int(head["nprocs"]),):
        raise bad("missing or invalid dataset atoms/rank_counts")
    counts = counts[()].astype(np.int64)
    if (counts < 0).any() or counts.sum() != natoms:
        raise bad(f"rows per rank {counts.tolist()} do not sum to {natoms} atoms")
    for name in FIELDS_RESTART + ("f", "torque"):
        ds = fh.get(f"atoms/{name}")
        width = WIDTH.get(name, 1)
        shape = (natoms,) if width == 1 else (natoms, width)
        kinds = "iu" if name in INT_FIELDS else "f"
        if ds is None:
            raise bad(f"missing dataset atoms/{name}")
        if getattr(ds, "shape", None) != shape or ds.dtype.kind not in kinds:
            raise bad(f"dataset atoms/{name} has shape {getattr(ds, 'shape', None)} "
                      f"and type {getattr(ds, 'dtype', None)}, expected {shape} "
                      f"{'integers' if kinds == 'iu' else 'floats'}")
    for name in _dataset_names(fh):
        ds = fh[name]
        if name.startswith("neighbor/") and (len(ds) != natoms or ds.dtype.kind != "f"):
            raise bad(f"dataset {name} has shape {ds.shape}, expected {natoms} rows")
    tags = fh["atoms/tag"][()]
    if natoms and tags.min() < 1:
        raise bad(f"invalid atom ID {tags.min()}")
    if len(np.unique(tags)) != natoms:
        raise bad("duplicate atom IDs")
    chunk = _chunk_rows()
    for start in range(0, natoms, chunk):
        rows = slice(start, start + chunk)
        types = fh["atoms/type"][rows]
        if ((types < 1) | (types > ntypes)).any():
            k = int(np.flatnonzero((types < 1) | (types > ntypes))[0])
            raise bad(f"atom {tags[start + k]} has type {types[k]} "
                      f"(atom types = {ntypes})")
        if not np.isin(fh["atoms/lineflag"][rows], (0, 1)).all():
            raise bad("invalid lineflag (must be 0 or 1)")
        for name in FIELDS_RESTART + ("f", "torque"):
            if name not in INT_FIELDS and not np.isfinite(fh[f"atoms/{name}"][rows]).all():
                raise bad(f"non-finite value in atoms/{name}")
        if not (fh["atoms/rmass"][rows] > 0).all() or (fh["atoms/length"][rows] < 0).any():
            raise bad("invalid mass or length (mass must be > 0, length >= 0)")
    return counts


def _text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def _dataset_names(fh):
    names = []
    for group in ("atoms", "neighbor"):
        if group in fh:
            names += [f"{group}/{k}" for k in fh[group] if k != "rank_counts"]
    return names


@register("command", "read_restart")
def read_restart(sim, args):
    """The read_restart command: ``read_restart FILE [remap]``."""
    import h5py
    from . import units as _units
    from .commands import create_box
    if not args or len(args) > 2 or (len(args) == 2 and args[1] != "remap"):
        raise DemError("Illegal read_restart command: expected FILE [remap]")
    if sim.domain.box_exist:
        raise DemError("Cannot read_restart after simulation box is defined")
    path = args[0]
    head, err = None, None
    if sim.me == 0:
        try:
            head = _read_header(path)
        except DemError as exc:
            err = exc.message
    err = sim.world.bcast(err)
    if err:
        raise DemError(err)
    head = sim.world.bcast(head)
    sim.message(f"Reading restart file ...\n  restart file = {head['dem2d_version']}, "
                f"dem2d = {_version()}")
    # ---- global state
    _units.set_units(sim, head["units"])
    sim.dimension = int(head["dimension"])
    boundary = head["boundary"]
    sim.domain.set_boundary(["".join(b) for b in boundary])
    if int(head.get("triclinic", 0)):
        sim.domain.triclinic = True
        sim.domain.set_tilt(float(head.get("xy", 0.0)))
    create_box.setup_box(sim, head["ntypes"], head["boxlo"], head["boxhi"],
                         head["zlo"], head["zhi"])
    dom = sim.domain
    tilt = f"triclinic box with tilt ({dom.xy:g} 0 0)" if dom.triclinic \
        else "orthogonal box"
    sim.message(f"  {tilt} = ({dom.boxlo[0]:g} {dom.boxlo[1]:g} {dom.zlo:g}) "
                f"to ({dom.boxhi[0]:g} {dom.boxhi[1]:g} {dom.zhi:g})")
    update = sim.update
    update.dt = float(head["dt"])
    update.ntimestep = int(head["ntimestep"])
    update.atime = float(head["atime"])
    update.atimestep = int(head["atimestep"])
    if "nextsort" in head:
        sim.atom.nextsort = int(head["nextsort"])
        sim.atom.sortfreq = int(head["sortfreq"])
    sim.group.names = list(head["groups"])
    sim.force.newton_pair = bool(head["newton_pair"])
    sim.comm.ghost_velocity = bool(head["comm_vel"])
    sim.comm.cutghostuser = float(head["comm_cutoff"])
    exact = head["nprocs"] == sim.nprocs and head["procgrid"] == list(sim.comm.procgrid)
    if exact and head.get("splits") is not None:
        sim.comm.set_splits(head["splits"])     # the writer's balanced cuts
    # ---- per-rod state
    local, err = None, None
    try:
        with h5py.File(path, "r") as fh:
            local = _read_rows(sim, fh, head, exact)
    except DemError as exc:
        err = exc.message
    except Exception as exc:
        err = f"Invalid restart file {path}: damaged or truncated ({_one_line(exc)})"
    errs = [e for e in sim.world.allgather(err) if e]
    if errs:
        raise DemError(errs[0])
    atom = sim.atom
    cols, size = layout(FIELDS_RESTART)
    k = len(local["atoms/tag"])
    base = np.empty((k, size))
    for name in FIELDS_RESTART:
        base[:, cols[name]] = local[f"atoms/{name}"]
    first = atom.nlocal
    atom.avec.unpack_restart(base)
    atom.f[first:first + k] = local["atoms/f"]
    atom.torque[first:first + k] = local["atoms/torque"]
    atom.count_global()
    sim.message(f"  {atom.natoms} atoms")
    if atom.natoms != int(head["natoms"]):
        raise DemError(f"Restart file {path}: {int(head['natoms']) - atom.natoms} "
                       "rods are outside the box")
    # ---- pair style and coefficients
    style = head["pair_style"]
    if style:
        sim.force.set_pair_style(style)
        for coeff in head["pair_coeffs"]:
            sim.force.pair_coeff(coeff)
        if head["pair_state"] is not None:
            sim.force.pair.read_restart_state(head["pair_state"])
    sim.restart_pending = RestartPending(sim, head, local, exact)


def _version():
    from . import __version__
    return __version__


def _read_rows(sim, fh, head, exact):
    """This rank's rows, read in chunks: its own block (exact) or the rows whose
    centre lies in its subdomain."""
    natoms = int(head["natoms"])
    chunk = _chunk_rows()
    names = head["datasets"]
    parts = {name: [] for name in names}
    comm, dom = sim.comm, sim.domain
    if exact:
        offsets = np.concatenate([[0], np.cumsum(head["rank_counts"])])
        lo, hi = int(offsets[sim.me]), int(offsets[sim.me + 1])
    else:
        lo, hi = 0, natoms
    for start in range(lo, hi, chunk):
        stop = min(start + chunk, hi)
        if exact:
            for name in names:
                parts[name].append(fh[name][start:stop])
            continue
        x = fh["atoms/x"][start:stop]
        image = fh["atoms/image"][start:stop]
        dom.wrap_arrays(x, image)
        xs = x.copy()
        for d in range(2):
            if not dom.periodicity[d]:
                xs[:, d] = np.clip(xs[:, d], dom.boxlo[d],
                                   np.nextafter(dom.boxhi[d], -np.inf))
        xs = dom.owner_coords(xs)
        mine = np.all((xs >= comm.sublo) & (xs < comm.subhi), axis=1)
        if not mine.any():
            continue
        for name in names:
            if name == "atoms/x":
                parts[name].append(x[mine])
            elif name == "atoms/image":
                parts[name].append(image[mine])
            else:
                parts[name].append(fh[name][start:stop][mine])
    out = {name: _concat(parts[name], fh[name]) for name in names}
    # per-atom fix state: the records of the rods this rank now owns
    mine = out["atoms/tag"]
    out["extras"] = {}
    for fid, style, kind, keys in head["extras"]:
        g = fh["extra"][fid]
        total = len(g["tag"])
        got = {k: [] for k in keys}
        for start in range(0, total, chunk):
            tags = g["tag"][start:start + chunk]
            sel = np.isin(tags, mine)
            if sel.any():
                for k in keys:
                    got[k].append(tags[sel] if k == "tag" else
                                  g[k][start:start + chunk][sel])
        out["extras"][fid] = (style, kind, {k: _concat(got[k], g[k]) for k in keys})
    return out


def _concat(parts, ds):
    if parts:
        return np.concatenate(parts)
    return np.zeros((0,) + ds.shape[1:], ds.dtype)


class RestartPending:
    """What the first run after read_restart still has to give back (see module doc)."""

    def __init__(self, sim, head, local, exact):
        self.sim = sim
        self.head = head
        self.exact = exact
        self.keep_forces = True
        self.tag = local["atoms/tag"].astype(np.int64)
        self.f = local["atoms/f"]
        self.torque = local["atoms/torque"]
        self.xhold = local.get("neighbor/xhold")
        self.thetahold = local.get("neighbor/thetahold")
        self.extras = local["extras"]
        self.fix_states = head["fix_states"]

    # ---- fixes defined after read_restart
    def restore_fix(self, fix):
        entry = self.fix_states.get(fix.id)
        if entry is None:
            return
        style, state = entry
        if style == fix.style:
            fix.read_restart_state(state)

    def _apply_extras(self, warn):
        sim = self.sim
        atom = sim.atom
        used = set()
        for fix in atom.extra:
            entry = self.extras.get(fix.id)
            if entry is None or entry[0] != fix.style:
                continue
            style, kind, data = entry
            used.add(fix.id)
            if kind == "records":
                fix.unpack_restart(data)
                continue
            # one row per rod, for fixes without pack_restart(): owned rods in order
            pos = atom.map_tags(data["tag"])
            keep = np.flatnonzero(pos >= 0)
            keep = keep[np.argsort(pos[keep], kind="stable")]
            if np.array_equal(pos[keep], np.arange(atom.nlocal)):
                fix.unpack_exchange(0, data["rows"][keep])
        if warn:
            for fid in self.extras:
                if fid not in used:
                    sim.warning(f"Restart file has per-atom state of fix {fid} "
                                f"({self.extras[fid][0]}) but no such fix is defined")

    def geometry_changed(self):
        """change_box moved the box or the rods: the written neighbor lists and
        forces no longer apply (fix and pair state still do)."""
        self.exact = False
        self.keep_forces = False

    def before_setup(self):
        """Give per-rod fix state to the fixes that carry it (before migration)."""
        self._apply_extras(warn=True)

    def same_force_field(self):
        sim = self.sim
        style, coeffs = pair_signature(sim)
        return (style == self.head["pair_style"] and coeffs == self.head["pair_coeffs"]
                and sim.update.dt == float(self.head["dt"])
                and sim.update.ntimestep == int(self.head["ntimestep"]))

    def setup_neighbors(self):
        """Rebuild ghosts and lists exactly as the writer had them; False if not possible."""
        sim = self.sim
        atom, nb, comm = sim.atom, sim.neighbor, sim.comm
        n = atom.nlocal
        nbh = self.head["neighbor"]
        ok = (self.exact and self.xhold is not None and bool(nbh.get("valid"))
              and self.same_force_field()
              and nbh.get("settings") == nb.restart_settings()
              and n == len(self.tag) and np.array_equal(atom.tag[:n], self.tag)
              and np.array_equal(sim.domain.boxlo, self.head["boxlo"])
              and np.array_equal(sim.domain.boxhi, self.head["boxhi"])
              and sim.domain.xy == float(self.head.get("xy", 0.0)))
        if not sim.world.allreduce(int(ok), op=MPI.MIN):
            return False
        x_now = atom.x[:n].copy()
        atom.x[:n] = self.xhold
        comm.borders()
        nb.build()
        atom.x[:n] = x_now
        comm.forward_comm()
        nb.ago = int(nbh["ago"])
        nb.lastcall = int(nbh["lastcall"])
        if self.thetahold is not None:
            nb.thetahold = self.thetahold.copy()
        return True

    def finish(self):
        """End of the first setup: forces, torques and fix state as written."""
        sim = self.sim
        sim.restart_pending = None
        if not self.same_force_field():
            return
        atom = sim.atom
        pos = atom.map_tags(self.tag)
        keep = (pos >= 0) & self.keep_forces
        atom.f[pos[keep]] = self.f[keep]
        atom.torque[pos[keep]] = self.torque[keep]
        self._apply_extras(warn=False)
        for fix in sim.modify.fixes.values():
            self.restore_fix(fix)
        pair = sim.force.pair
        if pair is not None and self.head["pair_state"] is not None:
            pair.read_restart_state(self.head["pair_state"])
