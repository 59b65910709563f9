#!/usr/bin/env python3
"""Work-precision for granular rods: error against wall time for a timestep sweep.

Scene: frictional rods (``random_rods(N, 5.0, 0.3)``, N = 500, thickness 1,
T = 10, the coefficients of ``headtohead_granular.py``:
``pair_style line/gran/hooke/history 1e4 NULL 10 NULL 0.5 1``) falling under
gravity (g = 10) onto a frictional floor (``fix wall/gran``, same law), x
periodic.  Over the simulated time T_END = 5 contact times t_c the rods
collide with each other and the first ones land.  Every run covers exactly
the same simulated time (a whole number of steps of each dt).  LAMMPS has no
frictional rod style to run the same script (its body rods are compared in
``headtohead_granular.py``); beside dem2d, LAMMPS gran/hooke/history discs
(same law, gravity, floor and number) at the same dt/t_c show the order of
LAMMPS's scheme (half-step velocities in damping and friction too).  For dt = t_c/10 ... t_c/160 against a reference
at t_c/2560:

* position error: max over rods of |r_i(T_END) - r_i,ref(T_END)| (minimum image in x);
* energy error: |E(T_END) - E_ref(T_END)| / N with E = ke + erotate + pe +
  gravitational energy + wall energy (the work of damping and friction differs
  between timesteps, so this is the error of the dissipated energy too);
* wall time: the run's ``Loop time``.

The order is the least-squares slope of log(error) against log(dt).  Keep
T_END short: collisions amplify differences exponentially (``--time 20``
shows the position error levelling off at ~1e-2 for dt <= t_c/80, set by
the chaos of the collision sequence, not by the integrator).  Contacts
switch on with a kink in the force (Hooke: F = Kn delta from delta = 0), the
friction spring is integrated with a first-order update, and the damping uses
half-step velocities, so the order can be below velocity Verlet's 2.  Both
``dissipation`` schemes run (``half_step``, the default, and ``predicted``,
end-of-step velocities in the damping; dem2d/granular.py), each against its
own reference.

    python benchmarks/work_precision_granular.py [--quick] [--rods N] [--time T_IN_TC]
"""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
from common import fmt  # noqa: E402
import headtohead_granular as hg  # noqa: E402
from work_precision import plot_error_vs_time, pos_error, slope  # noqa: E402

from tools import rodgen  # noqa: E402

NAME = "work_precision_granular"
GRAVITY = 10.0
FRACTIONS = (10, 20, 40, 80, 160)
REF_FRACTION = 2560
SCHEMES = ("half_step", "predicted")       # pair_style ... dissipation


def extra_args(ap):
    ap.add_argument("--rods", type=int, default=None, help="number of rods (default 500)")
    ap.add_argument("--time", type=int, default=None,
                    help="simulated time in contact times t_c (default 5)")


def script(data, dt, steps, dump, scheme):
    law = (f"hooke/history {hg.KN:g} NULL {hg.GAMMA_N:g} NULL {hg.XMU:g} 1 "
           f"dissipation {scheme}")
    return "\n".join([
        "units lj", "dimension 2", "atom_style line", "boundary p f p",
        f"read_data {data}", f"pair_style line/gran/{law}", "pair_coeff * * 1 1",
        "neighbor 0.5 bin", "neigh_modify delay 0 every 1 check yes",
        "fix 1 all nve/line", "fix 2 all enforce2d",
        f"fix g all gravity {GRAVITY:g} vector 0 -1 0",
        f"fix w all wall/gran {law} yplane 0 NULL",
        "compute rke all erotate/asphere",
        "thermo_style custom step ke c_rke pe f_g f_w",
        "thermo_modify norm no format float %.16g",
        f"thermo {steps}", f"timestep {dt:.17g}",
        f"dump d all custom {steps} {dump} id x y",
        "dump_modify d sort id format float %.17g",
        f"run {steps}", ""])


def run_one(data, dt, steps, workdir, scheme):
    dump = os.path.join(workdir, "dump.end")
    if os.path.exists(dump):
        os.remove(dump)
    run = common.run_prog("dem2d", script(data, dt, steps, dump, scheme), workdir)
    fr = common.read_dump(dump)[steps]
    th = run.thermo()[-1]
    total = [float(th["KinEng"][k] + th["c_rke"][k] + th["PotEng"][k] + th["f_g"][k]
                   + th["f_w"][k]) for k in (0, -1)]
    b = fr["box"]["bounds"]
    return dict(steps=steps, time=run.loop_time, xy=fr["data"][:, 1:3],
                box=(b[0, 1] - b[0, 0], 1e300), energy=total[1], e0=total[0])


