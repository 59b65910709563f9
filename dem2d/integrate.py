"""The run loop, in the step order of LAMMPS's src/verlet.cpp."""

import time

from mpi4py import MPI

from .atom import NO_TAG
from .errors import DemError
from .files import check_signal
from .kernels.integrate import nonfinite_tag


def init(sim):
    """Everything LAMMPS's lmp->init() does before a run."""
    if sim.atom.avec is None or not sim.domain.box_exist:
        raise DemError("Run command before simulation box is defined")
    pair = sim.force.pair
    if pair is not None:
        pair.ensure_allocated()
        pair.init()
    sim.output.ensure_default_computes()
    sim.modify.init()
    sim.neighbor.init()
    # rods are found by their centres: the pair's centre cutoff already
    # includes the rod lengths where the interaction depends on them
    comm = sim.comm
    comm.cutghost = max(sim.neighbor.cutneighmax, comm.cutghostuser)
    if pair is not None and pair.needs_ghost_velocity:
        comm.ghost_velocity = True


class Verlet:
    def __init__(self, sim):
        self.sim = sim

    def setup(self, nsteps):
        sim = self.sim
        update = sim.update
        from .jit import compile_kernels
        compile_kernels(sim)
        init(sim)
        update.firststep = update.ntimestep
        update.laststep = update.ntimestep + nsteps
        sim.message("Setting up Verlet run ...")
        sim.message(f"  Unit style    : {sim.units}")
        sim.message(f"  Current step  : {update.ntimestep}")
        sim.message(f"  Time step     : {update.dt:g}")
        sim.atom.count_global()
        restart = sim.restart_pending      # first run after read_restart
        if restart is not None:
            restart.before_setup()
        if restart is None or not restart.setup_neighbors():
            sim.domain.pbc()
            sim.modify.call("setup_pre_exchange")      # fix balance
            sim.comm.exchange()
            if sim.atom.sortfreq > 0:                   # as LAMMPS's Verlet::setup
                sim.atom.sort()
                sim.atom.schedule_sort(update.ntimestep)
            sim.comm.borders()
            sim.modify.call("setup_pre_neighbor")       # fix rigid
            sim.neighbor.build()
        else:
            sim.modify.call("setup_pre_neighbor")
        self.force_compute(update.ntimestep, setup=True)
        if sim.force.pair is not None:
            sim.force.pair.report_overlaps()
        sim.modify.setup()
        self.check_finite(update.ntimestep)     # after the fixes' post_force
        self.preload()
        if restart is not None:
            restart.finish()
        mem = (sim.atom.avec.memory_usage() + sim.neighbor.memory_usage()
               + sim.comm.memory_usage()) / 2 ** 20
        mems = sim.world.allgather(mem)
        sim.message("Per MPI rank memory allocation (min/avg/max) = "
                    f"{min(mems):.4g} | {sum(mems) / len(mems):.4g} | "
                    f"{max(mems):.4g} Mbytes")
        sim.output.setup()
        sim.timer.reset()
        update.run_start = MPI.Wtime()
        update.run_cpu = time.process_time()
        update._last_cpu = (update.run_start, update.ntimestep)
        self.ndanger0 = sim.neighbor.ndanger
        self.ncalls0 = sim.neighbor.ncalls

    def preload(self):
        """Load what the steps call first, so that the loop's time is the
        steps' own: the fixes', the rebuild test's and the pair's kernels,
        and a forward comm (it rewrites the ghosts with what borders gave
        them, and loads its kernels)."""
        sim = self.sim
        sim.modify.preload()
        sim.neighbor.preload()
        sim.comm.forward_comm()
        if sim.force.pair is not None:
            sim.force.pair.preload()

    def force_compute(self, step, setup=False):
        """force_clear, pair compute, reverse comm (LAMMPS: inside the step)."""
        sim = self.sim
        atom = sim.atom
        nall = atom.nall
        atom.f[:nall] = 0.0
        atom.torque[:nall] = 0.0
        eflag = setup or sim.output.needs_energy(step)
        vflag_atom = sim.output.needs_virial_atom(step)
        sim.modify.call("pre_force")
        pair = sim.force.pair
        if pair is not None:
            pair.ev_setup(vflag_atom)
            pair.compute(eflag)
        if eflag:
            sim.update.eflag_step = step
        if vflag_atom:
            sim.update.vflag_atom_step = step
        sim.timer.stamp("Pair")
        if sim.force.newton_pair:
            sim.comm.reverse_comm()
            sim.timer.stamp("Comm")

    def check_finite(self, step, defer=False):
        """Stop with the step and rod id when a force or torque is NaN or
        infinite.  With ``defer`` (several ranks, and the next step's rebuild
        test reduces over them with nothing collective or written before it)
        this rank only keeps what it found, for that reduction to carry: one
        collective per step instead of two."""
        sim = self.sim
        atom = sim.atom
        bad = int(nonfinite_tag(atom.f, atom.torque, atom.tag, atom.nlocal, NO_TAG))
        if defer:
            sim.update.nonfinite_report = None if bad == NO_TAG else \
                (step, local_explanation(sim), atom.nonfinite_tags())
            return
        if sim.nprocs > 1:
            bad = sim.comm.allreduce_scalar(bad, MPI.MIN)
        if bad != NO_TAG:
            if sim.force.pair is not None:
                sim.force.pair.explain_nonfinite(sim.world)
            raise_nonfinite(sim, step)

    def can_defer_check(self, last):
        """Whether this step's finite-force check can ride on the next step's
        rebuild test: several ranks, a next step in this run, a distance check
        then, and no output or fix that could write or reduce in between."""
        sim = self.sim
        return (sim.nprocs > 1 and not last and sim.neighbor.checks_next_step()
                and not sim.output.due(sim.update.ntimestep)
                and all(getattr(f, "local_hooks", False)
                        for hook in ("final_integrate", "end_of_step")
                        for f in sim.modify.lists[hook]))

    def run(self, nsteps):
        sim = self.sim
        update, modify, timer = sim.update, sim.modify, sim.timer
        comm, neighbor, domain = sim.comm, sim.neighbor, sim.domain
        atom = sim.atom
        update.nonfinite_report = None
        for k in range(nsteps):
            if update.halt is not None:     # a fix halt fired on the last step
                break
            check_signal()                  # a SIGTERM swallowed by a finalizer
            update.ntimestep += 1
            step = update.ntimestep
            modify.call("initial_integrate")
            modify.call("post_integrate")
            timer.stamp("Modify")
            # the rebuild test (with its reduction) and pbc count as Other,
            # where LAMMPS's Verlet leaves them
            rebuild = neighbor.decide()
            timer.stamp()
            if rebuild:
                domain.pbc()
                timer.stamp()
                modify.call("pre_exchange")            # fix balance
                timer.stamp("Modify")
                comm.exchange()
                if atom.sort_due(step):
                    atom.sort()
                    atom.schedule_sort(step)
                comm.borders()
                timer.stamp("Comm")
                modify.call("pre_neighbor")             # fix rigid
                neighbor.build()
                timer.stamp("Neigh")
            else:
                comm.forward_comm()
                timer.stamp("Comm")
            self.force_compute(step)
            modify.call("post_force")
            self.check_finite(step, self.can_defer_check(k == nsteps - 1))
            modify.call("final_integrate")
            modify.call("end_of_step")
            timer.stamp("Modify")
            sim.output.write(step)
            timer.stamp("Output")

    def cleanup(self):
        from .timing import run_summary
        sim = self.sim
        run_summary(sim, self.ncalls0, self.ndanger0)


