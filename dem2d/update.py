"""Timestep, step counter and the ``run`` command (LAMMPS's Update + Run)."""

from mpi4py import MPI

from .args import integer, number
from .errors import DemError
from .registry import register


class Update:
    def __init__(self, sim):
        self.sim = sim
        self.dt = 0.005
        self.ntimestep = 0
        self.firststep = self.laststep = 0
        self.beginstep = self.endstep = 0
        self.atime = 0.0
        self.atimestep = 0
        self.eflag_step = -1
        self.vflag_atom_step = -1   # last step whose forces tallied the per-rod virial
        self.halt = None            # "soft" or "continue" once a fix halt fired
        self.nonfinite_report = None    # a deferred finite-force check's finding (integrate)
        self.first_run = True
        self.cpu_start = MPI.Wtime()
        self._last_cpu = (0.0, 0)

    def set_timestep(self, args):
        if len(args) != 1:
            raise DemError("Illegal timestep command: expected one value")
        dt = number(args[0], "timestep value", "timestep")
        if not dt > 0:
            raise DemError("Timestep must be > 0")
        # keep elapsed time continuous across a change of dt
        self.atime += (self.ntimestep - self.atimestep) * self.dt
        self.atimestep = self.ntimestep
        self.dt = dt

    def reset_timestep(self, args):
        if len(args) != 1:
            raise DemError("Illegal reset_timestep command")
        step = integer(args[0], "timestep value", "reset_timestep")
        if step < 0:
            raise DemError("Timestep must be >= 0")
        self.ntimestep = self.atimestep = step
        self.atime = 0.0

    def cpu_value(self, word):
        now = MPI.Wtime()
        if word == "cpu":
            return now - self.run_start if hasattr(self, "run_start") else 0.0
        t0, s0 = self._last_cpu
        dtime, dstep = now - t0, self.ntimestep - s0
        self._last_cpu = (now, self.ntimestep)
        if dtime <= 0 or dstep <= 0:
            return 0.0
        if word == "spcpu":
            return dstep / dtime
        return dstep * self.dt / dtime


@register("command", "run")
def run_command(sim, args):
    """``run N [upto] [start N1] [stop N2] [pre yes|no] [post yes|no] [every M cmds]``."""
    from .integrate import Verlet
    sim.require_box("Run")
    if sim.update.halt == "soft":       # LAMMPS skips runs after a soft halt
        return
    if not args:
        raise DemError("Illegal run command: expected number of steps")
    try:
        nsteps = int(float(args[0]))
        if float(args[0]) != nsteps:
            raise ValueError
    except (ValueError, OverflowError):
        raise DemError(f"Illegal run value {args[0]}: expected an integer")
    update = sim.update
    upto = False
    start = stop = None
    every_n, every_cmds = 0, []
    i = 1
    while i < len(args):
        key = args[i]
        if key == "upto":
            upto = True
            i += 1
        elif key in ("start", "stop"):
            try:
                value = int(args[i + 1])
            except (IndexError, ValueError):
                raise DemError(f"Illegal run {key} value")
            start, stop = (value, stop) if key == "start" else (start, value)
            i += 2
        elif key in ("pre", "post"):
            if i + 1 >= len(args) or args[i + 1] not in ("yes", "no"):
                raise DemError(f"Illegal run {key} value")
            i += 2
        elif key == "every":
            try:
                every_n = int(args[i + 1])
            except (IndexError, ValueError):
                raise DemError("Illegal run every value")
            if every_n <= 0:
                raise DemError("Illegal run every value: must be > 0")
            every_cmds = [c for c in args[i + 2:] if c != "NULL"]
            break
        else:
            raise DemError(f"Illegal run keyword {key}")
    if upto:
        nsteps -= update.ntimestep
    if nsteps < 0:
        raise DemError("Invalid run command N value: must be >= 0")
    chunks = [nsteps]
    if every_n:
        chunks = [every_n] * (nsteps // every_n) + \
            ([nsteps % every_n] if nsteps % every_n else [])
    first = update.ntimestep
    update.beginstep = first if start is None else start
    update.endstep = first + nsteps if stop is None else stop
    if update.beginstep > first or update.endstep < first + nsteps:
        raise DemError("Run command start/stop value is inconsistent with N")
    verlet = Verlet(sim)
    for k, n in enumerate(chunks):
        verlet.setup(n)
        verlet.run(n)
        verlet.cleanup()
        if update.halt is not None:
            if update.halt == "continue":
                update.halt = None
            break
        if every_cmds:
            for cmd in every_cmds:
                sim.input.one(cmd)
