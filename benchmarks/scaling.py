#!/usr/bin/env python3
"""Scaling with the number of rods: time per rod-step and peak memory per rod.

Scene for each N: ``rodgen.random_rods(N, 5.0, 0.3)`` (isotropic, non-crossing,
area fraction 0.3), Gaussian velocities at T = 0.5, ``pair line/lj 7.5`` with
sub-cutoff 2.5, NVE, dt = 0.001, on 1 and 2 MPI ranks, dem2d and LAMMPS (same
data file and script).

* time per rod-step = ``Loop time`` / (N x steps) (best of ``--reps`` for
  N <= 10^4, one run above);
* parallel efficiency = t(1 rank) / (2 t(2 ranks));
* peak memory: the peak resident set (``ru_maxrss``) of every rank's process,
  measured by ``benchmarks/_rss.py`` around the program; "per rod" is the
  increase over the same program on a 24-rod scene (the interpreter, Numba
  and MPI libraries are a fixed cost), summed over ranks, divided by N.

    python benchmarks/scaling.py [--quick] [--max-n N] [--programs dem2d,lammps]

``--quick`` stops at N = 10^4 with short runs.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
from common import fmt, ratio  # noqa: E402

from dem2d import rodgen  # noqa: E402

NAME = "scaling"
FULL = [(10 ** 3, 2000), (10 ** 4, 400), (10 ** 5, 60), (10 ** 6, 20)]
QUICK = [(10 ** 3, 200), (10 ** 4, 30)]


def extra_args(ap):
    ap.add_argument("--max-n", type=int, default=None, help="largest N (default 10^6)")
    ap.add_argument("--reps", type=int, default=3, help="repetitions for N <= 10^4")
    ap.add_argument("--programs", default="dem2d,lammps")


def measure(prog, script, workdir, nprocs, tag):
    prefix = os.path.join(workdir, f"rss.{tag}")
    for old in common.glob.glob(prefix + ".*"):
        os.remove(old)
    run = common.run_prog(prog, script, workdir, nprocs=nprocs,
                          wrapper=common.rss_wrapper_cmd(prefix))
    return run, common.read_rss(prefix)


def main():
    args = common.parse_args(__doc__.split("\n")[0], extra_args)
    sizes = QUICK if args.quick else FULL
    if args.max_n:
        sizes = [s for s in sizes if s[0] <= args.max_n]
    programs = [p for p in args.programs.split(",") if p]
    reps = 1 if args.quick else args.reps
    rep = common.Report(NAME, "Scaling: time per rod-step and memory per rod", args,
                        "python benchmarks/scaling.py")
    rep.add("Scene: `rodgen.random_rods(N, 5.0, 0.3)`, T = 0.5, `pair_style line/lj 7.5`, "
            "`pair_coeff * * 1.0 1.0 1.0 1.0 2.5`, skin 0.5, `fix nve/line`, dt = 0.001; "
            "the same data file and script for dem2d and LAMMPS. Time = `Loop time` / "
            f"(N x steps), best of {reps} for N <= 10^4. Memory = peak resident set "
            "(ru_maxrss) of each rank's process; 'per rod' = (peak - peak on a 24-rod "
            "scene), summed over ranks, / N.")
    rep.add()
    with common.Workdir(args.keep) as work:
        if "dem2d" in programs:
            common.warm_dem2d(work.sub("warm"))
        base = {}
        bdir = work.sub("baseline")
        bdata = os.path.join(bdir, "data.warm")
        from scenes import jittered_rods, write_scene
        write_scene(bdata, jittered_rods(4, 6, 5.0, 0.3), temperature=0.5)
        for prog in programs:
            for k in (1, 2):
                _, rss = measure(prog, common.lj_script(bdata, 10), bdir, k, f"{prog}{k}")
                base[(prog, k)] = rss
        res = {}
        for n, steps in sizes:
            d = work.sub(f"n{n}")
            data = os.path.join(d, "data.rods")
            rods = rodgen.random_rods(n, 5.0, 0.3, thickness=1.0, seed=5)
            v, w = rodgen.thermal_velocities(n, 0.5, 5.0, 5.0, seed=6, exact=True)
            rodgen.write_data(data, rods, velocities=v, omega=w)
            del rods, v, w
            script = common.lj_script(data, steps)
            nrep = reps if n <= 10 ** 4 else 1
            for prog in programs:
                for k in (1, 2):
                    best = None
                    for _ in range(nrep):
                        run, rss = measure(prog, script, d, k, f"{prog}{k}")
                        if best is None or run.loop_time < best[0].loop_time:
                            best = (run, rss)
                    run, rss = best
                    per = sum(max(r - b, 0) for r, b in zip(rss, base[(prog, k)])) / n
                    res[(n, prog, k)] = dict(
                        us=run.loop_time / (n * steps) * 1e6, wall=run.wall,
                        peak=max(rss), per_rod=per, steps=steps)
                    print(f"[N={n} {prog} {k} rank(s): "
                          f"{res[(n, prog, k)]['us']:.3g} us/rod-step, "
                          f"{per:.0f} B/rod]", flush=True)
            os.remove(data)

        rows = []
        for n, steps in sizes:
            for prog in programs:
                for k in (1, 2):
                    r = res[(n, prog, k)]
                    eff = res[(n, prog, 1)]["us"] / (2 * r["us"]) if k == 2 else None
                    vs = ratio(r["us"], res[(n, "lammps", k)]["us"]) \
                        if "lammps" in programs else "-"
                    rows.append([f"10^{len(str(n)) - 1}", steps, prog, k, fmt(r["us"]),
                                 vs if prog == "dem2d" else "",
                                 fmt(eff) if eff else "", fmt(r["peak"] / 2 ** 20, 4),
                                 f"{r['per_rod']:.0f}", fmt(r["wall"])])
        rep.table(["N", "steps", "program", "ranks", "us / rod-step", "dem2d / LAMMPS",
                   "parallel eff.", "peak RSS / rank MiB", "memory / rod B",
                   "wall s (process)"], rows)
        if "dem2d" in programs and any(n == 10 ** 4 for n, _ in sizes):
            rows = []
            for n, _ in sizes:
                for k in (1, 2):
                    rows.append([f"10^{len(str(n)) - 1}", k,
                                 ratio(res[(n, "dem2d", k)]["us"],
                                       res[(10 ** 4, "dem2d", k)]["us"]),
                                 f"{res[(n, 'dem2d', k)]['per_rod'] / 1024:.3f}"])
            rep.table(["N", "ranks", "dem2d time per rod-step vs N = 10^4",
                       "dem2d memory per rod KiB"], rows,
                      "Issue 6 targets at 10^6 rods: time per rod-step within 1.3x of the "
                      "10^4 figure, <= 1 KiB per rod (targets stated for frictional rods; "
                      "measured here on line/lj):")

        plt = common.pyplot()
        fig, axes = plt.subplots(1, 2, figsize=(10, 4))
        ns = [n for n, _ in sizes]
        for prog, style in zip(programs, ("-", "--")):
            for k, mk in ((1, "o"), (2, "s")):
                axes[0].semilogx(ns, [res[(n, prog, k)]["us"] for n in ns], mk + style,
                                 label=f"{prog}, {k} rank{'s' if k > 1 else ''}")
                axes[1].loglog(ns, [max(res[(n, prog, k)]["per_rod"], 1) for n in ns],
                               mk + style, label=f"{prog}, {k} rank{'s' if k > 1 else ''}")
        axes[0].set_ylabel("wall time per rod-step [us]")
        axes[1].set_ylabel("peak memory per rod [bytes]")
        for ax in axes:
            ax.set_xlabel("rods N")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8)
        axes[0].set_ylim(bottom=0)
        fig.suptitle("line/lj rods, area fraction 0.3")
        fig.tight_layout()
        fig.savefig(rep.png, dpi=120)
        rep.image("time per rod-step and memory per rod")
    rep.save()


if __name__ == "__main__":
    main()
