"""``read_restart``: the header, the checks, each rank's rows."""

import json
import os

import numpy as np

from ..atom_vec_line import FIELDS_RESTART, WIDTH, layout
from ..errors import DemError
from ..registry import register
from . import format as fmt
from .format import FORMAT, INT_FIELDS, VERSION, loads_state, one_line, text_of
from .handshake import RestartPending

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
                       f"({one_line(exc)})")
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
            head["fix_states"] = {fid: (ds.attrs["style"], loads_state(text_of(ds[()])))
                                  for fid, ds in fh["fixes"].items()}
            head["pair_state"] = loads_state(text_of(fh["pair_state"][()])) \
                if "pair_state" in fh else None
            head["extras"] = []
            for fid, g in (fh["extra"].items() if "extra" in fh else ()):
                keys = sorted(g)
                if "tag" not in keys or len({len(g[k]) for k in keys}) != 1:
                    raise DemError(f"Invalid restart file {path}: damaged (extra/{fid})")
                head["extras"].append((fid, text_of(g.attrs["style"]),
                                       text_of(g.attrs["kind"]), keys))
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
                       f"({one_line(exc)})")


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
    chunk = fmt.chunk_rows()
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
    from .. import units as _units
    from ..commands import create_box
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
    sim.domain.read_restart_attrs(head)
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
        err = f"Invalid restart file {path}: damaged or truncated ({one_line(exc)})"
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
    from .. import __version__
    return __version__


def _read_rows(sim, fh, head, exact):
    """This rank's rows, read in chunks: its own block (exact) or the rows whose
    centre lies in its subdomain."""
    natoms = int(head["natoms"])
    chunk = fmt.chunk_rows()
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
