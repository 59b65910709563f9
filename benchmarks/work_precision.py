#!/usr/bin/env python3
"""Work-precision: error against wall time for a timestep sweep, dem2d and LAMMPS.

Scene: ``random_rods(N, 5.0, 0.3)`` (N = 1000; isotropic, non-crossing, every
pair of segments >= 1 apart), Gaussian velocities at T = 0.5, ``pair line/lj``
NVE, simulated time T_END = 2.  Each program runs the same data file and the
same script at dt in DTS and at the reference dt_ref = min(DTS)/16; for every
dt it reports

* position error: max over rods of |r_i(T_END) - r_i,ref(T_END)| (minimum
  image), against that program's own reference run;
* energy error: |E(T_END) - E_ref(T_END)| / N with E = ke + erotate + pe
  (totals: ``thermo_modify norm no``, rotational part ``compute erotate/asphere``);
* wall time: the run's ``Loop time`` (integration only, start-up excluded).

The convergence order is the least-squares slope of log(error) against
log(dt).  Sub-cutoff: LAMMPS's line/lj truncates each sub-particle LJ term at
the sub-cutoff without shifting it, so the pair energy (and force) jumps when
a sub-particle pair crosses it.  A jump in the force costs velocity Verlet its
second order (each crossing inside a step adds an O(dt) velocity error), so
with the usual cutsub = 2.5 (force jump 0.039 eps/sigma) the measured order
of the positions falls to ~1.5.  The default here is cutsub = 6 (energy jump
-8.6e-5 eps, force jump 8.6e-5 eps/sigma, ~450x smaller than at 2.5), with the
centre cutoff cut = cutsub + 5 = 11 so that no sub-particle pair within the
sub-cutoff is dropped by the centre test.  ``--cutsub 10`` (jumps ~3e-6, 2.5x
the cost) and ``--cutsub 2.5`` show the two sides.

    python benchmarks/work_precision.py [--quick] [--cutsub C] [--programs dem2d,lammps]
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
from common import fmt, ratio  # noqa: E402

import numpy as np  # noqa: E402
from tools import rodgen  # noqa: E402

NAME = "work_precision"
LENGTH = 5.0
DEFAULT_CUTSUB = 6.0


def extra_args(ap):
    ap.add_argument("--cutsub", type=float, default=DEFAULT_CUTSUB,
                    help="line/lj sub-cutoff (default 6; centre cutoff = cutsub + 5)")
    ap.add_argument("--rods", type=int, default=None, help="number of rods (default 1000)")
    ap.add_argument("--time", type=float, default=None, help="simulated time (default 2)")
    ap.add_argument("--programs", default="dem2d,lammps")


def lj_energy(r):
    return 4.0 * (r ** -12 - r ** -6)


def lj_force(r):
    return 24.0 * (2.0 * r ** -13 - r ** -7)


def run_one(prog, data, dt, t_end, cut, cutsub, workdir):
    steps = int(round(t_end / dt))
    dump = os.path.join(workdir, "dump.end")
    if os.path.exists(dump):
        os.remove(dump)
    script = common.lj_script(data, steps, dt=dt, cut=cut, cutsub=cutsub, norm=False,
                              erotate=True, dump=(steps, dump, "id x y"))
    run = common.run_prog(prog, script, workdir)
    frames = common.read_dump(dump)
    fr = frames[steps]
    th = run.thermo()[-1]
    energy = float(th["KinEng"][-1] + th["c_rke"][-1] + th["PotEng"][-1])
    e0 = float(th["KinEng"][0] + th["c_rke"][0] + th["PotEng"][0])
    b = fr["box"]["bounds"]
    return dict(steps=steps, time=run.loop_time, xy=fr["data"][:, 1:3],
                box=(b[0, 1] - b[0, 0], b[1, 1] - b[1, 0]), energy=energy, e0=e0)


def pos_error(a, b):
    d = a["xy"] - b["xy"]
    lx, ly = a["box"]
    d[:, 0] -= lx * np.rint(d[:, 0] / lx)
    d[:, 1] -= ly * np.rint(d[:, 1] / ly)
    return float(np.sqrt((d * d).sum(axis=1)).max())


def slope(dts, errs):
    x = np.log(np.asarray(dts))
    y = np.log(np.maximum(np.asarray(errs), 1e-300))
    return float(np.polyfit(x, y, 1)[0])


def plot_error_vs_time(rep, series, title, alt):
    """The work-precision figure: max position error and energy error against
    the run's wall time, one curve per (label, marker, runs, point labels)."""
    plt = common.pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, label in ((axes[0], "pos_err", "max position error"),
                           (axes[1], "e_err", "|E - E_ref| per rod")):
        for name, mk, runs, tags in series:
            xs = [r["time"] for r in runs]
            ys = [max(r[key], 1e-300) for r in runs]
            ax.loglog(xs, ys, mk, label=name)
            for x, y, tag in zip(xs, ys, tags):
                ax.annotate(tag, (x, y), textcoords="offset points", xytext=(4, 4),
                            fontsize=7)
        ax.set_xlabel("wall time of the run [s]")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(rep.png, dpi=120)
    rep.image(alt)


