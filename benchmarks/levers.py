#!/usr/bin/env python3
"""Before and after of each speed lever of pair line/lj, on the issue 6 scene.

The scene of ``headtohead_linelj.py`` (4000 rods, length 5, cut 7.5, sub-cutoff
2.5) is set up in this process (``run 0``); then the pair computation alone is
timed (CPU time per call, best of ``--reps`` blocks of 50 calls) with the levers
switched on one after the other:

1. LAMMPS's work: every rod pair within the centre cutoff, every sub-particle
   pair of each, the general kernel;
2. + the neighbor list keeps only pairs whose segments come within the
   sub-cutoff plus the skin;
3. + the kernel specialised for one sub-particle count per rod;
4. energy and virial tallied (as on every step without the output-only tally).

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


def setup(work, nx, ny):
    from mpi4py import MPI
    from dem2d import styles  # noqa: F401
    from dem2d.simulation import Simulation
    data = os.path.join(work, "data.rods")
    write_scene(data, jittered_rods(nx, ny, 5.0, 0.5), temperature=0.5)
    sim = Simulation(world=MPI.COMM_SELF, screen=None, logname=None)
    for line in common.lj_script(data, 0).splitlines():
        if line.strip():
            sim.input.one(line)
    return sim


def timed(sim, kernel, eflag, reps, calls=50):
    pair, atom = sim.force.pair, sim.atom
    best = None
    for _ in range(reps):
        t = time.process_time()
        for _ in range(calls):
            atom.f[:] = 0.0
            atom.torque[:] = 0.0
            pair._call(kernel, atom.nlocal, atom.nall, eflag)
        dt = (time.process_time() - t) / calls
        best = dt if best is None else min(best, dt)
    return best, atom.f[:atom.nlocal].copy()


def main():
    args = common.parse_args(__doc__.split("\n")[0], extra_args)
    nx, ny = (20, 32) if args.quick else (50, 80)
    reps = 1 if args.quick else args.reps
    rep = common.Report(NAME, "Speed levers of pair line/lj, before and after", args,
                        "python benchmarks/levers.py")
    from dem2d.kernels import line_lj
    with common.Workdir(args.keep) as work:
        sim = setup(work.path, nx, ny)
        nb = sim.neighbor
        pruned = nb.cutsegsq.copy()
        special = sim.force.pair.kernel
        rows, ref, first = [], None, None
        steps = [("1. LAMMPS's work (all pairs in the centre cutoff, general kernel)",
                  False, line_lj.compute, False),
                 ("2. + neighbor list pruned by segment distance", True, line_lj.compute,
                  False),
                 ("3. + kernel for one sub-particle count", True, special, False),
                 ("4. (3. with energy and virial tallied)", True, special, True)]
        for label, prune, kernel, eflag in steps:
            nb.cutsegsq[:] = pruned if prune else 0.0
            nb.build()
            t, f = timed(sim, kernel, eflag, reps)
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
                "0.5, one rank; CPU time of the pair computation per call.")
        rep.add()
        rep.table(["lever", "ms per call", "pairs in the list", "speed-up vs previous row",
                   "speed-up vs row 1", "max |f - f_1| / max |f_1|"], table)
        sim.close()
    rep.save()


if __name__ == "__main__":
    main()
