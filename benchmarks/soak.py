"""Soak test (issue 7): a dense frictional scene with walls runs 10^5 steps,
writing a restart every 10^4 steps; at every restart the rod count is intact,
nothing is NaN, and a fresh process that reads the restart reports the same
energy and rod count as the run that wrote it.  Not part of the test suite.

    python benchmarks/soak.py [--quick] [--steps N] [--every M] [--rods N]
"""

import os

import h5py
import numpy as np

from common import Report, Workdir, parse_args, read_thermo, run_prog

# the model and output, defined again after read_restart (as in LAMMPS)
MODEL = """pair_style line/gran/hooke/history 1.0e4 NULL 50.0 NULL 0.5 1
pair_coeff * * 1.0 1.0
fix 1 all nve/line
fix 2 all gravity 1.0 vector 0 -1 0
fix 3 all wall/gran hooke/history 1.0e4 NULL 50.0 NULL 0.5 1 xplane 0 {L}
fix 4 all wall/gran hooke/history 1.0e4 NULL 50.0 NULL 0.5 1 yplane 0 {L}
compute rot all erotate/asphere
thermo_style custom step atoms ke c_rot pe
thermo_modify norm no format float %.16g
"""
SCENE = """units lj
dimension 2
atom_style line
boundary f f p
region box block 0 {L} 0 {L} -0.5 0.5
create_box 1 box
create_lines {n} type 1 length 5.0 thickness 1.0 density 1.0 region box seed 77
""" + MODEL + """thermo {every}
timestep 0.0015
"""
SEGMENT = "run {every}\nwrite_restart soak.{k}.h5\n"
CHECK = "read_restart soak.{k}.h5\n" + MODEL + "run 0\n"


def main():
    args = parse_args(__doc__, lambda ap: (
        ap.add_argument("--steps", type=int, default=100000),
        ap.add_argument("--every", type=int, default=10000),
        ap.add_argument("--rods", type=int, default=2000)))
    if args.quick:
        args.steps, args.every, args.rods = 2000, 500, 300
    side = int(np.sqrt(args.rods * 5.0 / 0.35))      # area fraction 0.35
    rep = Report("soak", "Soak: dense frictional rods with walls and restarts",
                 args, "python benchmarks/soak.py")
    nseg = args.steps // args.every
    with Workdir(args.keep) as wd:
        work = wd.sub("soak")
        script = SCENE.format(L=side, n=args.rods, every=args.every) + "".join(
            SEGMENT.format(every=args.every, k=k) for k in range(1, nseg + 1))
        main_run = run_prog("dem2d", script, work, nprocs=2, name="in.soak")
        blocks = read_thermo(main_run.log)
        rows, ok = [], True
        for k in range(1, nseg + 1):
            last = blocks[k - 1]
            step = int(last["Step"][-1])
            e_main = last["KinEng"][-1] + last["c_rot"][-1] + last["PotEng"][-1]
            with h5py.File(os.path.join(work, f"soak.{k}.h5")) as fh:
                count = int(fh.attrs["natoms"])
                finite = all(bool(np.isfinite(fh[f"atoms/{name}"][()]).all())
                             for name in ("x", "v", "theta", "omega", "f", "torque"))
            check = run_prog("dem2d", CHECK.format(k=k, L=side), work, nprocs=1,
                             name=f"in.check{k}")
            c = read_thermo(check.log)[-1]
            e_read = c["KinEng"][-1] + c["c_rot"][-1] + c["PotEng"][-1]
            rel = abs(e_read - e_main) / max(abs(e_main), 1e-300)
            good = count == args.rods and finite and int(c["Atoms"][-1]) == args.rods \
                and rel < 1e-9
            ok &= good
            rows.append([step, count, int(c["Atoms"][-1]), "yes" if finite else "NO",
                         f"{e_main:.10g}", f"{rel:.1e}", "ok" if good else "FAIL"])
        rep.table(["step", "rods in restart", "rods after read_restart", "finite",
                   "E = ke + erotate + pe (writer)", "rel. diff after read (1 rank)",
                   "status"], rows,
                  caption=f"{args.rods} rods, {args.steps} steps on 2 ranks, a restart "
                          f"every {args.every} steps, each read back on 1 rank:")
        rep.add(f"Result: {'all restarts consistent' if ok else 'INCONSISTENT'}; "
                f"wall time of the soak run {main_run.wall:.0f} s.")
    rep.save()
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
