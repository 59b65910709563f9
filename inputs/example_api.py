"""dem2d from Python: an aligned rod layer melts into an isotropic one.

Builds 400 frictionless rods (length 4, thickness 1) on a lattice, all along x
(nematic order S = 1), gives them a temperature, runs in chunks of 200 steps,
reads the angles after each chunk and computes S(t) = |<exp(2 i theta)>| from
them (and checks it against dem2d's own `compute nematic`).  A fix external
callback adds a weak drag torque, -0.02 omega, to show the callback pattern.
Writes rods.gsd (open it in OVITO) and, when matplotlib is installed, a plot
example_api.png of S(t) and of the final orientation histogram; without
matplotlib it prints the numbers only.

Run (about 20 s on one core; the first run compiles the kernels):
    python inputs/example_api.py [CHUNKS]        (default 20 chunks of 200 steps)
    mpirun -np 2 python -m mpi4py inputs/example_api.py
"""

import sys

import numpy as np

from dem2d import lammps

SCENE = """
units           lj
dimension       2
atom_style      line
boundary        p p p
region          box block 0 80 0 80 -0.5 0.5
create_box      1 box
create_lines    400 type 1 length 4.0 thickness 1.0 density 1.0 seed 1 arrange lattice
pair_style      line/gran/hooke 2.0e3 NULL 0.0 NULL 0.0 1
pair_coeff      * * 1.0 1.0
velocity        all create 2.0 7 rot yes
neighbor        0.3 bin
fix             1 all nve/line
fix             drag all external pf/callback 1 1
compute         S all nematic
thermo_style    custom step ke pe c_S[1]
thermo          1000
timestep        0.001
dump            movie all gsd 500 rods.gsd
"""


def drag(caller, step, nlocal, tag, x, fext):
    """fix external callback: a torque -0.02 omega on every rod of this rank."""
    omega = caller.extract_atom("omega")   # views are valid during the call
    fext[:, 0:2] = 0.0
    fext[:, 2] = -0.02 * omega


def main(chunks):
    lmp = lammps(cmdargs=["-log", "none", "-screen", "none"])
    lmp.commands_string(SCENE)
    lmp.set_fix_external_callback("drag", drag, lmp)
    times, order = [], []
    for _ in range(chunks):
        lmp.command("run 200")
        theta = lmp.gather_atoms("theta")          # every rod, sorted by ID
        s = abs(np.mean(np.exp(2j * theta)))
        assert abs(s - lmp.get_thermo("c_S[1]")) < 1e-12
        times.append(lmp.get_thermo("time"))
        order.append(s)
    theta = lmp.gather_atoms("theta")
    me = lmp.comm.Get_rank()
    lmp.close()
    if me != 0:
        return
    for t, s in zip(times, order):
        print(f"t = {t:5.2f}   S = {s:.4f}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install matplotlib)")
        return
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.5))
    a.plot(times, order, "o-")
    a.set_xlabel("time [lj]")
    a.set_ylabel("nematic order S")
    b.hist(np.degrees(theta), bins=36, range=(-180, 180))
    b.set_xlabel("rod angle θ [degrees]")
    b.set_ylabel("rods")
    fig.tight_layout()
    fig.savefig("example_api.png", dpi=120)
    print("wrote example_api.png")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 20)
