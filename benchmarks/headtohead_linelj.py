#!/usr/bin/env python3
"""dem2d against LAMMPS on LAMMPS's own scene: pair line/lj rods, NVE.

Scene (issue 6): 4000 rods of length 5 on a jittered staggered grid at area
fraction 0.5 (``tests/scenes.jittered_rods(50, 80, 5.0, 0.5)``), velocities
at T = 0.5 (``write_scene``), ``pair_style line/lj 7.5``, ``pair_coeff * * 1 1
1 1 2.5``, ``fix nve/line``, dt = 0.001.  Both programs run the same data file
and the same script text.

Measured:
* steps/s of LAMMPS and dem2d on 1 and 2 MPI ranks (the ``Loop time`` line
  each program prints; best of ``--reps``), and the ratio dem2d / LAMMPS;
* agreement: forces and torques of a ``run 0`` dump (max |diff| / max |f|),
  and the relative difference of the final total energy after the timed run;
* time to first step of dem2d (wall time of the whole process on a ``run 0``
  script) with a warm Numba cache and with a cold one (NUMBA_CACHE_DIR set to
  an empty directory), LAMMPS's wall time on the same script as reference.

    python benchmarks/headtohead_linelj.py [--quick] [--steps N] [--reps R]
"""

import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
from common import fmt, ratio  # noqa: E402

import numpy as np  # noqa: E402
from scenes import jittered_rods, write_scene  # noqa: E402

NAME = "headtohead_linelj"


def extra_args(ap):
    ap.add_argument("--steps", type=int, default=None, help="timed steps (default 2000)")
    ap.add_argument("--reps", type=int, default=3, help="repetitions, best is kept")


def force_check(work, data, nprocs_list):
    """run 0 dumps of fx fy tqz: LAMMPS 1 rank vs dem2d on each rank count."""
    rows = []
    ref = None
    for prog, n in [("lammps", 1)] + [("dem2d", k) for k in nprocs_list]:
        d = work.sub(f"forces_{prog}_{n}")
        dump = os.path.join(d, "dump.f")
        common.run_prog(prog, common.lj_script(data, 0, dump=(1, dump, "id x y fx fy tqz")),
                        d, nprocs=n)
        fr = common.read_dump(dump)[0]
        if ref is None:
            ref = fr
            continue
        cells = []
        for col in ("fx", "fy", "tqz"):
            a = common.dump_column(fr, col)
            b = common.dump_column(ref, col)
            cells.append(fmt(float(np.max(np.abs(a - b)) / np.max(np.abs(b))), 2))
        same_ids = np.array_equal(common.dump_column(fr, "id"), common.dump_column(ref, "id"))
        rows.append([f"dem2d {n} rank{'s' if n > 1 else ''} vs LAMMPS 1 rank"] + cells
                    + ["yes" if same_ids else "NO"])
    return rows


def time_to_first_step(work, data, reps, cold_nprocs):
    script = common.lj_script(data, 0)
    rows = []
    d = work.sub("first_step")
    walls = [common.run_prog("lammps", script, d, name="in.first").wall for _ in range(reps)]
    lam = min(walls)
    rows.append(["LAMMPS, 1 rank", fmt(lam), "1x", ""])
    for n in (1, 2):
        walls = [common.run_prog("dem2d", script, d, nprocs=n, name="in.first").wall
                 for _ in range(reps)]
        rows.append([f"dem2d, warm cache, {n} rank{'s' if n > 1 else ''}", fmt(min(walls)),
                     ratio(min(walls), lam), f"best of {reps}"])
    for n in cold_nprocs:
        with tempfile.TemporaryDirectory(prefix="numba-cold-") as cache:
            run = common.run_prog("dem2d", script, d, nprocs=n, name="in.first",
                                  env={"NUMBA_CACHE_DIR": cache})
        said = "prints 'Compiling Numba kernels'" if "Compiling Numba" in run.stdout \
            else "did NOT announce compiling"
        rows.append([f"dem2d, cold cache, {n} rank{'s' if n > 1 else ''}", fmt(run.wall),
                     ratio(run.wall, lam), said])
    return rows


