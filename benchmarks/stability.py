#!/usr/bin/env python3
"""Numerical stability stress tests; each reports what happened as numbers.

line/lj rods (dem2d, and LAMMPS on the same script where affordable):
  lj_drift     energy drift over 10^5 steps, 100 rods, sub-cutoff 2.5 and 6
  lj_aspect    aspect ratios 1..100: drift at dt = 0.001 and the largest stable dt
  lj_dense     dense lattices of aligned rods, from loose to compressed
  lj_overlap   initial overlaps: coincident rods, X crossing, near-parallel, random
granular rods (dem2d, ``pair line/gran/*``; skipped with a message if absent):
  gran_dt      largest stable timestep as a fraction of t_c, Hooke and Hertz
  gran_drift   energy drift of an elastic gas over 10^5 steps at dt = t_c/50
  gran_aspect  aspect ratios 1..100, elastic gas
  gran_dense   dense packings near jamming, elastic and frictional
  gran_impact  high-speed impacts rod-rod and rod-wall: bounce, error or tunnel
  gran_overlap initial overlaps: overlapping pairs, crossing pair, rod behind a wall

"Stable" means: the run finished, no NaN, no crossing segments at the end, and
max_t |E(t) - E(0)| / E_kin(0) <= 1e-2 (E = ke + erotate + pe (+ wall energy),
totals).  Failures are reported as they are (no work-around here).

    python benchmarks/stability.py [--quick] [--only NAME[,NAME...]]
"""

import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
from common import fmt  # noqa: E402

import numpy as np  # noqa: E402
from tools import rodgen  # noqa: E402

NAME = "stability"
STABLE_TOL = 1e-2
TIMEOUT = 3600.0     # seconds; a run that exceeds it is reported as hung
STALL = 60.0         # seconds without new output (thermo every step or flushed)
SHORT = 600.0        # total time limit for the small overlap / impact scenes
ALL = ["lj_drift", "lj_aspect", "lj_dense", "lj_overlap", "gran_dt", "gran_drift",
       "gran_aspect", "gran_dense", "gran_impact", "gran_overlap"]
GRAN_STYLES = ("line/gran/hooke", "line/gran/hooke/history", "line/gran/hertz/history")

# granular parameters: thickness d = 1; Kn (Hooke) = 1e4 (force/distance), the
# Hertz Kn = 2e5 gives the same stiffness at 1% overlap (sqrt(0.01 R_eff) = 0.05);
# t_c is whatever dem2d reports at the start of a run (dem2d_tc)
KN = {"hooke": 1.0e4, "hooke/history": 1.0e4, "hertz/history": 2.0e5}


def extra_args(ap):
    ap.add_argument("--only", default=None, help="comma-separated subset of: "
                    + ", ".join(ALL))


def have_granular():
    from dem2d import registry, styles  # noqa: F401
    del styles
    have = set(registry.known("pair"))
    return all(s in have for s in GRAN_STYLES) and "wall/gran" in registry.known("fix")


# ---------------------------------------------------------------------------
# scenes and scripts
# ---------------------------------------------------------------------------

def write(path, box, x, theta, length, v=None, omega=None, temperature=None, seed=1):
    x = np.asarray(x, float)
    n = len(x)
    length = np.broadcast_to(np.asarray(length, float), (n,)).copy()
    rods = dict(box=box, x=x, theta=np.asarray(theta, float), length=length)
    if temperature:
        v, omega = rodgen.thermal_velocities(n, temperature, length, length, seed=seed,
                                             exact=n > 2)
    rodgen.write_data(path, rods, velocities=v, omega=omega)
    return n


def scene_from(path, rods, temperature, seed=1):
    return write(path, rods["box"], rods["x"], rods["theta"], rods["length"],
                 temperature=temperature, seed=seed)


ENDS = "id x y vx vy c_p[1] c_p[2] c_p[3] c_p[4]"


