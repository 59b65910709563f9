#!/usr/bin/env python3
"""Energy drift of an elastic granular gas against the timestep (dt/t_c).

dem2d: 100 elastic frictionless rods (length 5, thickness 1, mass 5,
``random_rods(100, 5, 0.3)``, T = 10, periodic), ``line/gran/hooke`` and
``line/gran/hertz/history`` (the Kn of benchmarks/stability.py), 10^4 steps
at dt = t_c/k with t_c the contact time dem2d prints (the end-on-end contact
of two rods, m_eff = m/8); the collinear t_c = pi/sqrt(Kn/(m/2)) of two rods
meeting end to end along their axis is 2 t_c (hooke).  LAMMPS:
``pair_style gran/hooke`` discs of the same mass and diameter (100 discs,
area fraction 0.3, T = 10, 2d), at the same dt/t_c with LAMMPS's binary t_c
= pi/sqrt(Kn/(m/2)).

Measured for both: E = ke + erotate + elastic energy (dem2d's pe; for
LAMMPS, whose granular styles tally no energy, sum Kn (d - r)^2 / 2 over the
touching pairs of a compute pair/local dump), max |E(t) - E(0)| / K(0) over
the run and the end value (E_end - E0)/K0.

    python benchmarks/drift_granular.py [--quick]
"""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
from common import fmt  # noqa: E402
import stability as st  # noqa: E402

import numpy as np  # noqa: E402
from tools import rodgen  # noqa: E402

NAME = "drift_granular"
N = 100
T = 10.0
MASS = 5.0
FRACTIONS = (10, 20, 50, 100, 200)


def lammps_discs(work, dt, steps, thermo):
    """max |E(t) - E(0)| / K(0) and (E_end - E0)/K0 of the disc gas; E = ke +
    the elastic energy sum Kn (d - r)^2 / 2 of the touching pairs (from a dump
    of compute pair/local: LAMMPS's granular styles tally no energy)."""
    d = work.sub(f"lammps_{dt:.6g}")
    side = math.sqrt(N * math.pi * 0.25 / 0.3)
    text = "\n".join([
        "units lj", "dimension 2", "atom_style sphere", "boundary p p p",
        f"region box block 0 {side:.10g} 0 {side:.10g} -0.5 0.5",
        "create_box 1 box",
        f"create_atoms 1 random {N} 4711 NULL overlap 1.05 maxtry 1000",
        "set type 1 diameter 1.0", f"set type 1 mass {MASS:g}",
        f"velocity all create {T:g} 4712 loop geom",
        f"pair_style gran/hooke {st.KN['hooke']:g} NULL 0.0 NULL 0.0 0",
        "pair_coeff * *", "neighbor 0.5 bin", "neigh_modify delay 0 every 1 check yes",
        "comm_modify vel yes", "fix 1 all nve/sphere", "fix 2 all enforce2d",
        "compute ke all ke", "compute pl all pair/local dist",
        f"dump dl all local {thermo} dump.local c_pl",
        "thermo_style custom step c_ke",
        "thermo_modify norm no format float %.16g", f"thermo {thermo}",
        f"timestep {dt:.17g}", f"run {steps}", ""])
    run = common.run_prog("lammps", text, d, check=False, name="in.discs")
    blocks = run.thermo() if run.ok else []
    if not blocks:
        return None, None
    ke = np.asarray(blocks[-1]["c_ke"], float)
    pe = []
    with open(os.path.join(d, "dump.local")) as fh:
        lines = fh.read().splitlines()
    k = 0
    while k < len(lines):
        if lines[k].startswith("ITEM: NUMBER OF ENTRIES"):
            n = int(lines[k + 1])
            while not lines[k].startswith("ITEM: ENTRIES"):
                k += 1
            r = np.array([float(w.split()[-1]) for w in lines[k + 1:k + 1 + n]])
            r = r[r < 1.0]
            pe.append(0.5 * st.KN["hooke"] * float(np.sum((1.0 - r) ** 2)))
            k += 1 + n
        else:
            k += 1
    e = ke + np.asarray(pe[:len(ke)])
    return float(np.max(np.abs(e - e[0])) / ke[0]), float((e[-1] - e[0]) / ke[0])


def main():
    args = common.parse_args(__doc__.split("\n")[0])
    steps = 2000 if args.quick else 10000
    thermo = steps // 200
    rep = common.Report(NAME, "Energy drift of an elastic granular gas against dt/t_c",
                        args, "python benchmarks/drift_granular.py")
    lmp = common.lmp_path()
    with common.Workdir(args.keep) as work:
        common.warm_dem2d(work.sub("warm"))
        data = os.path.join(work.path, "data.gas")
        st.scene_from(data, rodgen.random_rods(N, 5.0, 0.3, thickness=1.0, seed=51), T,
                      seed=52)
        tc_lmp = math.pi / math.sqrt(st.KN["hooke"] / (MASS / 2))
        rows = []
        for model in ("hooke", "hertz/history"):
            tc = st.dem2d_tc(work, model, 5.0)
            for k in FRACTIONS:
                dt = tc / k
                c = st.Case("dem2d", st.script(data, st.gran_pair(model), dt, steps,
                                               thermo=thermo),
                            work.sub(f"{model.replace('/', '_')}_{k}"))
                row = [model, f"t_c/{k}", f"{2 * k if model == 'hooke' else '-'}",
                       fmt(dt, 3), c.outcome(), fmt(c.drift(), 2), fmt(c.final_drift(), 2)]
                if model == "hooke" and lmp:
                    lmax, lend = lammps_discs(work, tc_lmp / k, steps, thermo)
                    row += [fmt(lmax, 2), fmt(lend, 2)]
                else:
                    row += ["-", "-"]
                rows.append(row)
                print(" | ".join(map(str, row)), flush=True)
        rep.add(f"Scene: {N} elastic frictionless rods (`random_rods({N}, 5, 0.3, "
                f"seed=51)`, thickness 1, mass {MASS:g}, T = {T:g}, periodic), {steps} "
                "steps; LAMMPS: gran/hooke discs (diameter 1, mass 5, area fraction "
                "0.3, T = 10) at the same dt/t_c with t_c = pi/sqrt(Kn/(m/2)) = "
                f"{tc_lmp:.5g}. dem2d's t_c is the printed one (rod ends, m/8).")
        rep.add()
        rep.table(["law", "dt (dem2d t_c)", "= collinear t_c /", "dt", "outcome",
                   "dem2d max |E-E0|/K0", "dem2d (E_end-E0)/K0",
                   "LAMMPS discs max |E-E0|/K0", "LAMMPS discs (E_end-E0)/K0"], rows,
                  "Energy drift over the run:")
    rep.save()


if __name__ == "__main__":
    main()
