"""The end-of-run summary in LAMMPS's layout (Loop time, Performance, sections)."""

import time

import numpy as np
from mpi4py import MPI

from .timer import SECTIONS


def run_summary(sim, ncalls0, ndanger0):
    update, timer, world = sim.update, sim.timer, sim.world
    nsteps = update.ntimestep - update.firststep
    loop = MPI.Wtime() - update.run_start
    loop = world.allreduce(loop, op=MPI.MAX)
    natoms = sim.atom.count_owned()
    msg = sim.message
    msg(f"Loop time of {loop:g} on {sim.nprocs} procs for {nsteps} steps "
        f"with {natoms} atoms\n")
    if nsteps > 0 and loop > 0:
        tps = nsteps / loop
        per_day = tps * update.dt * 86400.0
        unit = "tau/day" if sim.units == "lj" else "ns/day"
        if sim.units != "lj":
            per_day *= 1e9
        msg(f"Performance: {per_day:.3f} {unit}, {tps:.3f} timesteps/s, "
            f"{_kilo(natoms * tps)}atom-step/s")
    # LAMMPS's figure: the ranks' mean process CPU time over the loop's wall time
    cpu = world.allreduce(time.process_time() - update.run_cpu) / sim.nprocs
    share = 100.0 * cpu / loop if loop > 0 else 0.0
    msg(f"{share:.1f}% CPU use with {sim.nprocs} MPI tasks x 1 OpenMP threads\n")
    # section breakdown across ranks
    times = np.array([timer.total[s] for s in SECTIONS])
    other = max(loop - times[:-1].sum(), 0.0)
    times[-1] = other
    alltimes = np.array(world.allgather(times))
    msg("MPI task timing breakdown:")
    msg("Section |  min time  |  avg time  |  max time  |%varavg| %total")
    msg("---------------------------------------------------------------")
    for k, name in enumerate(SECTIONS):
        col = alltimes[:, k]
        avg = col.mean()
        var = col.std() / avg * 100.0 if avg > 0 else 0.0
        tot = avg / loop * 100.0 if loop > 0 else 0.0
        if name == "Other":
            msg(f"{name:<8}|            | {avg:<10.5g} |            |       |{tot:6.2f}")
        else:
            msg(f"{name:<8}| {col.min():<10.5g} | {avg:<10.5g} | {col.max():<10.5g} "
                f"|{var:6.1f} |{tot:6.2f}")
    msg("")
    nlocal = world.allgather(sim.atom.nlocal)
    nghost = world.allgather(sim.atom.nghost)
    neighs = world.allgather(int(getattr(sim.neighbor, "nneigh", 0)))
    for label, vals in (("Nlocal", nlocal), ("Nghost", nghost), ("Neighs", neighs)):
        vals = np.array(vals, float)
        msg(f"{label + ':':<8}{vals.mean():>14.8g} ave {vals.max():>11.8g} max "
            f"{vals.min():>11.8g} min")
        if vals.max() > vals.min():
            hist, _ = np.histogram(vals, bins=10)
        else:
            hist = [len(vals)] + [0] * 9
        msg("Histogram: " + " ".join(str(h) for h in hist))
    total = int(sum(neighs))
    msg("")
    msg(f"Total # of neighbors = {total}")
    msg(f"Ave neighs/atom = {total / natoms if natoms else 0:.8g}")
    msg(f"Neighbor list builds = {sim.neighbor.ncalls - ncalls0}")
    msg(f"Dangerous builds = {sim.neighbor.ndanger - ndanger0}")
    msg("")


def _kilo(value):
    for prefix, scale in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if value >= scale:
            return f"{value / scale:.3f} {prefix}"
    return f"{value:.3f} "
