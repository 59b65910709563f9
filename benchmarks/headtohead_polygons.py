#!/usr/bin/env python3
"""Rigid polygons: dem2d ``fix rigid/small`` + ``pair line/gran/*`` against
LAMMPS ``body rounded/polygon``, the same triangles and squares.

Scene: ``tests/rigid_scenes.polygon_gas`` (alternating triangles and squares
of side 3, random centres and angles, periodic), rods of thickness 0.5 and
line density 1 (a triangle has mass 9, a square 12), random rod velocities
(``speed`` 2) that each body averages into its vcm and angular momentum.

* dem2d: ``atom_style line``, one molecule per polygon, ``fix rigid/small
  molecule``, ``neigh_modify exclude molecule/intra all``, ``pair_style
  line/gran/hooke Kn 0 gamma_n gamma_t xmu 1`` (or ``hooke/history``);
* LAMMPS: ``atom_style body rounded/polygon 1 4``, each polygon one body (its
  vertices, rounded diameter 0.5, dem2d's mass and Izz; ixx = iyy = Izz/2),
  ``pair_style body/rounded/polygon c_n c_t mu 0.5 0.5``, ``pair_coeff * * Kn
  0``, ``fix nve/body``.  c_n = gamma_n m_eff with m_eff = 1.5 (two rods of
  mass 3, dem2d's pair m_eff), c_t = c_n/2.

Measured: rod-steps/s of the frictional damped gas (``Loop time``, 1 rank)
and E(t)/E(0) of the elastic gas and of the damped frictional gas with no
driving (E = kinetic energy of the bodies + pe; for LAMMPS the rotational part
is L_z^2/(2 Izz) from the angular momenta).

    python benchmarks/headtohead_polygons.py [--quick]
"""

import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "tests"))
import common  # noqa: E402
from common import fmt  # noqa: E402

import numpy as np  # noqa: E402
from rigid_scenes import mass_properties, polygon_gas  # noqa: E402
from scenes import data_sections  # noqa: E402

NAME = "headtohead_polygons"
SIDE, THICK = 3.0, 0.5
KN, GAMMA_N, XMU = 2500.0, 20.0, 0.5


def extra_args(ap):
    ap.add_argument("--bodies", type=int, default=None, help="default 400")
    ap.add_argument("--steps", type=int, default=None, help="default 4000")


def write_body_data(path, line_data, box):
    """The polygons of a line data file as LAMMPS rounded/polygon bodies."""
    s = data_sections(line_data)
    a, ln = s["Atoms"], s["Lines"]
    props = mass_properties(line_data)
    mol = a[:, 1].astype(int)
    L = box
    ends = ln[:, 1:3] + a[:, 8:10] * L        # end1, unwrapped
    g = "%.17g"
    out = ["LAMMPS data file: rigid polygons as rounded/polygon bodies (dem2d benchmarks)",
           "", f"{len(props)} atoms", f"{len(props)} bodies", "2 atom types", "",
           f"0 {g % L} xlo xhi", f"0 {g % L} ylo yhi", "-0.5 0.5 zlo zhi", "",
           "Atoms # body", ""]
    bodies, vel, izz = [], [], {}
    for b, m in enumerate(sorted(props)):
        p = props[m]
        k = np.flatnonzero(mol == m)
        xc = p["xcm"]
        img = np.floor(xc / L)
        xw = xc - img * L
        nv = len(k)
        out.append(f"{b + 1} {1 if nv == 3 else 2} 1 {g % p['mass']} {g % xw[0]} "
                   f"{g % xw[1]} 0 {int(img[0])} {int(img[1])} 0")
        verts = ends[k] - xc
        i = p["izz"]
        izz[nv] = i
        bodies.append(f"{b + 1} 1 {6 + 3 * nv + 1}\n{nv}\n"
                      f"{g % (i / 2)} {g % (i / 2)} {g % i} 0 0 0\n"
                      + " ".join(f"{g % x} {g % y} 0" for x, y in verts) + f"\n{g % THICK}")
        vel.append(f"{b + 1} {g % p['vcm'][0]} {g % p['vcm'][1]} 0 0 0 {g % p['lz']}")
    out += ["", "Bodies", ""] + bodies + ["", "Velocities", ""] + vel
    with open(path, "w") as fh:
        fh.write("\n".join(out) + "\n")
    return izz


def dem2d_script(data, pair, dt, steps, thermo):
    return "\n".join([
        "units lj", "dimension 2", "atom_style line", "boundary p p p",
        f"read_data {data}", pair, f"pair_coeff * * {THICK:g} {THICK:g}",
        "neighbor 0.3 bin", "neigh_modify delay 0 every 1 check yes",
        "neigh_modify exclude molecule/intra all", "comm_modify vel yes",
        "fix 1 all rigid/small molecule",
        "compute ke all ke", "compute rke all erotate/asphere",
        "thermo_style custom step c_ke c_rke pe",
        "thermo_modify norm no format float %.16g",
        f"thermo {thermo}", f"timestep {dt:.17g}", f"run {steps}", ""])


