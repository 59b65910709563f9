#!/usr/bin/env python3
"""Granular rods: dem2d ``pair line/gran/*`` against LAMMPS ``body rounded/polygon``.

The same rods in both programs: ``rodgen.random_rods(N, 5.0, 0.3)`` (N = 4000,
aspect ratio 5, thickness d = 1, every pair of segments >= 1 apart), mass 5
(line density 1), I = m l^2/12, Gaussian velocities at T = 10.

* dem2d: ``atom_style line``, ``pair_style line/gran/hooke Kn 0 gamma_n gamma_t xmu
  1`` (viscous tangential force capped by Coulomb friction, no spring: the
  closest dem2d model to LAMMPS's body contact) and ``line/gran/hooke/history``
  (Cundall-Strack spring), ``pair_coeff * * 1 1``, ``fix nve/line``;
* LAMMPS: ``atom_style body rounded/polygon 1 2``, each rod a 2-vertex body
  (vertices at the two ends, rounded diameter 1), ``pair_style
  body/rounded/polygon c_n c_t mu delta_ua cut_inner`` with ``pair_coeff * * k_n
  0`` (no cohesion), ``fix nve/body``.  Kn = k_n = 1e4; dem2d's damping
  gamma_n acts on m_eff = 2.5 (two rods' centres), so c_n = 2.5 gamma_n and
  c_t = c_n / 2.  dt = t_c/50 with t_c as dem2d reports it.

Measured:
* rod-steps/s (``Loop time``, best of ``--reps``) on 1 and 2 ranks, frictional
  damped gas (xmu = mu = 0.5, gamma_n = 10), ratio dem2d / LAMMPS;
* energy over time with no driving: the elastic gas (no damping, no
  friction), E(t)/E(0) for both programs (and the frictional damped gas, whose
  energy may only go down).  E = translational + rotational kinetic energy +
  pe.  For the bodies the rotational part is sum L_z^2 / (2 I) from the
  angular momenta (LAMMPS's ``compute erotate/asphere`` does not accept
  bodies).  In full mode the LAMMPS elastic gas is also run at dt/4 (same
  simulated time) to show whether its energy gain is a timestep artefact.

    python benchmarks/headtohead_granular.py [--quick] [--steps N] [--reps R]

Until dem2d has the granular pair styles the script says so and exits 0.
"""

import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
from common import fmt  # noqa: E402

import numpy as np  # noqa: E402
from tools import rodgen  # noqa: E402

NAME = "headtohead_granular"
LENGTH, THICK, DENSITY = 5.0, 1.0, 1.0
KN = 1.0e4
GAMMA_N = 10.0
XMU = 0.5
T0 = 10.0
NEEDED = ("line/gran/hooke", "line/gran/hooke/history")


def extra_args(ap):
    ap.add_argument("--steps", type=int, default=None,
                    help="timed steps (default 2000)")
    ap.add_argument("--energy-steps", type=int, default=None,
                    help="steps of the energy-over-time runs (default 20000)")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--rods", type=int, default=None, help="default 4000")


def have_granular():
    from dem2d import registry, styles
    del styles
    have = set(registry.known("pair"))
    return all(s in have for s in NEEDED)


