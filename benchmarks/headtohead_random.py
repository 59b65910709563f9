#!/usr/bin/env python3
"""dem2d against LAMMPS on line/lj scenes dem2d was not tuned on.

Scenes from ``tools/rodgen.random_rods`` (random sequential addition, rod
length 5, ``pair_style line/lj 7.5``, ``pair_coeff * * 1 1 1 1 2.5``, NVE,
T = 0.5), with seeds, packings, skins and timesteps other than those of the
head-to-head scene (``headtohead_linelj.py``) the kernels were tuned on:

* A: 4000 rods, seed 101, 0.1 rods per unit area (segments >= 0.8 apart),
  skin 0.4, dt 0.0015;
* B: 4000 rods, seed 202, 0.07 rods per unit area (segments >= 1 apart),
  skin 0.25, dt 0.0025;
* C: 40,000 rods, seed 303, as B but skin 0.3, dt 0.002.

Measured, in one run, interleaved (LAMMPS 1 rank, LAMMPS 2 ranks, dem2d 1,
dem2d 2, repeated ``--reps`` times; the best of each is kept):
* steps/s from the ``Loop time`` line, the ratio dem2d / LAMMPS and the 2-rank
  speed-up of each program;
* the timer breakdown per step (``Neigh`` + ``Comm``: the per-step overhead,
  ``Pair``), 1 rank, from the same runs;
* MPI messages per step and rank on 2 ranks (the difference between a long and
  a short run, so set-up is not counted): LAMMPS through PMPI wrappers
  (``_mpicount.c``, compiled with the environment's ``mpicc`` and preloaded),
  dem2d through counting mpi4py communicators (``_msgcount.py``);
* the final total energy of dem2d against LAMMPS (the same trajectory);
* the cost per LJ term that exists: Pair time per step over the number of
  sub-particle pairs within the sub-cutoff (counted on the start scene), beside
  the time one term's floating-point operations take at this CPU's peak
  double-precision rate (clock x 2 FMA units x vector width x 2, from
  ``/proc/cpuinfo``: the limit no kernel can beat).

    python benchmarks/headtohead_random.py [--quick] [--reps R]
"""

import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
from common import fmt  # noqa: E402

from tools import rodgen  # noqa: E402

NAME = "headtohead_random"
HERE = os.path.dirname(os.path.abspath(__file__))
SECTION_RE = re.compile(r"^(Pair|Neigh|Comm|Modify|Output)\s*\|\s*\S+\s*\|\s*(\S+)", re.M)

# name, rods, seed, rods per unit area, segment gap, skin, dt, steps (full)
SCENES = [("A", 4000, 101, 0.1, 0.8, 0.4, 0.0015, 500),
          ("B", 4000, 202, 0.07, 1.0, 0.25, 0.0025, 500),
          ("C", 40000, 303, 0.07, 1.0, 0.3, 0.002, 100)]
QUICK = [("A", 1000, 101, 0.1, 0.8, 0.4, 0.0015, 100),
         ("C", 4000, 303, 0.07, 1.0, 0.3, 0.002, 50)]


def extra_args(ap):
    ap.add_argument("--reps", type=int, default=3, help="interleaved repetitions, best kept")


def write_scene(path, n, seed, density, gap):
    rods = rodgen.random_rods(n, 5.0, density * 5.0 * gap, thickness=gap, seed=seed)
    v, w = rodgen.thermal_velocities(n, 0.5, rods["length"], rods["length"], seed=seed + 1)
    rodgen.write_data(path, rods, velocities=v, omega=w)


def sections(stdout):
    """Seconds per timer section (avg over ranks) of the last run in stdout."""
    out = {}
    for name, avg in SECTION_RE.findall(stdout):
        out[name] = float(avg)
    return out


