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
from scenes import ROOT, dem2d_cmd, jittered_rods, run_dem2d, write_scene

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
        # one rank first (a process of its own, with the empty cache): its
        # warm-up must also compile the kernels only several ranks call (else
        # every later run would compile again until a run on several ranks,
        # whose ranks would all compile them at once)
        (tmp_path / "in.dem2d").write_text(SCRIPT)
        first = subprocess.run(dem2d_cmd(1) + ["in.dem2d", "-log", "none"], cwd=tmp_path,
                               capture_output=True, text=True, timeout=900, check=True,
                               env=dict(env, PYTHONPATH=ROOT))
        missing = _kernels_where("not os.path.exists(d._cache._cache_file._index_path)",
                                 env)
        second = run_dem2d(SCRIPT, str(tmp_path), nprocs=2)
    finally:
        del os.environ["NUMBA_CACHE_DIR"]
    assert first.stdout.count("Compiling Numba kernels") == 1, first.stdout
    assert missing == "[]", "kernels not compiled by the warm-up: " + missing
    assert "Compiling Numba kernels" not in second.stdout
    # and every kernel the warm-up reaches loads from that cache in a new
    # process (a kernel whose cache entry never matches, e.g. a closure over
    # another dispatcher, would be compiled again inside every run's first step)
    again = _kernels_where("d.stats.cache_misses", env, first="jit.run_warmups()")
    assert again == "[]", "kernels compiled again despite a warm cache: " + again


def _kernels_where(condition, env, first=""):
    """In a new process (after ``first``): the kernels for which
    ``condition`` (about dispatcher ``d``) holds, as printed by Python."""
    code = ("import os\nfrom dem2d import jit, styles\n" + first + "\n"
            "print([d.py_func.__module__ + '.' + d.__qualname__ for d in jit.dispatchers()"
            f" if {condition}])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=dict(env, PYTHONPATH=ROOT), check=True).stdout
    return out.strip().splitlines()[-1]


HELPER = """from numba import njit


@njit(inline="always")
def value():
    return {value}
"""
KERNEL = """from numba import njit

from .helper import value


@njit(cache=True)
def kernel():
    return value()
"""


def test_editing_an_inlined_helper_recompiles_its_callers(tmp_path):
    """The kernels' cache is keyed on the source of the whole kernels package
    (dem2d/kernels/__init__.py): a kernel that inlines a helper from another file
    is recompiled when only the helper changes (Numba alone would load the old
    machine code, keyed on the kernel's own file).  Checked on a copy of the
    package's cache set-up with a two-file kernel package."""
    pkg = tmp_path / "kern"
    pkg.mkdir()
    (pkg / "__init__.py").write_text(open(os.path.join(ROOT, "dem2d", "kernels",
                                                       "__init__.py")).read())
    (pkg / "kernel.py").write_text(KERNEL)
    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    env.pop("NUMBA_CACHE_DIR", None)
    code = ("from kern.kernel import kernel\n"
            "print(kernel(), sum(kernel.stats.cache_hits.values()))")

    def run(value):
        (pkg / "helper.py").write_text(HELPER.format(value=value))
        return subprocess.run([sys.executable, "-c", code], capture_output=True,
                              text=True, env=env, check=True).stdout.split()

    assert run(1) == ["1", "0"]      # compiled, then cached
    assert run(1) == ["1", "1"]      # loaded from the cache
    assert run(2) == ["2", "0"]      # only the helper edited: recompiled


LOOP_LOADS = """import os
from mpi4py import MPI
from dem2d import jit, styles
from dem2d.integrate import Verlet
from dem2d.simulation import Simulation
loaded = []
run = Verlet.run
def counted(self, nsteps):
    if self.sim is not sim:          # a warm-up scene's run (a cold cache)
        return run(self, nsteps)
    before = {{d: len(d.overloads) for d in jit.dispatchers()}}
    run(self, nsteps)
    loaded.extend(d.py_func.__module__ + '.' + d.__qualname__ for d, k in before.items()
                  if len(d.overloads) > k)
Verlet.run = counted
sim = Simulation(world=MPI.COMM_SELF, screen=None, logname=None)
os.chdir({folder!r})
sim.input.file("in.dem2d")
print(loaded)
"""


def test_a_run_loads_no_kernel_inside_its_loop(tmp_path):
    """Run setup loads every kernel the steps call (Verlet.preload): the
    fixes' integrators, the rebuild test, forward comm and line/lj's
    sub-particle pair list, which the steps use and the setup's energy
    tally does not.  A kernel first loaded inside the loop (a few ms each)
    would be charged to the loop time and the steps/s of a short run."""
    write_scene(str(tmp_path / "data.rods"), jittered_rods(4, 6, 5.0, 0.4, seed=1),
                temperature=1.0, seed=2)
    (tmp_path / "in.dem2d").write_text(SCRIPT.replace("run 5", "thermo 50\nrun 30"))
    code = LOOP_LOADS.format(folder=str(tmp_path))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=ROOT), check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"