def local_explanation(sim):
    """The pair style's reason for a non-finite force found on this rank
    alone, as the error message, or None."""
    pair = sim.force.pair
    if pair is None:
        return None
    try:
        pair.explain_nonfinite(MPI.COMM_SELF)
    except DemError as err:
        return err.message
    return None


def raise_reported_nonfinite(sim):
    """The error of a deferred finite-force check that some rank reported
    (collective): the same message the check would have raised at its step."""
    reports = [r for r in sim.world.allgather(sim.update.nonfinite_report) if r]
    step = reports[0][0]
    why = [r[1] for r in reports if r[1]]
    if why:
        raise DemError(why[0])
    for c, (what, _) in enumerate(reports[0][2]):
        tag = min(r[2][c][1] for r in reports)
        if tag != NO_TAG:
            raise DemError(f"Non-finite {what} on atom {tag} at step {step}")
    raise DemError(f"Non-finite state at step {step}")


def raise_nonfinite(sim, step):
    """Name the first cause of a non-finite state (collective): a velocity
    (e.g. ``velocity set`` overflowing), then a position or angle (e.g. an
    infinite timestep), then a force or torque."""
    bad = sim.atom.first_nonfinite()
    if bad is None:
        raise DemError(f"Non-finite state at step {step}")
    raise DemError(f"Non-finite {bad[0]} on atom {bad[1]} at step {step}")
