"""Numba compilation management: cached kernels, compiled by one rank first.

Kernels are ``@njit(cache=True)``.  On the first run of a process, rank 0 runs a
tiny scene on its own (MPI_COMM_SELF) so that every kernel is compiled into the
on-disk cache exactly once; the other ranks wait, then load the cache.  A cold
cache is announced, since compiling takes a while.  Every kernel must be
reached by one of the warm-up scenes below (tests/test_jit.py checks it).

Numba invalidates a cached kernel when its own file changes, not when a helper
it inlines from another file does (``gran_contact``, ``tally``, the term
functions of ``line_gran``): after editing one of those in a source checkout,
clear ``dem2d/kernels/__pycache__``.
"""

import importlib
import os
import pkgutil
import tempfile

from numba.core.registry import CPUDispatcher

from . import kernels

_done = False

WARMUP = """
units lj
dimension 2
atom_style line
boundary p p p
read_data {data}
pair_style line/lj 2.5
pair_coeff * * 0.5 0.5 1.0 0.5 1.12
fix 1 all nve/line
thermo_style custom step pe press
thermo 1
run 1
"""

# point Lennard-Jones between centres on the same three rods
WARMUP_LJCUT = """
units lj
dimension 2
atom_style line
boundary p p p
read_data {data}
pair_style lj/cut 2.5
pair_coeff * * 1.0 1.0
fix 1 all nve/line
thermo_style custom step pe press
thermo 1
run 1
"""

# granular styles (history, walls, thermostats) on the same three rods
WARMUP_GRAN = """
units lj
dimension 2
atom_style line
boundary p p p
read_data {data}
pair_style line/gran/hooke/history 1000 NULL 1.0 NULL 0.5 1
pair_coeff * * 1.0 1.0
fix 1 all nve/line
fix 2 all wall/gran hooke/history 1000 NULL 1.0 NULL 0.5 1 yplane 0.6 NULL
fix 3 all gravity 1.0 vector 0 -1 0
fix 4 all viscous 0.1 angular 0.1
fix 5 all langevin 1.0 1.0 1.0 5 angmom 1.0 zero yes
compute cl all contact/local fn x
dump cl all local 1 {tmp}/contacts c_cl[1] c_cl[2]
timestep 0.001
thermo_style custom step pe press
thermo 1
run 2
"""

# rods created at random (create_lines), more poured in (fix pour)
WARMUP_POUR = """
units lj
dimension 2
atom_style line
boundary p f p
region box block 0 20 0 20 -0.5 0.5
create_box 1 box
region feed block 0 20 10 20 -0.5 0.5
region low block 0 20 0 8 -0.5 0.5
create_lines 2 type 1 length 1.0 thickness 1.0 density 1.0 region low seed 3
pair_style line/gran/hooke 1000 NULL 1.0 NULL 0.5 1
pair_coeff * * 1.0 1.0
timestep 0.001
fix 1 all nve/line
fix 2 all gravity 1.0 vector 0 -1 0
fix 3 all pour 4 1 7 region feed length one 1.0
run 2
"""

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
    return any(not os.path.exists(d._cache._cache_file._index_path)
               for d in dispatchers())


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
        from mpi4py import MPI
        from .simulation import Simulation
        with tempfile.TemporaryDirectory() as tmp:
            data = os.path.join(tmp, "data.warmup")
            with open(data, "w") as fh:
                fh.write(WARMUP_DATA)
            for script in (WARMUP, WARMUP_LJCUT, WARMUP_GRAN, WARMUP_POUR):
                inner = Simulation(world=MPI.COMM_SELF, screen=None, logname=None)
                for line in script.format(data=data, tmp=tmp).strip().splitlines():
                    inner.input.one(line)
                for fix in inner.atom.extra:      # per-rod state packing kernels
                    if hasattr(fix, "pack_restart"):
                        fix.pack_restart()
                pair = inner.force.pair           # kernels of the error path
                if hasattr(pair, "explain_nonfinite"):
                    pair.explain_nonfinite()
                inner.close()
    sim.world.Barrier()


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
