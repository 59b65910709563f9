"""The context every style receives (LAMMPS's ``LAMMPS`` + ``Pointers``).

A ``Simulation`` owns one of each subsystem and the screen/log streams.  Styles
reach everything through it: ``sim.atom``, ``sim.domain``, ``sim.comm``,
``sim.neighbor``, ``sim.force``, ``sim.modify``, ``sim.output``, ``sim.update``,
``sim.group``, ``sim.variable``, ``sim.input``.
"""

from __future__ import annotations

import sys
from typing import IO, Iterable, Sequence

from mpi4py import MPI

from .errors import DemError


class Simulation:
    def __init__(self, world: MPI.Comm | None = None, screen: IO[str] | None = sys.stdout,
                 logname: str | None = "log.dem2d", echo: str | None = None,
                 cli_vars: Iterable[tuple[str, Sequence[str]]] = ()):
        from .input import Input
        from .timer import Timer
        from .variable import Variable

        self.world = world if world is not None else MPI.COMM_WORLD
        self.me = self.world.Get_rank()
        self.nprocs = self.world.Get_size()
        self.screen = screen if self.me == 0 else None
        self.progress_shown = False   # a live progress line is on the screen
        self.logfile = None
        self.logname = None
        self.open_log(logname)
        self.timer = Timer(self)
        self.variable = Variable(self)
        self.input = Input(self)
        if echo is not None:
            self.input.set_echo(echo)
        for name, values in cli_vars:
            self.variable.set_from_cli(name, values)
        self.create_subsystems()

    def create_subsystems(self):
        """Everything the ``clear`` command resets (variables, input, log stay)."""
        from . import units as _units
        from .atom import Atom
        from .comm import Comm
        from .domain import Domain
        from .force import Force
        from .group import Group
        from .modify import Modify
        from .neighbor import Neighbor
        from .output import Output
        from .update import Update
        self.units = None  # set by `units`; LAMMPS default is lj
        self.dimension = 3
        self.atom = Atom(self)
        self.domain = Domain(self)
        self.comm = Comm(self)
        self.group = Group(self)
        self.neighbor = Neighbor(self)
        self.force = Force(self)
        self.modify = Modify(self)
        self.output = Output(self)
        self.update = Update(self)
        self.restart_pending = None   # set by read_restart until the next run
        _units.set_units(self, "lj")

    # ---- screen and log -------------------------------------------------
    def open_log(self, path: str | None, append: bool = False) -> None:
        """Switch the log file (LAMMPS ``log`` command / ``-log``); collective,
        so a log that cannot be opened stops every rank together."""
        err = None
        if self.me == 0:
            self.close_stream("logfile")
            if path not in (None, "none"):
                try:
                    self.logfile = open(path, "a" if append else "w", buffering=1)
                    self.logname = path
                except OSError as exc:
                    err = f"Cannot open logfile {path}: {exc.strerror}"
        if self.nprocs > 1:
            err = self.world.bcast(err)
        if err:
            raise DemError(err)

    def message(self, text: str, screen: bool = True, log: bool = True) -> None:
        """Print a line on rank 0 to the screen and/or the log file."""
        if self.me != 0:
            return
        if screen and self.screen is not None:
            if self.progress_shown:
                from .progress import clear
                clear(self)
            self._write("screen", text)
        if log and self.logfile is not None:
            self._write("logfile", text)

    def _write(self, which, text):
        """A line to the screen or log; a full disk or a closed pipe stops the
        run with one ERROR line (on stderr: that stream is dropped first)."""
        try:
            getattr(self, which).write(text + "\n")
        except OSError as exc:
            raise self._stream_error(which, exc)

    def _stream_error(self, which, exc):
        self.close_stream(which)
        name = f"log file {self.logname}" if which == "logfile" else "screen"
        return DemError(f"Cannot write to {name}: {exc.strerror}", collective=False)

    def close_stream(self, which):
        stream = getattr(self, which)
        setattr(self, which, None)
        if stream is not None and stream is not sys.stdout:
            try:
                stream.close()
            except OSError:
                pass

    def warning(self, text: str) -> None:
        self.message(f"WARNING: {text}")

    def flush(self) -> None:
        for which in ("screen", "logfile"):
            stream = getattr(self, which)
            if stream is not None:
                try:
                    stream.flush()
                except OSError as exc:
                    raise self._stream_error(which, exc)

    def close(self) -> None:
        self.output.close()
        self.flush()
        self.close_stream("logfile")

    # ---- helpers used by many styles -----------------------------------
    def require_box(self, what: str) -> None:
        if not self.domain.box_exist:
            raise DemError(f"{what} command before simulation box is defined")