def write_body_data(path, rods, v, omega):
    """LAMMPS data file for ``atom_style body rounded/polygon``: one 2-vertex body
    per rod (vertices at the rod ends, relative to the centre, space frame),
    rounded diameter THICK; space-frame inertia tensor of a thin rod
    (I = m l^2/12 about any axis normal to it); Velocities as vx vy vz lx ly lz
    (angular momentum, lz = I omega)."""
    x = np.asarray(rods["x"])
    th = np.asarray(rods["theta"])
    n = len(x)
    length = np.broadcast_to(np.asarray(rods["length"], float), (n,))
    mass = DENSITY * length
    inertia = mass * length ** 2 / 12.0
    c, s = np.cos(th), np.sin(th)
    g = "%.17g"
    xlo, xhi, ylo, yhi = rods["box"]
    out = ["LAMMPS data file: rods as 2-vertex rounded/polygon bodies (dem2d benchmarks)",
           "", f"{n} atoms", f"{n} bodies", "1 atom types", "",
           f"{g % xlo} {g % xhi} xlo xhi", f"{g % ylo} {g % yhi} ylo yhi",
           "-0.5 0.5 zlo zhi", "", "Atoms # body", ""]
    for k in range(n):
        out.append(f"{k + 1} 1 1 {g % mass[k]} {g % x[k, 0]} {g % x[k, 1]} 0")
    out += ["", "Bodies", ""]
    for k in range(n):
        i = inertia[k]
        hx, hy = 0.5 * length[k] * c[k], 0.5 * length[k] * s[k]
        out.append(f"{k + 1} 1 13")
        out.append("2")
        out.append(f"{g % (i * s[k] ** 2)} {g % (i * c[k] ** 2)} {g % i} "
                   f"{g % (-i * s[k] * c[k])} 0 0")
        out.append(f"{g % -hx} {g % -hy} 0 {g % hx} {g % hy} 0")
        out.append(f"{g % THICK}")
    out += ["", "Velocities", ""]
    for k in range(n):
        out.append(f"{k + 1} {g % v[k, 0]} {g % v[k, 1]} 0 0 0 {g % (inertia[k] * omega[k])}")
    with open(path, "w") as fh:
        fh.write("\n".join(out) + "\n")
    return float(inertia[0])


def dem2d_script(data, pair, dt, steps, thermo):
    return "\n".join([
        "units lj", "dimension 2", "atom_style line", "boundary p p p",
        f"read_data {data}", pair, f"pair_coeff * * {THICK:g} {THICK:g}",
        "neighbor 0.5 bin", "neigh_modify delay 0 every 1 check yes",
        "comm_modify vel yes",
        "fix 1 all nve/line", "fix 2 all enforce2d",
        "compute ke all ke", "compute rke all erotate/asphere",
        "thermo_style custom step c_ke c_rke pe",
        "thermo_modify norm no format float %.16g",
        f"thermo {thermo}", f"timestep {dt:.17g}", f"run {steps}", ""])


def lammps_script(data, c_n, c_t, mu, dt, steps, thermo, inertia):
    # all rods are alike, so one I for the rotational energy L_z^2 / (2 I)
    return "\n".join([
        "units lj", "dimension 2", "atom_style body rounded/polygon 1 2",
        "atom_modify map array", "boundary p p p", f"read_data {data}",
        f"pair_style body/rounded/polygon {c_n:g} {c_t:g} {mu:g} 0.5 0.5",
        f"pair_coeff * * {KN:g} 0",
        "comm_modify vel yes",
        "neighbor 0.5 bin", "neigh_modify every 1 delay 0 check yes",
        "fix 1 all nve/body", "fix 2 all enforce2d",
        "compute ke all ke",
        "compute pa all property/atom angmomz",
        f"variable er atom 0.5*c_pa*c_pa/{inertia:.17g}",
        "compute rke all reduce sum v_er",
        "thermo_style custom step c_ke c_rke pe",
        "thermo_modify norm no format float %.16g",
        f"thermo {thermo}", f"timestep {dt:.17g}", f"run {steps}", ""])


def dem2d_tc(work, data, dt_probe=1e-4):
    run = common.run_prog("dem2d", dem2d_script(data, f"pair_style line/gran/hooke {KN:g} "
                                                "NULL 0 NULL 0 0", dt_probe, 0, 1),
                          work.sub("tc"))
    m = re.search(r"t_c = ([0-9.eE+-]+[0-9])", run.stdout)
    if not m:
        raise RuntimeError("dem2d printed no contact time:\n" + run.tail())
    return float(m.group(1)), run.stdout


def energy_series(run):
    th = run.thermo()[-1]
    kin = np.asarray(th["c_ke"] + th["c_rke"], float)
    tot = kin + np.asarray(th["PotEng"], float)
    return np.asarray(th["Step"]), kin, tot


