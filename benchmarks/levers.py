#!/usr/bin/env python3
"""Before and after of each speed lever of pair line/lj, on the issue 6 scene.

The scene of ``headtohead_linelj.py`` (4000 rods, length 5, cut 7.5, sub-cutoff
2.5) is run in this process for 1000 steps (half the timed run; its jittered
start lattice is not typical of it); then the pair computation alone is
timed (CPU time per call, best of ``--reps`` blocks of 50 calls) with the levers
switched on one after the other:

1. LAMMPS's work: every rod pair within the centre cutoff, every sub-particle
   pair of each, the general kernel;
2. + the neighbor list keeps only pairs whose segments come within the
   sub-cutoff plus the skin;
3. + the kernel specialised for one sub-particle count per rod;
4. + IEEE division: rows 1-3 run the same kernels compiled with Numba's
   Python error model (a zero check before every division, as Python's
   ``1.0 / x``), this row and the next as dem2d runs them;
5. + listed pairs whose segments were beyond the sub-cutoff at the build by
   more than the rods can have moved are skipped, timed at a drift of half
   the skin (the middle of a typical list lifetime; 0 right after a build,
   up to the skin before the next);
6. energy and virial tallied (as on output steps only).

Each row gives the forces' largest difference to row 1 (the same sum in another
order).  The run-level levers (spatial sort, one rank without MPI) are in the
head-to-head numbers.

    python benchmarks/levers.py [--quick] [--reps R]
"""

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
from common import fmt, ratio  # noqa: E402

import numpy as np  # noqa: E402
from scenes import jittered_rods, write_scene  # noqa: E402

NAME = "levers"


def extra_args(ap):
    ap.add_argument("--reps", type=int, default=5, help="blocks of 50 calls, best kept")


def setup(work, nx, ny, steps):
    from mpi4py import MPI
    from dem2d import styles  # noqa: F401
    from dem2d.simulation import Simulation
    data = os.path.join(work, "data.rods")
    write_scene(data, jittered_rods(nx, ny, 5.0, 0.5), temperature=0.5)
    sim = Simulation(world=MPI.COMM_SELF, screen=None, logname=None)
    for line in common.lj_script(data, steps).splitlines():
        if line.strip():
            sim.input.one(line)
    return sim


def timed(sim, kernel, eflag, reps, drift, calls=50):
    pair, atom = sim.force.pair, sim.atom
    best = None
    for _ in range(reps):
        t = time.process_time()
        for _ in range(calls):
            atom.f[:] = 0.0
            atom.torque[:] = 0.0
            pair._call(kernel, atom.nlocal, atom.nall, eflag, drift=drift)
        dt = (time.process_time() - t) / calls
        best = dt if best is None else min(best, dt)
    return best, atom.f[:atom.nlocal].copy()


def main():
    args = common.parse_args(__doc__.split("\n")[0], extra_args)
    nx, ny = (20, 32) if args.quick else (50, 80)
    reps = 1 if args.quick else args.reps
    rep = common.Report(NAME, "Speed levers of pair line/lj, before and after", args,
                        "python benchmarks/levers.py")
    from numba import njit
    from dem2d.kernels import line_lj
    with common.Workdir(args.keep) as work:
        sim = setup(work.path, nx, ny, 100 if args.quick else 1000)
        nb = sim.neighbor
        pruned = nb.cutsegsq.copy()
        special = sim.force.pair.kernel
        flags = special.targetoptions["fastmath"]

        def checked(kernel):
            return njit(error_model="python", fastmath=flags)(kernel.py_func)

        inf, half_skin = float("inf"), 0.5 * nb.skin
        rows, ref, first = [], None, None
        steps = [("1. LAMMPS's work (all pairs in the centre cutoff, general kernel)",
                  False, checked(line_lj.compute), False, inf),
                 ("2. + neighbor list pruned by segment distance", True,
                  checked(line_lj.compute), False, inf),
                 ("3. + kernel for one sub-particle count", True, checked(special), False,
                  inf),
                 ("4. + IEEE division (no zero check per term)", True, special, False, inf),
                 ("5. + skip pairs still beyond the sub-cutoff (drift = skin/2)", True,
                  special, False, half_skin),
                 ("6. (5. with energy and virial tallied)", True, special, True, half_skin)]
        for label, prune, kernel, eflag, drift in steps:
            nb.cutsegsq[:] = pruned if prune else 0.0
            nb.build()
            t, f = timed(sim, kernel, eflag, reps, drift)
            if ref is None:
                ref, first = f, t
            rows.append([label, t, nb.nneigh, float(np.abs(f - ref).max() / np.abs(ref).max())])
            print(f"[{label}: {t * 1e3:.3g} ms per call]", flush=True)
        table = []
        for k, (label, t, pairs, diff) in enumerate(rows):
            table.append([label, fmt(t * 1e3), pairs,
                          ratio(rows[k - 1][1], t) if k else "", ratio(first, t),
                          fmt(diff, 2)])
        rep.add(f"Scene: {nx * ny} rods (`jittered_rods({nx}, {ny}, 5.0, 0.5)`, T = 0.5), "
                "`pair_style line/lj 7.5`, `pair_coeff * * 1.0 1.0 1.0 1.0 2.5`, skin "
                "0.5, one rank, after the first half of the head-to-head run; CPU time "
                "of the pair computation per call.  Rows 1-3 are compiled with a zero "
                "check before every division (Numba's Python error model).")
        rep.add()
        rep.table(["lever", "ms per call", "pairs in the list", "speed-up vs previous row",
                   "speed-up vs row 1", "max |f - f_1| / max |f_1|"], table)
        sim.close()
    rep.save()


if __name__ == "__main__":
    main()