def lammps_script(data, c_n, c_t, mu, dt, steps, thermo, izz):
    return "\n".join([
        "units lj", "dimension 2", "atom_style body rounded/polygon 1 4",
        "atom_modify map array", "boundary p p p", f"read_data {data}",
        f"pair_style body/rounded/polygon {c_n:g} {c_t:g} {mu:g} 0.5 0.5",
        f"pair_coeff * * {KN:g} 0", "comm_modify vel yes",
        "neighbor 0.5 bin", "neigh_modify every 1 delay 0 check yes",
        "fix 1 all nve/body", "fix 2 all enforce2d",
        "compute ke all ke", "compute pa all property/atom angmomz",
        f"variable er atom 0.5*c_pa*c_pa/((type==1)*{izz[3]:.17g}+(type==2)*{izz[4]:.17g})",
        "compute rke all reduce sum v_er",
        "thermo_style custom step c_ke c_rke pe",
        "thermo_modify norm no format float %.16g",
        f"thermo {thermo}", f"timestep {dt:.17g}", f"run {steps}", ""])


def energy(run):
    th = run.thermo()[-1]
    return np.asarray(th["c_ke"] + th["c_rke"] + th["PotEng"], float)


def main():
    args = common.parse_args(__doc__.split("\n")[0], extra_args)
    nb = args.bodies or (100 if args.quick else 400)
    steps = args.steps or (500 if args.quick else 4000)
    box = float(np.sqrt(nb * 40.0))           # area fraction ~0.3 of the discs
    rep = common.Report(NAME, "Head-to-head: rigid polygons, dem2d fix rigid/small + "
                        "line/gran vs LAMMPS body rounded/polygon", args,
                        "python benchmarks/headtohead_polygons.py")
    with common.Workdir(args.keep) as work:
        data_line = os.path.join(work.path, "data.line")
        data_body = os.path.join(work.path, "data.body")
        polygon_gas(data_line, nbody=nb, side=SIDE, box=box, speed=2.0, gap=0.6, seed=5)
        izz = write_body_data(data_body, data_line, box)
        nrod = len(data_sections(data_line)["Atoms"])
        common.warm_dem2d(work.sub("warm"))
        probe = common.run_prog("dem2d", dem2d_script(data_line, f"pair_style line/gran/hooke "
                                                      f"{KN:g} NULL 0 NULL 0 0", 1e-4, 0, 1),
                                work.sub("tc"))
        tc = float(re.search(r"t_c = ([0-9.eE+-]+[0-9])", probe.stdout).group(1))
        dt = tc / 50
        c_n = GAMMA_N * 1.5
        rep.add(f"Scene: {nb} bodies (triangles and squares of side {SIDE:g}, {nrod} rods of "
                f"thickness {THICK:g}), box {box:.4g}^2 periodic; Kn = {KN:g}, dt = t_c/50 = "
                f"{dt:.4g} (dem2d's t_c = {tc:.4g}); damped frictional gas gamma_n = "
                f"{GAMMA_N:g}, xmu = {XMU:g} (LAMMPS c_n = {c_n:g}, c_t = {c_n / 2:g}, "
                f"mu = {XMU:g}); {steps} steps, 1 rank.")
        rep.add()
        runs = {
            ("elastic", "dem2d"): ("dem2d", dem2d_script(
                data_line, f"pair_style line/gran/hooke {KN:g} NULL 0 NULL 0 0", dt, steps,
                steps // 40)),
            ("elastic", "LAMMPS"): ("lammps", lammps_script(data_body, 0, 0, 0, dt, steps,
                                                            steps // 40, izz)),
            ("frictional, damped", "dem2d"): ("dem2d", dem2d_script(
                data_line, f"pair_style line/gran/hooke/history {KN:g} NULL {GAMMA_N:g} NULL "
                f"{XMU:g} 1", dt, steps, steps // 40)),
            ("frictional, damped", "LAMMPS"): ("lammps", lammps_script(
                data_body, c_n, c_n / 2, XMU, dt, steps, steps // 40, izz)),
        }
        rows, speed = [], []
        for (gas, prog), (exe, text) in runs.items():
            run = common.run_prog(exe, text, work.sub(f"{gas[:4]}_{exe}"))
            e = energy(run)
            rows.append([gas, prog, fmt(e[-1] / e[0], 6), fmt(e.max() / e[0], 6),
                         fmt(np.diff(e).max() / e[0], 2)])
            if gas != "elastic":
                speed.append([prog, fmt(nrod * steps / run.loop_time)])
        rep.table(["program", "rod-steps / s (frictional damped gas)"], speed)
        rep.add()
        rep.table(["gas", "program", "E(end)/E(0)", "max E(t)/E(0)",
                   "largest rise between outputs / E(0)"], rows)
        rep.save()
    return 0


if __name__ == "__main__":
    sys.exit(main())
