"""Helpers to run the reference LAMMPS binary and read what it writes.

Used by tests and benchmarks that compare dem2d with LAMMPS:

* ``have_lmp()`` / ``lmp_path()``: the ``lmp`` executable next to
  ``sys.executable`` (the venv's, from the PyPI ``lammps`` package) or on PATH;
* ``run_lmp(script, workdir, nprocs=1, var=None)``: write ``in.x`` in workdir
  and run ``lmp -in in.x -log log.lammps`` there (under ``mpirun -np N`` when
  nprocs > 1); raises ``RuntimeError`` with the tail of stdout/stderr on failure;
* ``read_dump(path)``: frames of a ``dump custom`` text file,
  ``{step: {"box": ..., "columns": [...], "data": ndarray sorted by id}}``;
* ``read_thermo(logpath)``: thermo blocks of a log file, one dict of numpy
  columns per run (``Step`` header line up to ``Loop time``).
"""

import os
import shutil
import subprocess
import sys

import numpy as np


def lmp_path():
    """Path of the LAMMPS executable, or None."""
    here = os.path.join(os.path.dirname(sys.executable), "lmp")
    if os.path.isfile(here) and os.access(here, os.X_OK):
        return here
    return shutil.which("lmp")


def have_lmp():
    return lmp_path() is not None


def mpirun_path():
    here = os.path.join(os.path.dirname(sys.executable), "mpirun")
    if os.path.isfile(here) and os.access(here, os.X_OK):
        return here
    return shutil.which("mpirun") or shutil.which("mpiexec")


def _tail(text, n=40):
    lines = (text or "").splitlines()
    return "\n".join(lines[-n:])


def run_lmp(script_text, workdir, nprocs=1, var=None, timeout=None,
            input_name="in.x", log_name="log.lammps"):
    """Run a LAMMPS input script in ``workdir``; returns the CompletedProcess.

    ``var`` is a dict of index-style variables passed as ``-var name value``
    (a value may be a list/tuple for several words).
    """
    exe = lmp_path()
    if exe is None:
        raise RuntimeError("LAMMPS executable 'lmp' not found")
    os.makedirs(workdir, exist_ok=True)
    with open(os.path.join(workdir, input_name), "w") as fh:
        fh.write(script_text)
    cmd = [exe, "-in", input_name, "-log", log_name, "-nocite"]
    for name, value in (var or {}).items():
        words = [str(v) for v in value] if isinstance(value, (list, tuple)) else [str(value)]
        cmd += ["-var", str(name)] + words
    if nprocs > 1:
        mpi = mpirun_path()
        if mpi is None:
            raise RuntimeError("mpirun not found for a parallel LAMMPS run")
        cmd = [mpi, "-np", str(int(nprocs))] + cmd
    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", "1")
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True,
                          timeout=timeout, env=env)
    if proc.returncode != 0:
        raise RuntimeError(
            f"LAMMPS failed (exit {proc.returncode}): {' '.join(cmd)}\n"
            f"--- stdout tail ---\n{_tail(proc.stdout)}\n"
            f"--- stderr tail ---\n{_tail(proc.stderr)}")
    return proc


def read_dump(path):
    """Read a LAMMPS ``dump custom`` text file with one or more frames.

    Returns ``{step: {"box": {"bounds": (3, 2 or 3) array, "flags": [...]},
    "natoms": N, "columns": [names], "data": (N, ncol) float array sorted by
    the ``id`` column when present}}``.
    """
    frames = {}
    with open(path) as fh:
        lines = fh.read().splitlines()
    i = 0
    nl = len(lines)
    while i < nl:
        line = lines[i]
        if not line.startswith("ITEM: TIMESTEP"):
            i += 1
            continue
        step = int(lines[i + 1].split()[0])
        i += 2
        natoms = None
        box = None
        columns = None
        data = None
        while i < nl and not lines[i].startswith("ITEM: TIMESTEP"):
            item = lines[i]
            if item.startswith("ITEM: NUMBER OF ATOMS"):
                natoms = int(lines[i + 1])
                i += 2
            elif item.startswith("ITEM: BOX BOUNDS"):
                flags = item.split()[3:]
                bounds = np.array([[float(v) for v in lines[i + 1 + k].split()]
                                   for k in range(3)])
                box = {"bounds": bounds, "flags": flags}
                i += 4
            elif item.startswith("ITEM: ATOMS"):
                columns = item.split()[2:]
                count = natoms if natoms is not None else 0
                rows = lines[i + 1:i + 1 + count]
                if count:
                    data = np.array([[float(v) for v in r.split()] for r in rows])
                else:
                    data = np.zeros((0, len(columns)))
                i += 1 + count
            else:
                i += 1
        if columns is not None and "id" in columns and len(data):
            data = data[np.argsort(data[:, columns.index("id")], kind="stable")]
        frames[step] = {"box": box, "natoms": natoms, "columns": columns, "data": data}
    return frames


def dump_column(frame, name):
    """One column of a ``read_dump`` frame by name."""
    return frame["data"][:, frame["columns"].index(name)]


def _number(word):
    try:
        return int(word)
    except ValueError:
        return float(word)


def read_thermo(logpath):
    """Thermo blocks of a LAMMPS log file: a list (one per run) of dicts
    ``{column name: numpy array}``.  A block starts at a line whose first word
    is ``Step`` and ends at the ``Loop time`` line; lines inside it that are not
    all-numeric with the header's column count (warnings etc.) are skipped."""
    blocks = []
    header = None
    rows = []
    with open(logpath) as fh:
        for line in fh:
            words = line.split()
            if header is None:
                if words and words[0] == "Step":
                    header = words
                    rows = []
                continue
            if line.startswith("Loop time"):
                blocks.append(_columns(header, rows))
                header = None
                continue
            if len(words) != len(header):
                continue
            try:
                rows.append([_number(w) for w in words])
            except ValueError:
                continue
    if header is not None:          # run ended without "Loop time" (crash)
        blocks.append(_columns(header, rows))
    return blocks


def _columns(header, rows):
    out = {}
    for k, name in enumerate(header):
        vals = [r[k] for r in rows]
        if vals and all(isinstance(v, int) for v in vals):
            out[name] = np.array(vals, dtype=np.int64)
        else:
            out[name] = np.array(vals, dtype=float)
    return out
