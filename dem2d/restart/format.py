"""The restart file format: constants, the per-rod columns, JSON of fix and
RNG states (the layout is described in ``dem2d/restart/__init__.py``)."""

import json

import numpy as np

from ..atom_vec_line import FIELDS_RESTART, layout

FORMAT = "dem2d restart"
VERSION = 1
CHUNK_ROWS = 1 << 19    # rows per message and per read
PAUSE = 0.0             # seconds between chunks: tests slow the writer down to kill it
INT_FIELDS = {"tag": np.int64, "type": np.int32, "mask": np.int32,
              "image": np.int32, "molecule": np.int64, "lineflag": np.int8}
TAG_TOKEN, TAG_ROWS = 7301, 7302


def chunk_rows():
    """CHUNK_ROWS, read when used (tests/slow_restart.py shrinks it)."""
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

def _json_attr(value):
    return json.dumps(value)

def pair_signature(sim):
    force = sim.force
    style = None
    if force.pair is not None:
        style = [force.pair_style] + list(force.pair_args)
    return style, [list(c) for c in force.pair_coeffs]

def one_line(exc):
    return " ".join(str(exc).split())

def text_of(value):
    return value.decode() if isinstance(value, bytes) else str(value)
