"""``fix ID group print N string [file F | append F] [screen yes|no] [title T]``.

Every N steps (and at a run's setup when the step is a multiple of N), the
string is printed with its ``$`` variables substituted then, as LAMMPS: on
screen and log unless ``screen no``, and to the file if one is given (after a
title line, ``# Fix print output for fix ID`` by default).
"""

from ..args import Args
from ..errors import DemError
from ..modify import Fix
from ..registry import register


@register("fix", "print")
class FixPrint(Fix):
    hooks = ("end_of_step",)

    def __init__(self, sim, fid, group, args):
        super().__init__(sim, fid, group, args)
        a = Args(args, "fix print")
        if a.peek() is not None and a.peek().startswith("v_"):
            raise DemError("Fix print with a variable N is not supported by dem2d")
        self.nevery = a.integer("N", lo=1)
        self.text = a.word("string")
        path, mode, self.screen = None, "w", True
        title = f"# Fix print output for fix {fid}"
        while a.more():
            key = a.word("keyword")
            if key in ("file", "append"):
                path, mode = a.word("file name"), "w" if key == "file" else "a"
            elif key == "screen":
                self.screen = a.yes_no("screen")
            elif key == "title":
                title = a.word("title")
            else:
                a.unknown(key)
        self.fh = None
        if path is not None and sim.me == 0:
            try:
                self.fh = open(path, mode)  # noqa: SIM115 (kept open)
            except OSError as exc:
                raise DemError(f"Cannot open fix print file {path}: {exc.strerror}",
                               collective=False) from None
            self.fh.write(title + "\n")
            self.fh.flush()
        self.next_print = None

    def init(self):
        step = self.sim.update.ntimestep
        self.next_print = step if step % self.nevery == 0 else \
            (step // self.nevery + 1) * self.nevery

    def wants_energy(self, step):
        return step == self.next_print

    def setup(self):
        self.end_of_step()

    def end_of_step(self):
        sim = self.sim
        step = sim.update.ntimestep
        if step != self.next_print:
            return
        text = sim.input.substitute(self.text, quotes=False)
        self.next_print = (step // self.nevery + 1) * self.nevery
        if self.screen:
            sim.message(text)
        if self.fh is not None:
            self.fh.write(text + "\n")
            self.fh.flush()

    def release(self):
        if self.fh is not None:
            self.fh.close()
            self.fh = None
