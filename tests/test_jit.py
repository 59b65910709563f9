"""A cold Numba cache is filled once, by rank 0's warm-up, for every kernel.

If a kernel were missing from the warm-up scenes (dem2d/jit.py), the cache
would stay cold: every run would announce compiling and repeat the warm-up,
and under MPI every rank would compile that kernel into the same cache at once.
"""

import os
import subprocess
import sys

import pytest

from lammps_ref import mpirun_path
from scenes import ROOT, jittered_rods, run_dem2d, write_scene

SCRIPT = """units lj
dimension 2
atom_style line
boundary p p p
read_data data.rods
pair_style line/lj 7.5
pair_coeff * * 1.0 1.0 1.0 1.0 2.5
fix 1 all nve/line
run 5
"""


@pytest.mark.skipif(mpirun_path() is None, reason="no mpirun")
def test_cold_cache_is_filled_once_for_all_kernels(tmp_path):
    cache = tmp_path / "numba-cache"
    write_scene(str(tmp_path / "data.rods"), jittered_rods(4, 6, 5.0, 0.4, seed=1),
                temperature=1.0, seed=2)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    os.environ["NUMBA_CACHE_DIR"] = str(cache)
    try:
        first = run_dem2d(SCRIPT, str(tmp_path), nprocs=2, timeout=900)
        second = run_dem2d(SCRIPT, str(tmp_path), nprocs=2)
    finally:
        del os.environ["NUMBA_CACHE_DIR"]
    assert first.stdout.count("Compiling Numba kernels") == 1, first.stdout
    assert "Compiling Numba kernels" not in second.stdout
    check = subprocess.run(
        [sys.executable, "-c",
         "import os\nfrom dem2d import jit\n"
         "print([d.py_func.__module__ + '.' + d.__qualname__ for d in jit.dispatchers()"
         " if not os.path.exists(d._cache._cache_file._index_path)])"],
        capture_output=True, text=True, env=dict(env, PYTHONPATH=ROOT), check=True)
    assert check.stdout.strip() == "[]", "kernels not compiled by the warm-up: " + check.stdout
