"""Scenes shared by tests: dense non-crossing rod packings and scripts.

``jittered_rods`` fills a periodic box with rows of rods on a staggered grid
and perturbs every centre and angle at random; the jitter is bounded so that
no two segments come closer than ``min_dist``.  This reaches area fractions
(rod length x unit thickness / area) that random sequential addition cannot.
"""

import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)

from tools import rodgen  # noqa: E402


def jittered_rods(nx, ny, length, area_fraction, seed=0, min_dist=1.0):
    cell_x = length + 1.0
    cell_y = length * 1.0 / (area_fraction * cell_x)
    gap_y = cell_y - min_dist
    if gap_y <= 0:
        raise ValueError("area fraction too high for the row spacing")
    rng = np.random.default_rng(seed)
    n = nx * ny
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    ix, iy = ix.ravel(), iy.ravel()
    # bound: |dy| jitter + half-length * |angle| must stay below gap/4 per rod
    dy_max = 0.2 * gap_y
    ang_max = 0.2 * gap_y / (0.5 * length)
    x = np.stack([(ix + 0.5 * (iy % 2) + 0.5) * cell_x
                  + rng.uniform(-0.3, 0.3, n) * (cell_x - length),
                  (iy + 0.5) * cell_y + rng.uniform(-dy_max, dy_max, n)], axis=1)
    theta = rng.uniform(-ang_max, ang_max, n) + np.where(rng.random(n) < 0.5, 0, np.pi)
    theta = np.where(theta > np.pi, theta - 2 * np.pi, theta)
    box = (0.0, nx * cell_x, 0.0, ny * cell_y)
    x[:, 0] %= box[1]
    return dict(box=box, x=x, theta=theta, length=np.full(n, float(length)))


def write_scene(path, rods, temperature=0.0, seed=1, density=1.0):
    n = len(rods["x"])
    vel = omega = None
    if temperature > 0:
        mass = density * rods["length"]
        vel, omega = rodgen.thermal_velocities(n, temperature, mass, rods["length"],
                                               seed=seed)
    rodgen.write_data(path, rods, velocities=vel, omega=omega, density=density)


LJ_SCRIPT = """units lj
dimension 2
atom_style line
boundary p p p
read_data {data}
pair_style line/lj 7.5
pair_coeff * * 1.0 1.0 1.0 1.0 2.5
neighbor 0.5 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
fix 2 all enforce2d
timestep {dt}
thermo_style custom step temp ke pe etotal press
thermo_modify format float %.16g
thermo {thermo}
dump 1 all custom {dump_every} {dump} id x y fx fy tqz
dump_modify 1 sort id format float %.17g
run {steps}
"""


def dem2d_cmd(nprocs=1):
    exe = [sys.executable, "-m", "dem2d"]
    if nprocs > 1:
        from lammps_ref import mpirun_path
        return [mpirun_path(), "-np", str(nprocs)] + exe
    return exe


def run_dem2d(script_text, workdir, nprocs=1, args=(), check=True, timeout=600,
              input_name="in.dem2d"):
    path = os.path.join(workdir, input_name)
    with open(path, "w") as fh:
        fh.write(script_text)
    argv = [input_name, "-log", "log.dem2d", *args]
    if nprocs == 1:         # one rank: the CLI entry point in this process
        from inprocess import run
        proc = run(argv, workdir)
    else:
        env = dict(os.environ,
                   PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
        proc = subprocess.run(dem2d_cmd(nprocs) + argv, cwd=workdir, capture_output=True,
                              text=True, env=env, timeout=timeout)
    if check and proc.returncode != 0:
        raise RuntimeError(f"dem2d failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n"
                           f"{proc.stderr[-3000:]}")
    return proc


def data_sections(path):
    """Numeric rows of the Atoms, Lines and Velocities sections of a data file."""
    sections, name = {}, None
    with open(path) as fh:
        lines = fh.read().splitlines()[1:]
    for line in lines:
        words = line.split("#", 1)[0].split()
        if not words:
            continue
        if words[0] in ("Atoms", "Lines", "Velocities"):
            name = words[0]
            sections[name] = []
        elif name:
            sections[name].append([float(w) for w in words])
    return {k: np.array(v) for k, v in sections.items()}