def main():
    args = common.parse_args(__doc__.split("\n")[0], extra_args)
    quick = args.quick
    n = args.rods or (100 if quick else 1000)
    t_end = args.time or (0.1 if quick else 2.0)
    dts = [0.004, 0.002, 0.001, 0.0005, 0.00025]
    dt_ref = min(dts) / 16
    cutsub = args.cutsub
    cut = cutsub + LENGTH
    programs = [p for p in args.programs.split(",") if p]
    rep = common.Report(NAME, "Work-precision: line/lj rods, error against wall time",
                        args, "python benchmarks/work_precision.py"
                        + (f" --cutsub {cutsub:g}" if cutsub != DEFAULT_CUTSUB else ""))
    rep.add(f"Scene: {n} rods of length 5 (`rodgen.random_rods({n}, 5.0, 0.3, seed=11)`, "
            "every pair of segments >= 1 apart), Gaussian velocities at T = 0.5, "
            f"`pair_style line/lj {cut:g}`, `pair_coeff * * 1.0 1.0 1.0 1.0 {cutsub:g}`, "
            f"`fix nve/line`; simulated time t = {t_end:g}; "
            f"dt in {', '.join(f'{d:g}' for d in dts)}; reference dt_ref = {dt_ref:g} "
            "(dt_min/16), one reference run per program. 1 rank each.")
    rep.add()
    rep.add(f"Why sub-cutoff {cutsub:g}: the line/lj sub-particle term is cut at the "
            "sub-cutoff without a shift, so energy and force jump there "
            f"(at r_c = {cutsub:g}: energy jump {fmt(lj_energy(cutsub), 2)} eps, force jump "
            f"{fmt(lj_force(cutsub), 2)} eps/sigma per sub-particle pair; at the usual 2.5 "
            f"they are {fmt(lj_energy(2.5), 2)} and {fmt(lj_force(2.5), 2)}). A force jump "
            "inside a step adds an O(dt) velocity error per crossing, which pulls the "
            "observed order of velocity Verlet below 2 once crossings dominate the "
            "error: with cutsub 2.5 the position order measured on this scene type is "
            "about 1.5 (`--cutsub 2.5`). A larger sub-cutoff makes the jumps small "
            "enough to stay below the integrator's own error at the smallest dt, and "
            "costs more pairs (6 is the compromise; `--cutsub 10` makes the jumps "
            "~3e-6 for 2.5x the run time). The centre cutoff is sub-cutoff + rod "
            "length, so no sub-particle pair inside the sub-cutoff is dropped by the "
            "centre test (that would be a second source of jumps). Both programs run "
            "the same script, so the comparison is fair at any sub-cutoff.")
    rep.add()
    with common.Workdir(args.keep) as work:
        data = os.path.join(work.path, "data.rods")
        rods = rodgen.random_rods(n, LENGTH, 0.3, thickness=1.0, seed=11)
        v, w = rodgen.thermal_velocities(n, 0.5, LENGTH, LENGTH, seed=12, exact=True)
        rodgen.write_data(data, rods, velocities=v, omega=w, density=1.0)
        if "dem2d" in programs:
            common.warm_dem2d(work.sub("warm"))
        res = {}
        refs = {}
        for prog in programs:
            refs[prog] = run_one(prog, data, dt_ref, t_end, cut, cutsub,
                                 work.sub(f"{prog}_ref"))
            print(f"[{prog} reference: {refs[prog]['steps']} steps in "
                  f"{refs[prog]['time']:.3g} s]", flush=True)
            for dt in dts:
                r = run_one(prog, data, dt, t_end, cut, cutsub, work.sub(f"{prog}_{dt:g}"))
                r["pos_err"] = pos_error(r, refs[prog])
                r["e_err"] = abs(r["energy"] - refs[prog]["energy"]) / n
                r["drift"] = abs(r["energy"] - r["e0"]) / n
                res[(prog, dt)] = r
                print(f"[{prog} dt={dt:g}: {r['time']:.3g} s, pos err "
                      f"{r['pos_err']:.3g}, E err {r['e_err']:.3g}]", flush=True)

        headers = ["dt", "steps"]
        for prog in programs:
            headers += [f"{prog} wall s", f"{prog} max pos err", f"{prog} E err / rod",
                        f"{prog} drift / rod"]
        if len(programs) == 2:
            headers.append("wall dem2d / LAMMPS")
        rows = []
        for dt in dts:
            row = [f"{dt:g}", res[(programs[0], dt)]["steps"]]
            for prog in programs:
                r = res[(prog, dt)]
                row += [fmt(r["time"]), fmt(r["pos_err"], 2), fmt(r["e_err"], 2),
                        fmt(r["drift"], 2)]
            if len(programs) == 2:
                row.append(ratio(res[("dem2d", dt)]["time"], res[("lammps", dt)]["time"]))
            rows.append(row)
        rep.table(headers, rows, "Errors at t = %g against the dt_ref run of the same "
                  "program (E err: |E(t) - E_ref(t)| per rod; drift: |E(t) - E(0)| "
                  "per rod, for comparison; energies in eps):" % t_end)
        rows = []
        for prog in programs:
            pe = [res[(prog, d)]["pos_err"] for d in dts]
            ee = [res[(prog, d)]["e_err"] for d in dts]
            rows.append([prog, f"{slope(dts, pe):.2f}", f"{slope(dts[2:], pe[2:]):.2f}",
                         f"{slope(dts, ee):.2f}", f"{slope(dts[2:], ee[2:]):.2f}",
                         fmt(refs[prog]["time"])])
        rep.table(["program", "order (positions, all dt)", "order (positions, 3 smallest)",
                   "order (energy, all dt)", "order (energy, 3 smallest)",
                   "reference run wall s"], rows,
                  "Measured convergence order (slope of log error against log dt; "
                  "velocity Verlet: 2):")
        if len(programs) == 2:
            a, b = refs["dem2d"], refs["lammps"]
            rep.add(f"The two reference runs agree: max position difference "
                    f"{fmt(pos_error(a, b), 2)}, energy difference "
                    f"{fmt(abs(a['energy'] - b['energy']) / n, 2)} per rod; "
                    f"dem2d/LAMMPS wall time of the reference run "
                    f"{ratio(a['time'], b['time'])}.")
            rep.add()

        plot_error_vs_time(
            rep, [(prog, mk, [res[(prog, d)] for d in dts], [f"{d:g}" for d in dts])
                  for prog, mk in zip(programs, ("o-", "s--"))],
            f"line/lj, {n} rods, t = {t_end:g}, cutsub = {cutsub:g} (labels: dt)",
            "error against wall time")
    rep.save()


if __name__ == "__main__":
    main()