def lammps_script(n, side, height, dt, steps, dump):
    """The same law, gravity and floor for LAMMPS gran/hooke/history discs
    (diameter 1, mass 5 like a rod), created at random in the same region."""
    law = f"{hg.KN:g} NULL {hg.GAMMA_N:g} NULL {hg.XMU:g} 1"
    return "\n".join([
        "units lj", "dimension 2", "atom_style sphere", "boundary p f p",
        f"region box block 0 {side:.10g} 0 {height:.10g} -0.5 0.5", "create_box 1 box",
        f"region feed block 0 {side:.10g} 3 {height - 3:.10g} -0.5 0.5",
        f"create_atoms 1 random {n} 31 feed overlap 1.05 maxtry 1000",
        "set type 1 diameter 1.0", "set type 1 mass 5.0",
        f"velocity all create {hg.T0:g} 32 loop geom",
        f"pair_style gran/hooke/history {law}", "pair_coeff * *",
        "neighbor 0.5 bin", "neigh_modify delay 0 every 1 check yes",
        "comm_modify vel yes", "fix 1 all nve/sphere", "fix 2 all enforce2d",
        f"fix g all gravity {GRAVITY:g} vector 0 -1 0",
        f"fix w all wall/gran hooke/history {law} yplane 0 NULL",
        f"timestep {dt:.17g}", f"thermo {steps}",
        f"dump d all custom {steps} {dump} id x y",
        "dump_modify d sort id format float %.17g", f"run {steps}", ""])


def lammps_run(n, side, height, dt, steps, workdir):
    dump = os.path.join(workdir, "dump.end")
    run = common.run_prog("lammps", lammps_script(n, side, height, dt, steps, dump),
                          workdir)
    fr = common.read_dump(dump)[steps]
    b = fr["box"]["bounds"]
    return dict(steps=steps, time=run.loop_time, xy=fr["data"][:, 1:3],
                box=(b[0, 1] - b[0, 0], 1e300))


def lammps_orders(rep, n, side, height, ntc, work):
    """Position error and order of LAMMPS discs at the same dt/t_c, t_c =
    pi/sqrt(Kn/m_eff - (gamma_n/2)^2) with m_eff = m/2 (LAMMPS's binary
    contact); the reference at t_c/2560 of its own."""
    tc = math.pi / math.sqrt(hg.KN / 2.5 - 0.25 * hg.GAMMA_N ** 2)
    ref = lammps_run(n, side, height, tc / REF_FRACTION, ntc * REF_FRACTION,
                     work.sub("lmp_ref"))
    errs = []
    for k in FRACTIONS:
        r = lammps_run(n, side, height, tc / k, ntc * k, work.sub(f"lmp_dt{k}"))
        errs.append(pos_error(r, ref))
        print(f"[LAMMPS dt = t_c/{k}: pos err {errs[-1]:.3g}]", flush=True)
    dts = [tc / k for k in FRACTIONS]
    rep.table(["dt"] + [f"t_c/{k}" for k in FRACTIONS] +
              ["order (all dt)", "order (3 smallest)"],
              [["LAMMPS discs, max pos err"] + [fmt(e, 2) for e in errs] +
               [f"{slope(dts, errs):.2f}", f"{slope(dts[2:], errs[2:]):.2f}"]],
              f"LAMMPS gran/hooke/history discs ({n}, diameter 1, mass 5, the same law, "
              f"gravity and floor; t_c = {tc:.5g} of LAMMPS's binary contact; "
              f"{ntc} t_c) against their own t_c/{REF_FRACTION} reference:")