def main():
    args = common.parse_args(__doc__.split("\n")[0], extra_args)
    quick = args.quick
    nx, ny = (20, 25) if quick else (50, 80)
    steps = args.steps or (200 if quick else 2000)
    reps = 1 if quick and args.reps == 3 else args.reps
    rep = common.Report(NAME, "Head-to-head: pair line/lj rods, dem2d vs LAMMPS", args,
                        "python benchmarks/headtohead_linelj.py")
    with common.Workdir(args.keep) as work:
        data = os.path.join(work.path, "data.rods")
        rods = jittered_rods(nx, ny, 5.0, 0.5)
        write_scene(data, rods, temperature=0.5)
        n = len(rods["x"])
        rep.add(f"Scene: {n} rods, length 5, area fraction 0.5 "
                f"(`jittered_rods({nx}, {ny}, 5.0, 0.5)`, T = 0.5), "
                "`pair_style line/lj 7.5`, `pair_coeff * * 1.0 1.0 1.0 1.0 2.5`, "
                "skin 0.5, `fix nve/line`, dt = 0.001, "
                f"{steps} steps, thermo at the first and last step only. "
                "Same data file and script for both programs; time = the "
                f"`Loop time` line each prints, best of {reps}.")
        rep.add()
        common.warm_dem2d(work.sub("warm"))

        # ---- throughput --------------------------------------------------
        script = common.lj_script(data, steps)
        best = {}
        final_e = {}
        for _ in range(reps):
            for prog in ("lammps", "dem2d"):
                for np_ in (1, 2):
                    d = work.sub(f"speed_{prog}_{np_}")
                    run = common.run_prog(prog, script, d, nprocs=np_)
                    t = run.loop_time
                    key = (prog, np_)
                    best[key] = min(best.get(key, t), t)
                    final_e[key] = float(run.thermo()[-1]["TotEng"][-1])
        rows = []
        for np_ in (1, 2):
            lam = steps / best[("lammps", np_)]
            dem = steps / best[("dem2d", np_)]
            rows.append([np_, fmt(lam, 4), fmt(dem, 4), f"**{dem / lam:.2f}x**",
                         fmt(n * dem, 3)])
        rep.table(["ranks", "LAMMPS steps/s", "dem2d steps/s", "dem2d / LAMMPS",
                   "dem2d rod-steps/s"], rows, "Throughput (higher is better):")
        rows = []
        for prog in ("lammps", "dem2d"):
            s1 = best[(prog, 1)] / best[(prog, 2)]
            rows.append([prog, fmt(s1, 3), fmt(s1 / 2, 3)])
        rep.table(["program", "speed-up 2 ranks / 1 rank", "parallel efficiency"], rows)
        e_ref = final_e[("lammps", 1)]
        rows = [[f"{p} {k}", f"{final_e[(p, k)]:.12g}",
                 fmt(abs(final_e[(p, k)] - e_ref) / abs(e_ref), 2)]
                for p in ("lammps", "dem2d") for k in (1, 2)]
        rep.table(["run", f"TotEng at step {steps}", "rel. diff to LAMMPS 1 rank"], rows,
                  "Same trajectory: the final thermo energy of every timed run:")

        # ---- forces ----------------------------------------------------
        rows = force_check(work, data, (1, 2))
        rep.table(["comparison (`run 0`)", "fx", "fy", "tqz", "same ids"], rows,
                  "Forces and torques agree (dump at step 0, sorted by id; each cell is "
                  "max over rods of the absolute difference divided by the largest "
                  "LAMMPS value of that column):")

        # ---- time to first step -----------------------------------------
        rows = time_to_first_step(work, data, reps if not quick else 1,
                                  (1,) if quick else (1, 2))
        rep.table(["start-up (whole process, `run 0` on the scene)", "wall s",
                   "vs LAMMPS", "note"], rows,
                  "Time to first step (issue 6 target: warm start <= 3 s):")

        # ---- plot ------------------------------------------------------
        plt = common.pyplot()
        fig, ax = plt.subplots(figsize=(5, 3.5))
        xs = np.arange(2)
        ax.bar(xs - 0.18, [steps / best[("lammps", k)] for k in (1, 2)], 0.36,
               label="LAMMPS")
        ax.bar(xs + 0.18, [steps / best[("dem2d", k)] for k in (1, 2)], 0.36,
               label="dem2d")
        ax.set_xticks(xs, ["1 rank", "2 ranks"])
        ax.set_ylabel("steps / s")
        ax.set_title(f"line/lj, {n} rods")
        ax.legend()
        fig.tight_layout()
        fig.savefig(rep.png, dpi=120)
        rep.image("steps per second")
    rep.save()


if __name__ == "__main__":
    main()
