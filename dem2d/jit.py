"""Numba compilation management: cached kernels, compiled by one rank first.

Kernels are ``@njit(cache=True)``.  On the first run of a process, rank 0 runs a
tiny scene on its own (MPI_COMM_SELF) so that every kernel is compiled into the
on-disk cache exactly once; the other ranks wait, then load the cache.  A cold
cache is announced, since compiling takes a while.  Every kernel must be
reached by one of the warm-up scenes below (tests/test_jit.py checks it).

The cache is keyed on the source of the whole kernels package
(dem2d/kernels/__init__.py), so editing a helper that other kernels inline
recompiles them; nothing needs clearing by hand.  Each style module registers
the warm-up scene that reaches its kernels (``register_warmup``).
"""

import importlib
import os
import pkgutil
import tempfile

from numba import typeof
from numba.core.registry import CPUDispatcher

from . import kernels

_done = False

WARMUPS = []        # scripts registered by the style modules (register_warmup)
WARMUP_CALLS = []   # and calls, for kernels no one-rank scene reaches

HEAD = "units lj\ndimension 2\natom_style line\nboundary p p p\nread_data {data}\n"
PAIRS = {"lj": "pair_style line/lj 2.5\npair_coeff * * 0.5 0.5 1.0 0.5 1.12\n",
         "gran": "pair_style line/gran/hooke/history 1000 NULL 1.0 NULL 0.5 1\n"
                 "pair_coeff * * 1.0 1.0\n"}
RUN = "fix 1 all nve/line\ntimestep 0.001\nthermo_style custom step pe press\nthermo 1\nrun 2\n"


def register_warmup(lines: str = "", pair: str = "gran", script: str | None = None) -> None:
    """A style's warm-up scene, run on its own rank-0 Simulation to reach the
    style's kernels: ``lines`` (the style's commands) on the three rods of
    WARMUP_DATA (two rod lengths, so line/lj compiles its general kernel) with
    the ``pair`` style "lj" or "gran", then two steps; or a whole ``script``
    (``{data}``: that data file, ``{tmp}``: a scratch folder)."""
    WARMUPS.append(script if script is not None else HEAD + PAIRS[pair] + lines + RUN)


def register_warmup_call(call) -> None:
    """A function the warm-up runs after the scenes, for kernels that only
    runs on several ranks call (the warm-up runs on rank 0 alone)."""
    WARMUP_CALLS.append(call)


# two rod lengths, so that line/lj compiles its general kernel (a scene whose
# rods all have one sub-particle count gets a specialisation on first use)
WARMUP_DATA = """dem2d warm-up scene

3 atoms
3 lines
1 atom types

0 6 xlo xhi
0 6 ylo yhi
-0.5 0.5 zlo zhi

Atoms # line

1 1 1 1 1.0 1.0 1.0 0
2 2 1 1 1.0 1.0 1.6 0
3 3 1 1 1.0 4.0 4.0 0

Lines

1 0.5 1.0 1.5 1.0
2 0.5 1.6 1.5 1.6
3 4.0 3.7 4.0 4.3
"""


def dispatchers():
    for info in pkgutil.iter_modules(kernels.__path__):
        module = importlib.import_module(f"{kernels.__name__}.{info.name}")
        for obj in vars(module).values():
            # inline functions are compiled into their callers, never cached
            if isinstance(obj, CPUDispatcher) and \
                    obj.targetoptions.get("inline") != "always":
                yield obj


def cache_is_cold():
    """Some kernel has no cache entry for the current kernels source."""
    return any(not d._cache._cache_file._load_index() for d in dispatchers())


def compile_kernels(sim):
    """Make sure all kernels are compiled and cached before ranks use them."""
    global _done
    if _done:
        return
    _done = True
    cold = sim.world.bcast(cache_is_cold() if sim.me == 0 else None)
    if not cold:
        return
    sim.message("Compiling Numba kernels (first run only; cached for later runs) ...")
    if sim.me == 0:
        run_warmups()
    sim.world.Barrier()


def run_warmups():
    """Run every registered warm-up scene on a Simulation of this rank alone."""
    from mpi4py import MPI

    from .simulation import Simulation
    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "data.warmup")
        with open(data, "w") as fh:
            fh.write(WARMUP_DATA)
        for script in WARMUPS:
            inner = Simulation(world=MPI.COMM_SELF, screen=None, logname=None)
            for line in script.format(data=data, tmp=tmp).strip().splitlines():
                inner.input.one(line)
            for fix in inner.atom.extra:      # per-rod state packing kernels
                fix.pack_restart()
            inner.force.pair.explain_nonfinite(inner.world)   # the error path
            inner.close()
    for call in WARMUP_CALLS:
        call()


def compile_first(sim, kernel, call):
    """Run ``call()`` (a first call of ``kernel`` that compiles or loads it) on
    rank 0, then on the other ranks: a kernel made for one scene (a
    specialisation) is compiled into the cache once, never by all ranks at once."""
    if sim.me == 0:
        call()
        if kernel.stats.cache_misses:
            sim.message("  compiled a kernel specialised for this scene (cached for "
                        "later runs)")
    sim.world.Barrier()
    if sim.me != 0:
        call()


def preload(kernel, args):
    """Load ``kernel`` from the cache for the types of ``args`` without
    running it, so that a kernel a run's steps call first (not its setup)
    is loaded before the loop's clock starts, as LAMMPS has everything
    ready by then (a few ms each)."""
    kernel.compile(tuple(typeof(a) for a in args))