def scheme_rows(rep, data, tc, dts, ntc, n, scheme, work):
    """Errors, orders and wall times of one ``dissipation`` scheme against its
    own t_c/REF_FRACTION reference; returns its curve for the plot."""
    t_end = ntc * tc
    ref = run_one(data, tc / REF_FRACTION, ntc * REF_FRACTION, work.sub(f"ref_{scheme}"),
                  scheme)
    print(f"[{scheme} reference: {ref['steps']} steps in {ref['time']:.3g} s]", flush=True)
    res = {}
    for k, dt in zip(FRACTIONS, dts):
        r = run_one(data, dt, ntc * k, work.sub(f"dt{k}_{scheme}"), scheme)
        r["pos_err"] = pos_error(r, ref)
        r["e_err"] = abs(r["energy"] - ref["energy"]) / n
        r["lost"] = abs(r["energy"] - r["e0"]) / n
        res[dt] = r
        print(f"[{scheme} dt = t_c/{k}: {r['time']:.3g} s, pos err {r['pos_err']:.3g}, "
              f"E err {r['e_err']:.3g}]", flush=True)
    rows = [[f"t_c/{k}", f"{dt:.4g}", res[dt]["steps"], fmt(res[dt]["time"]),
             fmt(res[dt]["pos_err"], 2), fmt(res[dt]["e_err"], 2),
             fmt(res[dt]["lost"], 3)] for k, dt in zip(FRACTIONS, dts)]
    rep.table(["dt", "dt value", "steps", "wall s", "max pos err", "E err / rod",
               "E(0) - E(t) / rod (dissipated)"], rows,
              f"`dissipation {scheme}`: errors at t = {t_end:.4g} against its own "
              "reference run (wall times on a loaded machine):")
    pe = [res[d]["pos_err"] for d in dts]
    ee = [res[d]["e_err"] for d in dts]
    rep.table(["order (positions, all dt)", "order (positions, 3 smallest)",
               "order (energy, all dt)", "order (energy, 3 smallest)",
               "reference run wall s"],
              [[f"{slope(dts, pe):.2f}", f"{slope(dts[2:], pe[2:]):.2f}",
                f"{slope(dts, ee):.2f}", f"{slope(dts[2:], ee[2:]):.2f}",
                fmt(ref["time"])]],
              f"`dissipation {scheme}`: measured convergence order (slope of log "
              "error against log dt):")
    return (scheme, "o-" if scheme == "half_step" else "s-", [res[d] for d in dts],
            [f"t_c/{k}" for k in FRACTIONS])


def main():
    args = common.parse_args(__doc__.split("\n")[0], extra_args)
    quick = args.quick
    n = args.rods or (100 if quick else 500)
    ntc = args.time or (2 if quick else 5)
    rep = common.Report(NAME, "Work-precision: frictional granular rods, error against "
                        "wall time", args, "python benchmarks/work_precision_granular.py")
    with common.Workdir(args.keep) as work:
        data = os.path.join(work.path, "data.rods")
        rods = rodgen.random_rods(n, hg.LENGTH, 0.3, thickness=hg.THICK, seed=21)
        side = rods["box"][1]
        rods["x"][:, 1] += 3.0                # clear of the floor at y = 0
        rods["box"] = (0.0, side, 0.0, side + 6.0)
        v, w = rodgen.thermal_velocities(n, hg.T0, hg.DENSITY * hg.LENGTH, hg.LENGTH,
                                         seed=22, exact=True)
        rodgen.write_data(data, rods, velocities=v, omega=w, density=hg.DENSITY)
        common.warm_dem2d(work.sub("warm"))
        tc, _ = hg.dem2d_tc(work, data)
        dts = [tc / k for k in FRACTIONS]
        t_end = ntc * tc
        rep.add(f"Scene: {n} frictional rods (`random_rods({n}, 5, 0.3, seed=21)` lifted "
                f"by 3 above a floor at y = 0, x periodic), thickness 1, mass 5, T = "
                f"{hg.T0:g}, `pair_style line/gran/hooke/history {hg.KN:g} NULL "
                f"{hg.GAMMA_N:g} NULL {hg.XMU:g} 1`, the same law for the floor "
                f"(`fix wall/gran ... yplane 0 NULL`), gravity {GRAVITY:g}; t_c = "
                f"{tc:.5g} (dem2d's report); simulated time t = {t_end:.4g} "
                f"({ntc} t_c); dt = t_c/{', t_c/'.join(map(str, FRACTIONS))}; "
                f"reference dt = t_c/{REF_FRACTION}. dem2d, 1 rank.")
        rep.add()
        curves = [scheme_rows(rep, data, tc, dts, ntc, n, scheme, work)
                  for scheme in SCHEMES]
        if common.lmp_path():
            lammps_orders(rep, n, side, side + 6.0, ntc, work)
        plot_error_vs_time(rep, curves,
                           f"frictional rods falling onto a floor, {n} rods, t = {ntc} t_c",
                           "error against wall time, granular rods")
    rep.save()


if __name__ == "__main__":
    main()