def script(data, pair, dt, steps, thermo=None, boundary="p p p", fixes=(), skin=0.5,
           ewall=None, dump=None, ends_min=False):
    thermo = thermo or max(steps // 100, 1)
    # c_ke (compute ke) is 1/2 sum m v^2 for any N; thermo "ke" derives from the
    # temperature, whose 2N - 2 degrees of freedom make it 0 for a single rod
    cols = "step c_ke c_rke pe etotal" + (f" f_{ewall}" if ewall else "")
    if ends_min:          # lowest rod end (y) at every output
        cols += " c_ylo[1] c_ylo[2]"
    lines = ["units lj", "dimension 2", "atom_style line", f"boundary {boundary}",
             f"read_data {data}", *pair,
             f"neighbor {skin} bin", "neigh_modify delay 0 every 1 check yes",
             "comm_modify vel yes",
             "fix 1 all nve/line", "fix 2 all enforce2d", *fixes,
             "compute ke all ke", "compute rke all erotate/asphere",
             "compute p all property/atom end1x end1y end2x end2y",
             *(["compute ylo all reduce min c_p[2] c_p[4]"] if ends_min else []),
             f"thermo_style custom {cols}",
             "thermo_modify norm no format float %.16g lost error flush yes",
             f"thermo {thermo}", f"timestep {dt:.17g}"]
    if dump:
        lines += [f"dump 1 all custom {steps} {dump} {ENDS}",
                  "dump_modify 1 sort id format float %.17g"]
    lines.append(f"run {steps}")
    return "\n".join(lines) + "\n"


def lj_pair(cutsub=2.5, length=5.0):
    return [f"pair_style line/lj {cutsub + length:g}",
            f"pair_coeff * * 1.0 1.0 1.0 1.0 {cutsub:g}"]


def gran_pair(model="hooke", kn=None, gamma=0.0, xmu=0.0, d=1.0):
    kn = KN.get(model, KN["hooke"]) if kn is None else kn
    style = model if model != "hooke" or xmu == 0 else "hooke/history"
    damp = 1 if gamma > 0 else 0
    return [f"pair_style line/gran/{style} {kn:g} NULL {gamma:g} NULL {xmu:g} {damp}",
            f"pair_coeff * * {d:g} {d:g}"]


_TC = {}


def dem2d_tc(work, model, length, wall=False):
    """t_c as dem2d reports it at the start of a run (pair, or fix wall/gran),
    for rods of this length and thickness 1 (a 2-rod ``run 0``; cached)."""
    key = (model, float(length), wall)
    if key not in _TC:
        d = work.sub(f"tc/{model.replace('/', '_')}_{length:g}_{int(wall)}")
        data = os.path.join(d, "data")
        side = 4.0 * length + 20.0
        write(data, (0.0, side, 0.0, side), [[side / 2, side / 4], [side / 2, 3 * side / 4]],
              [0.0, 0.0], length, v=np.zeros((2, 2)), omega=np.zeros(2))
        fixes = [wall_fix(model)] if wall else []
        run = common.run_prog("dem2d", script(data, gran_pair(model), 1e-4, 0,
                                              boundary="p f p" if wall else "p p p",
                                              fixes=fixes), d)
        label = "wall/gran" if wall else "pair line/gran"
        for line in run.stdout.splitlines():
            m = re.search(r"t_c = ([0-9.eE+-]+[0-9])", line)
            if m and label in line:
                _TC[key] = float(m.group(1))
                break
        else:
            raise RuntimeError(f"dem2d printed no t_c for {key}:\n{run.tail()}")
    return _TC[key]


def wall_fix(model="hooke"):
    return (f"fix w all wall/gran {model} {KN[model]:g} NULL 0 NULL 0 0 "
            "yplane 0 NULL")


def lattice_rods(nx, ny, length, gap, d=1.0, seed=0):
    """Staggered rows of nearly aligned rods whose stadiums (thickness d) are
    at least gap/2 apart (gap > 0), or all overlap by -gap (gap < 0, no jitter).
    Area fraction (l d per cell, as tests/scenes.jittered_rods) =
    l d / ((l + d + gap)(d + gap))."""
    cell_x = length + d + gap
    cell_y = d + gap
    rng = np.random.default_rng(seed)
    n = nx * ny
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    ix, iy = ix.ravel(), iy.ravel()
    j = max(gap, 0.0) / 8.0
    x = np.stack([(ix + 0.5 * (iy % 2) + 0.5) * cell_x + rng.uniform(-j, j, n),
                  (iy + 0.5) * cell_y + rng.uniform(-j, j, n)], axis=1)
    ang = j / (0.5 * length)
    theta = rng.uniform(-ang, ang, n) + np.where(rng.random(n) < 0.5, 0.0, np.pi)
    theta = np.where(theta > np.pi, theta - 2 * np.pi, theta)
    box = (0.0, nx * cell_x, 0.0, ny * cell_y)
    x[:, 0] %= box[1]
    return dict(box=box, x=x, theta=theta, length=np.full(n, float(length)))


def lattice_af(length, gap, d=1.0):
    return length * d / ((length + d + gap) * (d + gap))


# ---------------------------------------------------------------------------
# running and judging
# ---------------------------------------------------------------------------

ERR_RE = re.compile(r"^(ERROR.*|WARNING.*)$", re.M)


class Case:
    def __init__(self, prog, text, workdir, nprocs=1, ewall=None, dump=None,
                 timeout=None):
        run = common.run_prog(prog, text, workdir, nprocs=nprocs, check=False,
                              name=f"in.{prog}", timeout=timeout or TIMEOUT,
                              stall=STALL)
        self.run = run
        self.ok = run.ok
        out = run.stdout + "\n" + run.stderr
        errs = [m for m in ERR_RE.findall(out) if m.startswith("ERROR")]
        last = ""
        if run.stdout.strip():
            last = run.stdout.strip().splitlines()[-1].strip()
        if run.timed_out:
            self.error = (f"HUNG: killed after {run.reason_killed} "
                          f"(last output line: '{last[:60]}')")
        elif errs:
            self.error = errs[0]
        else:
            self.error = None if run.ok else (f"exit {run.returncode}: "
                                              + run.tail(3).replace("\n", " / "))
        self.warnings = sorted(set(m for m in ERR_RE.findall(out)
                                   if m.startswith("WARNING")))
        blocks = run.thermo() if os.path.exists(run.log) else []
        self.th = blocks[-1] if blocks else None
        self.E = None
        if self.th is not None and len(self.th.get("Step", [])):
            e = self.th["c_ke"] + self.th["c_rke"] + self.th["PotEng"]
            if ewall:
                e = e + self.th[f"f_{ewall}"]
            self.E = np.asarray(e, float)
            self.K0 = float(self.th["c_ke"][0] + self.th["c_rke"][0])
            self.steps = self.th["Step"]
        self.frame = None
        last = int(self.steps[-1]) if self.E is not None else None
        if dump and os.path.exists(dump) and run.ok:
            frames = common.read_dump(dump)
            # only the frame of the last step counts ("at end")
            if frames and max(frames) == last and max(frames) > 0:
                self.frame = frames[max(frames)]
        self.tc = None
        m = re.search(r"t_c = ([0-9.eE+-]+[0-9])", run.stdout)
        if m:
            self.tc = float(m.group(1))

    @property
    def finite(self):
        return self.E is not None and bool(np.all(np.isfinite(self.E)))

    def drift(self, norm=None):
        """max_t |E(t) - E(0)| / norm (default E_kin(0))."""
        if self.E is None or len(self.E) < 2:
            return None
        norm = norm or self.K0 or 1.0
        return float(np.max(np.abs(self.E - self.E[0])) / abs(norm))

    def final_drift(self, norm=None):
        if self.E is None or len(self.E) < 2:
            return None
        norm = norm or self.K0 or 1.0
        return float((self.E[-1] - self.E[0]) / abs(norm))

    def max_rise(self, norm=None):
        """Largest increase of E from one thermo output to the next."""
        if self.E is None or len(self.E) < 2:
            return None
        norm = norm or self.K0 or 1.0
        return float(np.max(np.diff(self.E)) / abs(norm))

    def col(self, name):
        return common.dump_column(self.frame, name)

    def ends(self):
        f = self.frame
        e1 = np.stack([self.col("c_p[1]"), self.col("c_p[2]")], axis=1)
        e2 = np.stack([self.col("c_p[3]"), self.col("c_p[4]")], axis=1)
        b = f["box"]["bounds"]
        return e1, e2, (b[0, 1] - b[0, 0], b[1, 1] - b[1, 0])

    def crossings(self, periodic=(True, True)):
        """Pairs of segments that intersect in the final frame (None: no dump)."""
        if self.frame is None:
            return None
        e1, e2, box = self.ends()
        return count_crossings(e1, e2, box, periodic)

    def max_speed(self):
        if self.frame is None:
            return None
        return float(np.max(np.hypot(self.col("vx"), self.col("vy"))))

    def outcome(self):
        if not self.ok:
            return short(self.error)
        if not self.finite:
            return "ran, energy not finite"
        return "ran"


def short(msg, n=110):
    if msg is None:
        return "-"
    msg = msg.replace("|", "/")
    return msg if len(msg) <= n else msg[:n - 3] + "..."


def count_crossings(e1, e2, box, periodic=(True, True), chunk=400):
    n = len(e1)
    if n < 2:
        return 0
    c = 0.5 * (e1 + e2)
    h = 0.5 * (e2 - e1)
    reach = 2 * float(np.max(np.hypot(h[:, 0], h[:, 1])))
    total = 0
    for s in range(0, n, chunk):
        i = np.arange(s, min(s + chunk, n))
        d = c[None, :, :] - c[i, None, :]
        for k in (0, 1):
            if periodic[k]:
                d[..., k] -= box[k] * np.rint(d[..., k] / box[k])
        near = (np.hypot(d[..., 0], d[..., 1]) <= reach) & \
            (np.arange(n)[None, :] > i[:, None])
        a, b = np.nonzero(near)
        if not len(a):
            continue
        ia, jb = i[a], b
        cj = c[ia] + d[a, b]
        p1, q1 = c[ia] - h[ia], c[ia] + h[ia]
        p2, q2 = cj - h[jb], cj + h[jb]
        dist = rodgen.segment_distance(p1, q1, p2, q2)
        total += int(np.sum(dist <= 0.0))
    return total


def stable(case, tol=STABLE_TOL, periodic=(True, True)):
    if not case.ok or not case.finite:
        return False
    cr = case.crossings(periodic)
    if cr:
        return False
    d = case.drift()
    return d is not None and d <= tol


# ---------------------------------------------------------------------------
# line/lj tests
# ---------------------------------------------------------------------------

def ratio_cell(c, ref):
    if ref is None or c is ref:
        return ""
    a, b = c.drift(), ref.drift()
    if a is None or b is None or b == 0:
        return "-"
    return f"{a / b:.3g}x"


def lj_drift(rep, work, quick, programs):
    n = 100
    steps = 1000 if quick else 100000
    d = work.sub("lj_drift")
    data = os.path.join(d, "data")
    scene_from(data, rodgen.random_rods(n, 5.0, 0.3, thickness=1.0, seed=21), 0.5, seed=22)
    rows = []
    curves = {}
    for cutsub in (2.5, 6.0):
        res = {}
        progs = programs if (cutsub == 2.5 or not quick) else ["dem2d"]
        for prog in progs:
            case = Case(prog, script(data, lj_pair(cutsub), 0.001, steps,
                                     thermo=max(steps // 200, 1)),
                        work.sub(f"lj_drift/{prog}_{cutsub:g}"))
            res[prog] = case
            if case.E is not None:
                curves[(f"{prog} line/lj", cutsub)] = (case.steps,
                                                       (case.E - case.E[0]) / case.K0)
        for prog in progs:
            c = res[prog]
            slope = None
            if c.E is not None and len(c.E) > 2:
                slope = float(np.polyfit(c.steps, (c.E - c.E[0]) / c.K0, 1)[0]) * 1e5
            rows.append([f"{cutsub:g}", prog, c.outcome(), fmt(c.drift(), 2),
                         fmt(c.final_drift(), 2), fmt(slope, 2),
                         ratio_cell(c, res.get("lammps"))])
    rep.table(["cutsub", "program", "outcome", "max abs(E-E0)/K0", "(E_end-E0)/K0",
               "linear drift per 10^5 steps / K0", "dem2d / LAMMPS"], rows,
              f"**lj_drift**: {n} rods (`random_rods({n}, 5, 0.3)`, T = 0.5), "
              f"line/lj (cut = cutsub + 5), dt = 0.001, {steps} steps; K0 = initial "
              "ke + erotate. The unshifted sub-cutoff makes E jump at every crossing "
              "(a systematic drift when the number of pairs inside it changes); a "
              "larger sub-cutoff shrinks the jumps:")
    return curves


ASPECT_CUTSUB = 6.0


def lj_aspect(rep, work, quick, programs):
    ratios = [1, 100] if quick else [1, 2, 5, 10, 20, 50, 100]
    dts = [0.001, 0.01] if quick else [0.001, 0.002, 0.005, 0.01, 0.02]
    t_sim = 0.3 if quick else 10.0
    n = 200
    rows = []
    for ar in ratios:
        length = float(ar)
        rods = rodgen.random_rods(n, length, 0.15, thickness=1.0, seed=ar)
        d = work.sub(f"lj_aspect/{ar}")
        data = os.path.join(d, "data")
        scene_from(data, rods, 0.5, seed=ar + 1)
        nsub = int(length / 1.0) + 1
        largest = None
        first_bad = "-"
        drift_1 = None
        lam = "-"
        for dt in dts:
            steps = max(int(round(t_sim / dt)), 10)
            dump = os.path.join(d, f"dump.{dt:g}")
            case = Case("dem2d", script(data, lj_pair(ASPECT_CUTSUB, length), dt, steps,
                                        dump=dump),
                        work.sub(f"lj_aspect/{ar}/{dt:g}"), dump=dump)
            if dt == dts[0]:
                drift_1 = case.drift()
                if "lammps" in programs and ar <= 10:
                    dl = os.path.join(d, "dump.lmp")
                    lc = Case("lammps", script(data, lj_pair(ASPECT_CUTSUB, length), dt, steps,
                                               dump=dl),
                              work.sub(f"lj_aspect/{ar}/lmp"), dump=dl)
                    lam = fmt(lc.drift(), 2) if lc.ok else short(lc.error, 40)
            if stable(case) and first_bad == "-":
                largest = dt
            elif first_bad == "-":
                first_bad = (f"dt {dt:g}: {case.outcome()}, drift {fmt(case.drift(), 2)}, "
                             f"crossings {fmt(case.crossings())}")
        rows.append([ar, n, nsub, fmt(drift_1, 2), lam,
                     fmt(largest) if largest else "none", first_bad])
    rep.table(["aspect l/sigma", "rods", "sub-particles / rod",
               f"dem2d drift (dt {dts[0]:g})", f"LAMMPS drift (dt {dts[0]:g})",
               "largest stable dt", "first unstable dt: what happened"], rows,
              f"**lj_aspect**: rods of length l (sub-particle size 1), "
              f"`random_rods({n}, l, 0.15)` (isotropic, segments >= 1 apart), T = 0.5, "
              f"cutsub {ASPECT_CUTSUB:g} (small truncation jumps, so the drift measures "
              f"the integration), cut = cutsub + l, simulated time {t_sim:g} at each dt in "
              f"{', '.join(map(str, dts))} (largest stable dt: the largest before the "
              "first failure); drift = max abs(E-E0)/K0. LAMMPS is run only up to l = 10 "
              "(it evaluates all (l+1)^2 sub-particle pairs of every rod pair in range):")


def lj_dense(rep, work, quick, programs):
    gaps = [-0.2] if quick else [1.0, 0.3, 0.1, 0.02, -0.1, -0.2]
    steps = 300 if quick else 10000
    rows = []
    for gap in gaps:
        rods = lattice_rods(16, 25, 5.0, gap, seed=3)
        d = work.sub(f"lj_dense/{gap:g}")
        data = os.path.join(d, "data")
        n = scene_from(data, rods, 0.5, seed=4)
        mind = rodgen.min_pair_distance_bruteforce(rods)
        res = {}
        for prog in programs:
            dump = os.path.join(d, f"dump.{prog}")
            res[prog] = Case(prog, script(data, lj_pair(), 0.001, steps, dump=dump),
                             work.sub(f"lj_dense/{gap:g}/{prog}"), dump=dump)
        for prog in programs:
            c = res[prog]
            pe0 = float(c.th["PotEng"][0]) / n if c.th is not None else None
            rows.append([f"{lattice_af(5.0, gap):.3f}", fmt(mind, 3), prog, c.outcome(),
                         fmt(pe0, 3), fmt(c.drift(), 2), fmt(c.crossings()),
                         fmt(c.max_speed(), 3), ratio_cell(c, res.get("lammps"))])
    rep.table(["area fraction", "min segment distance", "program", "outcome",
               "pe0 / rod", "max abs(E-E0)/K0", "crossing pairs at end",
               "max speed at end", "dem2d / LAMMPS drift"], rows,
              f"**lj_dense**: 400 rods of length 5 on a staggered lattice of nearly "
              f"aligned rods (`lattice_rods(16, 25, 5, gap)` in this script), T = 0.5, "
              f"line/lj cutsub 2.5, dt = 0.001, {steps} steps; a minimum distance below 1 "
              "(= sigma) is a compressed start:")


def lj_overlap(rep, work, quick, programs):
    steps = 200 if quick else 1000
    box = (0.0, 40.0, 0.0, 40.0)
    z = np.zeros((2, 2))
    specs = [
        ("coincident (same centre and angle)", [[20, 20], [20, 20]], [0.0, 0.0]),
        ("X crossing at the centres", [[20, 20], [20, 20]], [0.0, math.pi / 2]),
        ("X crossing, off-centre by 0.3", [[20, 20], [20.3, 20.3]], [0.0, math.pi / 2]),
        ("parallel, 0.5 apart", [[20, 20], [20, 20.5]], [0.0, 0.0]),
    ]
    if quick:
        specs = specs[:1]
    rows = []
    for k, (label, x, th) in enumerate(specs):
        d = work.sub(f"lj_overlap/{k}")
        data = os.path.join(d, "data")
        write(data, box, x, th, 5.0, v=z, omega=np.zeros(2))
        for prog in programs:
            dump = os.path.join(d, f"dump.{prog}")
            c = Case(prog, script(data, lj_pair(), 0.001, steps, thermo=1, dump=dump),
                     work.sub(f"lj_overlap/{k}/{prog}"), dump=dump, timeout=SHORT)
            e0 = float(c.E[0]) if c.E is not None else None
            rows.append([label, prog, c.outcome(), fmt(e0, 3),
                         fmt(c.final_drift(norm=abs(e0)) if e0 else None, 2),
                         fmt(c.max_speed(), 3), fmt(c.crossings())])
    # many random crossings
    rng = np.random.default_rng(31)
    side = math.sqrt(200 * 5.0 / 0.3)
    rods = dict(box=(0.0, side, 0.0, side), x=rng.uniform(0, side, (200, 2)),
                theta=rng.uniform(-math.pi, math.pi, 200), length=np.full(200, 5.0))
    d = work.sub("lj_overlap/random")
    data = os.path.join(d, "data")
    scene_from(data, rods, 0.5, seed=32)
    e1, e2 = rodgen.rod_endpoints(rods["x"], rods["theta"], rods["length"])
    ncross0 = count_crossings(e1, e2, (side, side))
    for prog in (["dem2d"] if quick else programs):
        dump = os.path.join(d, f"dump.{prog}")
        c = Case(prog, script(data, lj_pair(), 0.001, steps, thermo=1, dump=dump),
                 work.sub(f"lj_overlap/random/{prog}"), dump=dump, timeout=SHORT)
        e0 = float(c.E[0]) if c.E is not None else None
        rows.append([f"200 rods at uniformly random positions and angles, {ncross0} "
                     "crossing pairs", prog, c.outcome(), fmt(e0, 3),
                     fmt(c.final_drift(norm=abs(e0)) if e0 else None, 2),
                     fmt(c.max_speed(), 3), fmt(c.crossings())])
    rep.table(["initial state", "program", "outcome", "E0 (total)",
               "(E_last - E0)/abs(E0)", "max speed at end", "crossing pairs at end"],
              rows,
              f"**lj_overlap**: rods of length 5 at rest (line/lj cutsub 2.5) starting "
              f"on top of each other, dt = 0.001, {steps} steps (E_last: the last thermo "
              f"output, thermo every step; a run that prints nothing for {STALL:g} s is "
              "killed and reported as HUNG):")


# ---------------------------------------------------------------------------
# granular tests
# ---------------------------------------------------------------------------

def gran_dt(rep, work, quick):
    n = 60 if quick else 200
    ks = [50, 2] if quick else [100, 50, 20, 10, 5, 3, 2]
    models = ["hooke"] if quick else ["hooke", "hertz/history"]
    n_tc = 40 if quick else 400
    T = 10.0
    d = work.sub("gran_dt")
    data = os.path.join(d, "data")
    scene_from(data, rodgen.random_rods(n, 5.0, 0.3, thickness=1.0, seed=41), T, seed=42)
    rows = []
    summary = []
    for model in models:
        tc = dem2d_tc(work, model, 5.0)
        best = {1e-3: None, 1e-2: None}
        going = set(best)
        failed = False
        for k in ks:
            dt = tc / k
            steps = int(n_tc * k)
            dump = os.path.join(d, f"dump.{k}")
            c = Case("dem2d", script(data, gran_pair(model), dt, steps, dump=dump),
                     work.sub(f"gran_dt/{model.replace('/', '_')}_{k}"), dump=dump)
            for tol in best:          # largest dt before the first failure
                if tol in going and stable(c, tol):
                    best[tol] = 1 / k
                else:
                    going.discard(tol)
            rows.append([model, f"1/{k}", fmt(dt, 3), steps, c.outcome(), fmt(c.drift(), 2),
                         fmt(c.final_drift(), 2), fmt(c.crossings()),
                         "yes" if c.warnings else "no"])
            failed = failed or not c.ok
        summary.append([model, fmt(tc, 4),
                        f"t_c/{1 / best[1e-3]:.0f}" if best[1e-3] else "none",
                        f"t_c/{1 / best[1e-2]:.0f}" if best[1e-2] else "none"])
    rep.table(["model", "dt / t_c", "dt", "steps", "outcome", "max abs(E-E0)/E0",
               "(E_end-E0)/E0", "crossings at end", "dt warning printed"], rows,
              f"**gran_dt**: elastic gas (gamma = 0, xmu = 0) of {n} rods "
              f"(`random_rods({n}, 5, 0.3)`, thickness 1), T = {T:g}, Kn = "
              f"{KN['hooke']:g} (Hooke) / {KN['hertz/history']:g} (Hertz), {n_tc} t_c at "
              "each dt; t_c is the binary contact time dem2d prints at the start of the "
              "run (rod-end effective mass m/4; Hertz at 1% overlap):")
    rep.table(["model", "t_c (dem2d)", "largest dt with drift <= 1e-3",
               "largest dt with drift <= 1e-2"], summary,
              "Largest stable timestep (finished, no crossing, drift below the tolerance):")


def gran_drift(rep, work, quick):
    n = 100
    steps = 3000 if quick else 100000
    models = ["hooke"] if quick else ["hooke", "hertz/history"]
    T = 10.0
    d = work.sub("gran_drift")
    data = os.path.join(d, "data")
    scene_from(data, rodgen.random_rods(n, 5.0, 0.3, thickness=1.0, seed=51), T, seed=52)
    rows = []
    curves = {}
    for model in models:
        tc = dem2d_tc(work, model, 5.0)
        c = Case("dem2d", script(data, gran_pair(model), tc / 50, steps,
                                 thermo=max(steps // 200, 1)),
                 work.sub(f"gran_drift/{model.replace('/', '_')}"))
        slope = None
        if c.E is not None and len(c.E) > 2:
            slope = float(np.polyfit(c.steps, (c.E - c.E[0]) / c.K0, 1)[0]) * 1e5
            curves[(f"dem2d line/gran/{model}", 0)] = (c.steps, (c.E - c.E[0]) / c.K0)
        e4 = None
        if c.E is not None and len(c.E) > 2:
            k = np.searchsorted(c.steps, 10000)
            if k < len(c.E):
                e4 = float(np.max(np.abs(c.E[:k + 1] - c.E[0])) / c.K0)
        rows.append([model, fmt(tc / 50, 3), c.outcome(), fmt(e4, 2), fmt(c.drift(), 2),
                     fmt(c.final_drift(), 2), fmt(slope, 2)])
    rep.table(["model", "dt = t_c/50", "outcome", "max abs(E-E0)/E0, first 10^4 steps",
               "max abs(E-E0)/E0, whole run", "(E_end-E0)/E0",
               "linear drift per 10^5 steps"], rows,
              f"**gran_drift**: elastic gas of {n} rods (length 5, thickness 1, "
              f"`random_rods({n}, 5, 0.3)`, T = {T:g}), {steps} steps (issue 3 asks "
              "< 1e-4 over 10^4 steps at t_c/50):")
    return curves


def gran_aspect(rep, work, quick):
    ratios = [1, 100] if quick else [1, 2, 5, 10, 20, 50, 100]
    n_tc = 40 if quick else 400
    T = 10.0
    n = 200
    rows = []
    for ar in ratios:
        length = float(ar)
        d = work.sub(f"gran_aspect/{ar}")
        data = os.path.join(d, "data")
        scene_from(data, rodgen.random_rods(n, length, 0.15, thickness=1.0, seed=60 + ar),
                   T, seed=ar)
        tc = dem2d_tc(work, "hooke", length)
        steps = n_tc * 50
        dump = os.path.join(d, "dump")
        c = Case("dem2d", script(data, gran_pair("hooke"), tc / 50, steps, dump=dump),
                 work.sub(f"gran_aspect/{ar}/run"), dump=dump)
        rows.append([ar, n, fmt(tc, 3), steps, c.outcome(), fmt(c.drift(), 2),
                     fmt(c.crossings()), "yes" if stable(c) else "NO"])
    rep.table(["aspect l/d", "rods", "t_c (dem2d)", "steps (dt = t_c/50)", "outcome",
               "max abs(E-E0)/E0", "crossings at end", "stable"], rows,
              f"**gran_aspect**: elastic Hooke rods of thickness 1 and length l, "
              f"`random_rods({n}, l, 0.15)` (isotropic, segments >= 1 apart), T = {T:g}, "
              f"{n_tc} t_c:")


def gran_dense(rep, work, quick):
    gaps = [0.02, -0.05] if quick else [0.5, 0.1, 0.02, 0.005, -0.05]
    n_tc = 40 if quick else 400
    T = 1.0
    rows = []
    tc = dem2d_tc(work, "hooke", 5.0)
    for gap in gaps:
        d = work.sub(f"gran_dense/{gap:g}")
        data = os.path.join(d, "data")
        rods = lattice_rods(16, 25, 5.0, gap, seed=7)
        scene_from(data, rods, T, seed=8)
        mind = rodgen.min_pair_distance_bruteforce(rods)
        variants = [("elastic", gran_pair("hooke"))]
        if not quick:
            variants.append(("friction 0.5, no damping", gran_pair("hooke", xmu=0.5)))
        for label, pair in variants:
            dump = os.path.join(d, "dump")
            c = Case("dem2d", script(data, pair, tc / 50, n_tc * 50, dump=dump),
                     work.sub(f"gran_dense/{gap:g}/{label[:4]}"), dump=dump)
            pe0 = float(c.th["PotEng"][0]) if c.th is not None else None
            rows.append([f"{lattice_af(5.0, gap):.3f}", fmt(mind, 3), label, c.outcome(),
                         fmt(pe0, 3), fmt(c.drift(), 2), fmt(c.final_drift(), 2),
                         fmt(c.max_rise(), 2), fmt(c.crossings())])
    rep.table(["area fraction (l d / cell)", "min segment distance (d = 1)", "contacts",
               "outcome", "pe0 (total)", "max abs(E-E0)/K0", "(E_end-E0)/K0",
               "largest rise between outputs / K0", "crossings at end"], rows,
              f"**gran_dense**: 400 rods, length 5, thickness 1, staggered lattice of "
              f"nearly aligned rods (`lattice_rods(16, 25, 5, gap)`; distance < 1 = "
              f"initial overlap), T = {T:g}, Hooke Kn {KN['hooke']:g}, dt = t_c/50, "
              f"{n_tc} t_c; K0 = initial ke + erotate. With friction and no damping the "
              "energy may only go down:")


def classify(c, axis_pos, before_sign):
    """bounced / passed through, from the sign of the relative position along the
    impact axis at the end (rod 2 minus rod 1, or rod minus wall)."""
    if not c.ok:
        return short(c.error, 80)
    if not c.finite:
        return "energy not finite"
    if c.frame is None:
        return "?"
    after = axis_pos(c)
    if np.sign(after) != before_sign:
        return "**passed through, no error**"
    return "bounced"


def gran_impact(rep, work, quick):
    speeds = [1, 1000] if quick else [1, 10, 30, 60, 100, 300, 1000, 3000]
    kn = KN["hooke"]
    tc = dem2d_tc(work, "hooke", 5.0)
    tcw = dem2d_tc(work, "hooke", 5.0, wall=True)
    dt = tc / 50
    rows = []
    # v_lim: closing speed at which the elastic energy at overlap = contact distance
    # R equals the kinetic energy of the approach, 1/2 m_eff v^2 = 1/2 k R^2
    pair_specs = [
        ("side-on, parallel", [[100, 100], [100, 101.5]], [0.0, 0.0],
         math.sqrt(2 * kn / 2.5)),
        ("side-on, tilted 5 deg", [[100, 100], [100, 101.5]], [0.0, math.radians(5)],
         math.sqrt(2 * kn / 2.5)),
        ("T: end of rod 2 on the middle of rod 1", [[100, 100], [100, 104.0]],
         [0.0, math.pi / 2], math.sqrt(kn / 2.5)),
    ]
    if quick:
        pair_specs = pair_specs[:1]
    for label, x, th, vlim in pair_specs:
        for v in speeds:
            d = work.sub(f"gran_impact/{len(rows)}")
            data = os.path.join(d, "data")
            vel = np.array([[0.0, 0.5 * v], [0.0, -0.5 * v]])
            steps = int(math.ceil((0.5 / v + 6 * tc) / dt))
            # periodic box tall enough that the rods never meet an image
            ly = max(200.0, 4.0 * v * steps * dt + 50.0)
            xy = np.array(x, float) + [0.0, 0.5 * ly - 100.0]
            write(data, (0.0, 200.0, 0.0, ly), xy, th, 5.0, v=vel, omega=np.zeros(2))
            dump = os.path.join(d, "dump")
            c = Case("dem2d", script(data, gran_pair("hooke"), dt, steps, thermo=1,
                                     dump=dump), d, dump=dump, timeout=SHORT)
            res = classify(c, lambda c: float(c.col("y")[1] - c.col("y")[0]), 1.0)
            e = (c.E[-1] / c.E[0]) if c.finite and c.E is not None else None
            rows.append([label, v, fmt(v / vlim, 3), fmt(v * dt, 3), res, fmt(e, 4)])
    wall_specs = [("flat on a wall", 1.5, 0.0, 0.5 * math.sqrt(2 * kn / 5.0)),
                  ("end-on a wall", 3.5, math.pi / 2, 0.5 * math.sqrt(kn / 5.0))]
    if quick:
        wall_specs = wall_specs[:1]
    for label, y, th, vlim in wall_specs:
        for v in speeds:
            d = work.sub(f"gran_impact/{len(rows)}")
            data = os.path.join(d, "data")
            steps = int(math.ceil((0.5 / v + 6 * tcw) / dt))
            yhi = y + 100.0 + 2.0 * v * steps * dt      # the rod must not leave the box
            write(data, (0.0, 40.0, -20.0, yhi), [[20.0, y]], [th], 5.0,
                  v=np.array([[0.0, -v]]), omega=np.zeros(1))
            dump = os.path.join(d, "dump")
            c = Case("dem2d", script(data, gran_pair("hooke"), dt, steps, thermo=1,
                                     boundary="p f p", fixes=[wall_fix()], ewall="w",
                                     dump=dump, ends_min=True),
                     d, ewall="w", dump=dump, timeout=SHORT)
            res = classify(c, lambda c: float(c.col("y")[0]), 1.0)
            e = (c.E[-1] / c.E[0]) if c.finite and c.E is not None else None
            depth = None
            if c.th is not None and "c_ylo[1]" in c.th:
                low = np.minimum(c.th["c_ylo[1]"], c.th["c_ylo[2]"])
                depth = max(0.0, -float(np.min(low)))
            rows.append([label, v, fmt(v / vlim, 3), fmt(v * dt, 3),
                         res + (f"; a rod end reached {depth:.3g} d behind the wall"
                                if depth else ""), fmt(e, 4)])
    rep.table(["impact", "closing speed v", "v / v_lim", "v dt (d = 1)", "outcome",
               "E_end / E_0"], rows,
              f"**gran_impact**: elastic Hooke rods (length 5, mass 5, thickness d = 1, "
              f"Kn {kn:g}; dem2d t_c = {tc:.4g}, dt = t_c/50 = {dt:.3g}), head-on. "
              "v_lim = R sqrt(k / m_eff) is the closing speed whose kinetic energy equals "
              "the elastic energy at an overlap equal to the contact distance R (the "
              "segments, or segment and wall, meet): rod-rod R = d, side-on k = 2 Kn "
              "(two end contacts), m_eff = 2.5; T k = Kn; rod-wall R = d/2, m = 5, flat "
              "k = 2 Kn, end-on k = Kn. Above v_lim the rods must not pass: either a "
              "bounce or a clear error. Rod-wall runs have the box bottom 20 d below "
              "the wall (`boundary p f p`), so a rod that goes through the wall is "
              "eventually lost there:")


def gran_overlap(rep, work, quick):
    steps = 300 if quick else 5000
    tc = dem2d_tc(work, "hooke", 5.0)
    dt = tc / 50
    box = (0.0, 40.0, 0.0, 40.0)
    z = np.zeros((2, 2))
    rows = []
    specs = [("parallel, 0.5 apart (overlap 0.5 d)", [[20, 20], [20, 20.5]], [0.0, 0.0]),
             ("parallel, 0.05 apart (overlap 0.95 d)", [[20, 20], [20, 20.05]], [0.0, 0.0]),
             ("coincident", [[20, 20], [20, 20]], [0.0, 0.0]),
             ("X crossing", [[20, 20], [20, 20]], [0.0, math.pi / 2])]
    if quick:
        specs = [specs[0], specs[3]]
    for k, (label, x, th) in enumerate(specs):
        d = work.sub(f"gran_overlap/{k}")
        data = os.path.join(d, "data")
        write(data, box, x, th, 5.0, v=z, omega=np.zeros(2))
        dump = os.path.join(d, "dump")
        c = Case("dem2d", script(data, gran_pair("hooke"), dt, steps, thermo=1, dump=dump),
                 d, dump=dump, timeout=SHORT)
        e0 = float(c.E[0]) if c.E is not None else None
        rows.append([label, c.outcome(), fmt(e0, 3),
                     fmt(c.final_drift(norm=abs(e0)) if e0 else None, 2),
                     fmt(c.max_speed(), 3), fmt(c.crossings())])
    if not quick:
        # many random overlaps: segments >= 0.7 apart, thickness 1
        rods = rodgen.random_rods(200, 5.0, 0.3, thickness=0.7, seed=71)
        d = work.sub("gran_overlap/random")
        data = os.path.join(d, "data")
        scene_from(data, rods, 0.0)
        dump = os.path.join(d, "dump")
        c = Case("dem2d", script(data, gran_pair("hooke"), dt, steps, thermo=1, dump=dump),
                 d, dump=dump, timeout=SHORT)
        e0 = float(c.E[0]) if c.E is not None else None
        rows.append(["200 random rods >= 0.7 apart (overlaps up to 0.3 d)", c.outcome(),
                     fmt(e0, 3), fmt(c.final_drift(norm=abs(e0)) if e0 else None, 2),
                     fmt(c.max_speed(), 3), fmt(c.crossings())])
        # a rod starting partly or fully behind a wall
        for label, y in (("flat rod, centre 0.2 behind a wall", -0.2),
                         ("flat rod, centre 3 behind a wall", -3.0)):
            d = work.sub(f"gran_overlap/wall{y:g}")
            data = os.path.join(d, "data")
            write(data, (0.0, 40.0, -20.0, 5000.0), [[20.0, y]], [0.0], 5.0,
                  v=np.zeros((1, 2)), omega=np.zeros(1))
            dump = os.path.join(d, "dump")
            c = Case("dem2d", script(data, gran_pair("hooke"), dt, steps, thermo=1,
                                     boundary="p f p", fixes=[wall_fix()], ewall="w",
                                     dump=dump),
                     d, ewall="w", dump=dump, timeout=SHORT)
            e0 = float(c.E[0]) if c.E is not None else None
            yend = fmt(float(c.col("y")[0]), 3) if c.frame is not None else "-"
            rows.append([label + f" (y at end {yend})", c.outcome(), fmt(e0, 3),
                         fmt(c.final_drift(norm=abs(e0)) if e0 else None, 2),
                         fmt(c.max_speed(), 3), "-"])
    rep.table(["initial state", "outcome", "E0 (elastic)", "(E_end - E0)/E0",
               "max speed at end", "crossings at end"], rows,
              f"**gran_overlap**: elastic Hooke rods (length 5, thickness 1) at rest, "
              f"starting overlapped, dt = t_c/50, {steps} steps:")


# ---------------------------------------------------------------------------

def main():
    args = common.parse_args(__doc__.split("\n")[0], extra_args)
    global STALL
    if args.quick:
        STALL = 12.0
    only = ALL if not args.only else [s.strip() for s in args.only.split(",")]
    bad = [s for s in only if s not in ALL]
    if bad:
        sys.exit(f"unknown test(s): {', '.join(bad)}")
    programs = ["dem2d"] + (["lammps"] if common.lmp_path() else [])
    rep = common.Report(NAME, "Stability stress tests", args,
                        "python benchmarks/stability.py"
                        + (f" --only {args.only}" if args.only else ""))
    rep.add("Each table says what happened, as numbers; 'outcome' is `ran` or the "
            "program's error message. Energies are totals "
            "(`thermo_modify norm no`): E = ke + erotate + pe (+ wall energy). "
            f"Stable = finished, finite, no crossing segments, drift <= {STABLE_TOL:g}. "
            "LAMMPS runs the same script where it is affordable (line/lj only).")
    rep.add()
    gran = have_granular()
    curves = {}
    with common.Workdir(args.keep) as work:
        common.warm_dem2d(work.sub("warm"))
        for name in only:
            if name.startswith("gran") and not gran:
                rep.add(f"**{name}**: skipped: the granular pair styles "
                        f"({', '.join(GRAN_STYLES)}) and fix wall/gran are not in "
                        "this dem2d.")
                rep.add()
                continue
            fn = globals()[name]
            if name.startswith("lj"):
                out = fn(rep, work, args.quick, programs)
            else:
                out = fn(rep, work, args.quick)
            if isinstance(out, dict):
                curves.update(out)
        if curves:
            plt = common.pyplot()
            fig, ax = plt.subplots(figsize=(6, 4))
            for (label, cs), (steps, de) in curves.items():
                name = f"{label}, cutsub {cs:g}" if cs else label
                ax.plot(steps, de, label=name)
            ax.set_xlabel("step")
            ax.set_ylabel("(E - E0) / K0")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
            ax.set_title("energy drift (lj_drift, gran_drift)")
            fig.tight_layout()
            fig.savefig(rep.png, dpi=120)
            rep.image("energy drift")
    rep.save()


if __name__ == "__main__":
    main()