def main():
    args = common.parse_args(__doc__.split("\n")[0], extra_args)
    if not have_granular():
        print("headtohead_granular: dem2d has no granular rod pair styles yet "
              f"({', '.join(NEEDED)}); nothing to compare. Skipping.")
        return 0
    quick = args.quick
    n = args.rods or (400 if quick else 4000)
    steps = args.steps or (200 if quick else 2000)
    esteps = args.energy_steps or (1000 if quick else 20000)
    reps = 1 if quick else args.reps
    rep = common.Report(NAME, "Head-to-head: granular rods, dem2d line/gran vs LAMMPS "
                        "body rounded/polygon", args,
                        "python benchmarks/headtohead_granular.py")
    with common.Workdir(args.keep) as work:
        rods = rodgen.random_rods(n, LENGTH, 0.3, thickness=THICK, seed=81)
        v, w = rodgen.thermal_velocities(n, T0, DENSITY * LENGTH, LENGTH, seed=82,
                                         exact=True)
        data_line = os.path.join(work.path, "data.line")
        data_body = os.path.join(work.path, "data.body")
        rodgen.write_data(data_line, rods, velocities=v, omega=w, density=DENSITY)
        inertia = write_body_data(data_body, rods, v, w)
        common.warm_dem2d(work.sub("warm"))
        tc, _ = dem2d_tc(work, data_line)
        dt = tc / 50
        meff = 0.5 * DENSITY * LENGTH
        c_n = GAMMA_N * meff
        c_t = 0.5 * c_n
        rep.add(f"Scene: {n} rods (`random_rods({n}, 5, 0.3)`, aspect ratio 5, thickness 1, "
                f"segments >= 1 apart), mass 5, T = {T0:g}; Kn = k_n = {KN:g}; dem2d t_c = "
                f"{tc:.5g}, dt = t_c/50 = {dt:.4g}. Frictional gas: dem2d gamma_n = "
                f"{GAMMA_N:g} (gamma_t = gamma_n/2), xmu = {XMU:g}; LAMMPS c_n = "
                f"gamma_n m_eff = {c_n:g} (m_eff = {meff:g}), c_t = {c_t:g}, mu = {XMU:g}, "
                "delta_ua 0.5, cut_inner 0.5, k_na = 0. Same centres, lengths and "
                "thickness in both data files.")
        rep.add()

        # ---- throughput ------------------------------------------------------
        variants = [
            ("dem2d line/gran/hooke", "dem2d",
             dem2d_script(data_line, f"pair_style line/gran/hooke {KN:g} NULL {GAMMA_N:g} "
                          f"NULL {XMU:g} 1", dt, steps, steps)),
            ("dem2d line/gran/hooke/history", "dem2d",
             dem2d_script(data_line, f"pair_style line/gran/hooke/history {KN:g} NULL "
                          f"{GAMMA_N:g} NULL {XMU:g} 1", dt, steps, steps)),
            ("LAMMPS body/rounded/polygon", "lammps",
             lammps_script(data_body, c_n, c_t, XMU, dt, steps, steps, inertia)),
        ]
        best = {}
        for _ in range(reps):
            for label, prog, text in variants:
                for k in (1, 2):
                    run = common.run_prog(prog, text, work.sub(f"speed_{prog}_{k}"),
                                          nprocs=k, name=f"in.{label.split()[-1].replace('/', '_')}")
                    t = run.loop_time
                    best[(label, k)] = min(best.get((label, k), t), t)
        rows = []
        lam = "LAMMPS body/rounded/polygon"
        for label, _, _ in variants:
            for k in (1, 2):
                rs = n * steps / best[(label, k)]
                rows.append([label, k, fmt(rs, 3),
                             "1x" if label == lam else
                             f"**{best[(lam, k)] / best[(label, k)]:.2f}x**"])
        rep.table(["program / model", "ranks", "rod-steps / s", "vs LAMMPS (same ranks)"],
                  rows, f"Throughput, frictional damped gas, {steps} steps, best of {reps} "
                  "(higher is better; issue 6 target: dem2d >= 1x LAMMPS on 1 and 2 ranks):")

        # ---- energy over time, no driving -------------------------------------
        thermo = max(esteps // 200, 1)
        nproc_e = 1 if quick else 2
        cases = [("elastic", 0.0, 0.0)] + ([] if quick else [("frictional, damped",
                                                               GAMMA_N, XMU)])
        series = {}
        rows = []
        for label, g, mu in cases:
            damp = 1 if g > 0 else 0
            for prog in ("dem2d", "lammps"):
                if prog == "dem2d":
                    text = dem2d_script(data_line, f"pair_style line/gran/hooke {KN:g} NULL "
                                        f"{g:g} NULL {mu:g} {damp}", dt, esteps, thermo)
                else:
                    text = lammps_script(data_body, g * meff, 0.5 * g * meff, mu, dt, esteps,
                                         thermo, inertia)
                run = common.run_prog(prog, text, work.sub(f"energy_{prog}_{label[:4]}"),
                                      nprocs=nproc_e)
                s, kin, tot = energy_series(run)
                series[(label, prog)] = (s, kin / kin[0], tot / tot[0])
                rise = float(np.max(np.diff(tot)) / tot[0]) if len(tot) > 1 else None
                rows.append([label, prog, f"{tot[-1] / tot[0]:.6g}",
                             f"{np.max(tot) / tot[0]:.6g}", f"{kin[-1] / kin[0]:.6g}",
                             fmt(rise, 2)])
        if not quick:
            # is LAMMPS's gain a timestep artefact? the elastic gas again at dt/4
            # over the same simulated time
            text = lammps_script(data_body, 0.0, 0.0, 0.0, dt / 4, 4 * esteps, 4 * thermo,
                                 inertia)
            run = common.run_prog("lammps", text, work.sub("energy_lammps_dt4"),
                                  nprocs=nproc_e)
            s, kin, tot = energy_series(run)
            series[("elastic", "lammps dt/4")] = (s / 4, kin / kin[0], tot / tot[0])
            rise = float(np.max(np.diff(tot)) / tot[0]) if len(tot) > 1 else None
            rows.append(["elastic, dt/4", "lammps", f"{tot[-1] / tot[0]:.6g}",
                         f"{np.max(tot) / tot[0]:.6g}", f"{kin[-1] / kin[0]:.6g}",
                         fmt(rise, 2)])
        t_end = esteps * dt
        rep.table(["gas", "program", "E(end)/E(0)", "max E(t)/E(0)",
                   "E_kin(end)/E_kin(0)", "largest rise between outputs / E(0)"], rows,
                  f"Energy with no driving, {esteps} steps (t = {t_end:.3g} = "
                  f"{esteps / 50:.0f} t_c), {nproc_e} rank(s), thermo every {thermo} steps. "
                  "E = ke + rotational ke + pe; E_kin without pe (LAMMPS's body pe is "
                  "not the full elastic energy of a contact in progress, so E_kin is the "
                  "cleaner LAMMPS measure in a dilute gas):")

        plt = common.pyplot()
        fig, axes = plt.subplots(1, len(cases), figsize=(5 * len(cases), 3.8), squeeze=False)
        for ax, (label, _, _) in zip(axes[0], cases):
            names = {"dem2d": "dem2d line/gran/hooke",
                     "lammps": "LAMMPS body/rounded/polygon",
                     "lammps dt/4": "LAMMPS body/rounded/polygon, dt/4"}
            for prog, style in (("dem2d", "-"), ("lammps", "--"), ("lammps dt/4", ":")):
                if (label, prog) not in series:
                    continue
                s, _, tot = series[(label, prog)]
                ax.plot(s * dt, tot, style, label=names[prog])
            ax.set_xlabel("time")
            ax.set_ylabel("E(t) / E(0)")
            ax.set_title(f"{n} rods, {label}, no driving")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(rep.png, dpi=120)
        rep.image("energy over time")
    rep.save()
    return 0


if __name__ == "__main__":
    sys.exit(main())
