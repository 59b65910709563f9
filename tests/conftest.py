"""Test tiers (markers registered in pyproject.toml).

``mpi``: the test starts dem2d under mpirun (an ``nprocs`` parameter > 1, or
mpirun/nprocs=N in the test's own source); ``lammps``: it runs LAMMPS's ``lmp``
as the reference (in its source or a helper of its module it calls);
``slow``: one of the two, or it measured more than a few seconds (SLOW).  The
fast tier is ``pytest -m "not slow"``; CI runs everything.  So a new test is
tiered by what it calls, without a list to keep, except SLOW.
"""

import inspect
import os
import re
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

MPI_CALLS = re.compile(r"mpirun|nprocs\s*=\s*[2-9]|NPROCS")
LAMMPS_CALLS = re.compile(r"\brun_lmp\b|\blmp_path\b|\bhave_lmp\b|lammps_ref\.run|run_lammps")

# in-process tests measured above ~5 s each on the 2-core machine
SLOW = {
    "test_contact_local.py": {"test_static_pile_and_force_chain_file"},
    "test_granular_energy.py": None,          # None: every test of the file
    "test_granular_collisions.py": None,
    "test_granular_walls.py": None,
    "test_stability_faults.py": None,
    "test_fuzz.py": None,
    "test_rodgen.py": None,
    "test_restart.py": None,
    "test_dump_kill.py": None,
}


CALL = re.compile(r"\b([A-Za-z_]\w*)\(")


def _source(item, depth=3):
    """The test's source and that of the module's helpers it calls (a few levels)."""
    seen, todo, parts = set(), [(item.function, 0)], []
    while todo:
        fn, level = todo.pop()
        try:
            text = inspect.getsource(fn)
        except (OSError, TypeError):
            continue
        parts.append(text)
        if level == depth:
            continue
        for name in CALL.findall(text):
            obj = getattr(item.module, name, None)
            if name not in seen and inspect.isfunction(obj) and \
                    obj.__module__ == item.module.__name__:
                seen.add(name)
                todo.append((obj, level + 1))
    return "\n".join(parts)


def _params(item):
    spec = getattr(item, "callspec", None)
    return spec.params if spec is not None else {}


def pytest_collection_modifyitems(config, items):
    for item in items:
        params = _params(item)
        nprocs = params.get("nprocs")
        own = _source(item, depth=0)    # helpers often run one rank or several
        mpi = nprocs > 1 if isinstance(nprocs, int) else bool(MPI_CALLS.search(own))
        lammps = bool(LAMMPS_CALLS.search(_source(item)))
        fname = os.path.basename(str(item.fspath))
        names = SLOW.get(fname, ())
        slow = mpi or lammps or fname in SLOW and (names is None or item.originalname in names)
        for flag, mark in ((mpi, pytest.mark.mpi), (lammps, pytest.mark.lammps),
                           (slow, pytest.mark.slow)):
            if flag:
                item.add_marker(mark)
