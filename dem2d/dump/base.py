"""The Dump base class: what Output and write_dump ask of every dump style
(LAMMPS's Dump), each with its default here."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from ..errors import DemError

if TYPE_CHECKING:
    from ..simulation import Simulation


class Dump:
    """A dump style registered with ``@register("dump", name)``: constructed as
    ``cls(sim, id, group, every, file, args)``; Output calls ``setup()`` at each
    run's setup, ``write()`` on the steps where ``due(step)``, ``close()`` at
    undump and exit; dump_modify calls ``modify(args)``."""

    style = ""

    def __init__(self, sim: Simulation, did: str, group: str, every: int, filename: str):
        self.sim = sim
        self.id = did
        self.group = group
        self.groupbit = sim.group.bitmask(group)
        self.every = every
        self.filename = filename
        self.first = False              # dump_modify first yes
        self.last_step = None           # step of the last frame written

    def setup(self) -> None:
        """Run setup, before the setup step's frame (nothing by default)."""

    def due(self, step: int) -> bool:
        """Whether a frame is written at ``step`` (every N steps, dump_modify first)."""
        if step == self.last_step:
            return False
        if self.first and self.last_step is None:
            return True
        return step % self.every == 0

    def write(self) -> None:
        """Write one frame (collective); every style overrides it."""
        raise NotImplementedError(f"dump {self.style} has no write()")

    def modify(self, args: Sequence[str]) -> None:
        """dump_modify keywords; a style without any refuses them."""
        raise DemError(f"Illegal dump_modify command: dump {self.style} takes no keywords")

    def close(self) -> None:
        """Flush and release the output (nothing by default)."""
