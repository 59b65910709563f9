"""Writing restart files: ``write_restart``, ``restart N file`` (collective;
rank 0 does the I/O into a temporary file renamed over the target)."""

import json
import os
import time

import numpy as np
from mpi4py import MPI

from ..args import integer
from ..errors import DemError
from .. import files
from ..files import real_target, remove_quietly, space_error, temporary_name
from ..registry import register
from . import format as fmt
from .format import (FORMAT, TAG_ROWS, TAG_TOKEN, VERSION, Schema, dumps_state, one_line,
                     pair_signature)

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

def _header(sim, fh, counts, neighbor_state, rotation):
    dom, update, comm, nb = sim.domain, sim.update, sim.comm, sim.neighbor
    force = sim.force
    from .. import __version__
    a = fh.attrs
    a["format"] = FORMAT
    a["version"] = VERSION
    a["dem2d_version"] = __version__
    a["units"] = sim.units
    a["dimension"] = sim.dimension
    for key, value in dom.restart_attrs().items():
        a[key] = value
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
    a["groups"] = json.dumps(sim.group.names)
    a["newton_pair"] = int(force.newton_pair)
    a["comm_vel"] = int(comm.ghost_velocity)
    a["comm_cutoff"] = comm.cutghostuser
    style, coeffs = pair_signature(sim)
    a["pair_style"] = json.dumps(style)
    a["pair_coeffs"] = json.dumps(coeffs)
    fh.create_dataset("atoms/rank_counts", data=np.array(counts, np.int64))
    g = fh.require_group("neighbor")
    g.attrs["valid"] = int(neighbor_state)
    g.attrs["rotation"] = int(rotation)
    if neighbor_state:
        g.attrs["ago"] = nb.ago
        g.attrs["lastcall"] = nb.lastcall
        g.attrs["settings"] = json.dumps(nb.restart_settings())
    fixes = fh.require_group("fixes")
    for fid, fix in sim.modify.fixes.items():
        state = fix.write_restart_state()
        if state is not None:
            ds = fixes.create_dataset(fid, data=dumps_state(state))
            ds.attrs["style"] = fix.style
    state = None if force.pair is None else force.pair.write_restart_state()
    if state is not None:
        fh.create_dataset("pair_state", data=dumps_state(state))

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
    chunk = fmt.chunk_rows()
    pause = fmt.PAUSE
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
            err = f"Cannot write restart file {path}: {one_line(exc)}"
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
        raise DemError(f"Cannot write restart file {path}: {one_line(exc)}",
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
            files.check_signal()


def _space_check(path, tables):
    """An error message when the folder cannot hold the file."""
    need = 1 << 20
    for table in tables:
        rows = int(sum(table.counts))
        for _, dt, trail in table.specs:
            need += rows * np.dtype(dt).itemsize * int(np.prod(trail, dtype=np.int64))
    return space_error(path, "restart", need)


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