def mpicount_lib(work):
    """The PMPI counting library for LAMMPS, or None without mpicc."""
    mpicc = os.path.join(os.path.dirname(sys.executable), "mpicc")
    lib = os.path.join(work, "libmpicount.so")
    try:
        subprocess.run([mpicc, "-shared", "-fPIC", "-O2", "-o", lib,
                        os.path.join(HERE, "_mpicount.c")], check=True,
                       capture_output=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return lib


def read_counts(prefix, nprocs):
    """Messages per rank: (point-to-point, collective), averaged over ranks."""
    p2p = coll = 0
    for r in range(nprocs):
        vals = dict(line.split() for line in open(f"{prefix}.{r}"))
        p2p += int(vals.get("point-to-point", 0)) + sum(
            int(vals.get(k, 0)) for k in ("send", "isend", "sendrecv"))
        coll += int(vals.get("collective", 0)) + sum(
            int(vals.get(k, 0)) for k in ("allreduce", "other_collective"))
    return p2p / nprocs, coll / nprocs


FLOPS_PER_TERM = 18      # dx, dy, r^2, 1/r^2, r^-6, the force factor, fx, fy, 4 sums


def terms_within_subcutoff(data, skin):
    """Sub-particle pairs closer than the sub-cutoff, over all rod pairs (the
    terms LAMMPS's sum and dem2d's have), at the scene's start."""
    import numpy as np
    from mpi4py import MPI
    from dem2d import styles  # noqa: F401
    from dem2d.simulation import Simulation
    sim = Simulation(world=MPI.COMM_SELF, screen=None, logname=None)
    for line in common.lj_script(data, 0, skin=skin).splitlines():
        if line.strip():
            sim.input.one(line)
    atom, nb, pair = sim.atom, sim.neighbor, sim.force.pair
    dnum, dfirst, _, _, sx, sy = pair._subparticles(atom.nall)
    i = np.repeat(np.arange(atom.nlocal), nb.numneigh[:atom.nlocal])
    j = np.concatenate([nb.neigh[f:f + c] for f, c in
                        zip(nb.firstneigh[:atom.nlocal], nb.numneigh[:atom.nlocal])])
    near = np.hypot(*(atom.x[i] - atom.x[j]).T) < pair.cut[1, 1]
    i, j = i[near], j[near]
    n = 0
    for ka in range(int(dnum.max())):
        for kb in range(int(dnum.max())):
            ok = (ka < dnum[i]) & (kb < dnum[j])
            a, b = dfirst[i[ok]] + ka, dfirst[j[ok]] + kb
            n += int(np.count_nonzero((sx[a] - sx[b]) ** 2 + (sy[a] - sy[b]) ** 2
                                      < pair.cutsubsq[1, 1]))
    sim.close()
    return n


def peak_flops():
    """(GFLOP/s, how it was found) of one core at this CPU's nominal clock."""
    ghz, width = None, 1
    with open("/proc/cpuinfo") as fh:
        text = fh.read()
    m = re.search(r"model name.*@ *([0-9.]+)GHz", text) or \
        re.search(r"cpu MHz\s*:\s*([0-9.]+)", text)
    if m:
        ghz = float(m.group(1)) / (1000.0 if "MHz" in m.group(0) else 1.0)
    flags = re.search(r"^flags\s*:(.*)$", text, re.M)
    flags = flags.group(1).split() if flags else []
    width = 8 if "avx512f" in flags else 4 if "avx" in flags else 2
    if ghz is None:
        return None, "clock unknown"
    return ghz * 2 * width * 2, f"{ghz} GHz x 2 FMA x {width} doubles x 2"


def count_messages(work, data, skin, dt, steps, lib):
    """Messages per step and rank on 2 ranks for LAMMPS and dem2d."""
    out = {}
    for prog in ("lammps", "dem2d"):
        got = []
        for n in (steps // 4, steps // 4 + steps):
            d = work.sub(f"msg_{prog}_{n}")
            prefix = os.path.join(d, "count")
            script = common.lj_script(data, n, dt=dt, skin=skin)
            if prog == "lammps":
                if lib is None:
                    break
                common.run_prog("lammps", script, d, nprocs=2,
                                args=("-screen", "none"),
                                env={"MPICOUNT_OUT": prefix, "LD_PRELOAD": lib})
            else:
                wrapper = [sys.executable, os.path.join(HERE, "_msgcount.py"), prefix]
                cmd = [common.mpirun_path(), "-np", "2"] + wrapper + \
                    ["-in", "in.dem2d", "-log", "none", "-screen", "none"]
                with open(os.path.join(d, "in.dem2d"), "w") as fh:
                    fh.write(script)
                subprocess.run(cmd, cwd=d, check=True, env=common.base_env(),
                               capture_output=True)
            got.append(read_counts(prefix, 2))
        if len(got) == 2:
            out[prog] = tuple((b - a) / steps for a, b in zip(*got))
    return out


def main():
    args = common.parse_args(__doc__.split("\n")[0], extra_args)
    scenes = QUICK if args.quick else SCENES
    reps = 1 if args.quick and args.reps == 3 else args.reps
    rep = common.Report(NAME, "Head-to-head on scenes dem2d was not tuned on: line/lj",
                        args, "python benchmarks/headtohead_random.py")
    rep.add("Scenes (`tools/rodgen.random_rods`, length 5, T = 0.5, `pair_style line/lj "
            "7.5`, `pair_coeff * * 1.0 1.0 1.0 1.0 2.5`, `fix nve/line`, "
            "`neigh_modify delay 0 every 1 check yes`, thermo at the first and last "
            f"step only), best of {reps} interleaved runs of each program and rank count:")
    rep.add()
    rep.table(["scene", "rods", "seed", "rods / area", "segments apart >=", "skin", "dt",
               "steps"], [list(s) for s in scenes])
    with common.Workdir(args.keep) as work:
        common.warm_dem2d(work.sub("warm"))
        lib = mpicount_lib(work.path)
        speed, secs, energy = [], [], []
        msgs, cost = [], []
        peak, how = peak_flops()
        for name, n, seed, density, gap, skin, dt, steps in scenes:
            data = os.path.join(work.path, f"data.{name}")
            write_scene(data, n, seed, density, gap)
            nterms = terms_within_subcutoff(data, skin)
            script = common.lj_script(data, steps, dt=dt, skin=skin)
            best, split, etot = {}, {}, {}
            for _ in range(reps):
                for prog in ("lammps", "dem2d"):
                    for np_ in (1, 2):
                        run = common.run_prog(prog, script, work.sub(f"{name}_{prog}_{np_}"),
                                              nprocs=np_)
                        key = (prog, np_)
                        if key not in best or run.loop_time < best[key]:
                            best[key] = run.loop_time
                            split[key] = sections(run.stdout)
                        etot[key] = float(run.thermo()[-1]["TotEng"][-1])
            for np_ in (1, 2):
                lam, dem = steps / best[("lammps", np_)], steps / best[("dem2d", np_)]
                speed.append([name, n, np_, fmt(lam, 4), fmt(dem, 4),
                              f"**{dem / lam:.2f}x**"])
            for prog in ("lammps", "dem2d"):
                s = split[(prog, 1)]
                per = {k: 1e3 * s.get(k, 0.0) / steps for k in ("Pair", "Neigh", "Comm")}
                cost.append([name, prog, nterms, fmt(per["Pair"] * 1e6 / nterms, 3),
                             fmt(FLOPS_PER_TERM / peak, 2) if peak else "?"])
                secs.append([name, prog, fmt(per["Pair"]), fmt(per["Neigh"]),
                             fmt(per["Comm"]), fmt(per["Neigh"] + per["Comm"]),
                             fmt(best[(prog, 1)] / best[(prog, 2)], 3)])
            e_ref = etot[("lammps", 1)]
            energy.append([name] + [fmt(abs(etot[(p, k)] - e_ref) / abs(e_ref), 2)
                                    for p, k in (("lammps", 2), ("dem2d", 1),
                                                 ("dem2d", 2))])
            counts = count_messages(work, data, skin, dt, max(steps // 2, 40), lib)
            for prog, (p2p, coll) in counts.items():
                msgs.append([name, prog, fmt(p2p, 3), fmt(coll, 3), fmt(p2p + coll, 3)])
        rep.table(["scene", "rods", "ranks", "LAMMPS steps/s", "dem2d steps/s",
                   "dem2d / LAMMPS"], speed, "Throughput (higher is better):")
        rep.table(["scene", "program", "Pair ms/step", "Neigh ms/step", "Comm ms/step",
                   "Neigh + Comm ms/step", "speed-up 2 ranks / 1"], secs,
                  "Where the time goes, 1 rank (timer breakdown of the best run, per "
                  "step), and the 2-rank speed-up:")
        rep.table(["scene", "program", "terms within the sub-cutoff", "Pair ns per term",
                   "ns per term at peak"], cost,
                  f"Cost per LJ term that exists, 1 rank (peak: {how} = "
                  f"{fmt(peak, 3) if peak else '?'} GFLOP/s per core, "
                  f"{FLOPS_PER_TERM} flops per term):")
        rep.table(["scene", "program", "point-to-point", "collective", "total"], msgs,
                  "MPI messages per step and rank, 2 ranks (sends and collective "
                  "calls; a long run minus a short one, divided by the extra steps):")
        rep.table(["scene", "LAMMPS 2 ranks", "dem2d 1 rank", "dem2d 2 ranks"], energy,
                  "Same trajectory: |TotEng - TotEng(LAMMPS 1 rank)| / |TotEng| at the "
                  "last step:")
    rep.save()


if __name__ == "__main__":
    main()
