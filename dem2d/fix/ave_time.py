"""``fix ID group ave/time Nevery Nrepeat Nfreq value ... [keyword args ...]``.

LAMMPS's time averages of global values (c_ID, c_ID[i], f_ID, f_ID[i],
v_name): on every Nfreq-th step, the mean of Nrepeat samples taken Nevery
steps apart, ending on that step; ``ave one`` reports that mean, ``running``
the mean of all of them so far, ``window M`` the mean of the last M.
``mode scalar`` averages scalars (a row per Nfreq step in ``file``),
``mode vector`` averages whole global vectors (a block of rows per step).
Keywords: mode, ave, start, file, append, format, title1, title2, title3.
"""

import numpy as np

from ..args import Args
from ..errors import DemError
from ..modify import Fix
from ..registry import register
from .global_values import GlobalValue, is_reference

NAME = "fix ave/time"
REFUSED = ("off", "overwrite")


@register("fix", "ave/time")
class FixAveTime(Fix):
    hooks = ("end_of_step",)

    def __init__(self, sim, fid, group, args):
        super().__init__(sim, fid, group, args)
        a = Args(args, NAME)
        self.nevery = a.integer("Nevery", lo=1)
        self.nrepeat = a.integer("Nrepeat", lo=1)
        self.nfreq = a.integer("Nfreq", lo=1)
        words = []
        while a.more() and is_reference(a.peek()):
            words.append(a.word("value"))
        if not words:
            raise a.error("no values to average")
        self.mode, self.ave, self.nwindow, self.start = "scalar", "one", 0, 0
        path, append, self.format = None, False, " %g"
        titles = [f"# Time-averaged data for fix {fid}", None, None]
        while a.more():
            key = a.word("keyword")
            if key == "mode":
                self.mode = a.choice("mode", ("scalar", "vector"))
            elif key == "ave":
                self.ave = a.choice("ave", ("one", "running", "window"))
                if self.ave == "window":
                    self.nwindow = a.integer("window M", lo=1)
            elif key == "start":
                self.start = a.integer("start", lo=0)
            elif key in ("file", "append"):
                path, append = a.word("file name"), key == "append"
            elif key == "format":
                self.format = a.word("format")      # verbatim, as LAMMPS
            elif key in ("title1", "title2", "title3"):
                titles[int(key[-1]) - 1] = a.word(key)
            elif key in REFUSED:
                raise DemError(f"Fix ave/time keyword {key} is not supported by dem2d")
            else:
                a.unknown(key)
        if self.nfreq % self.nevery or (self.nrepeat - 1) * self.nevery >= self.nfreq:
            raise a.error("Nfreq must be a multiple of Nevery and > (Nrepeat-1)*Nevery")
        self.values = [GlobalValue(sim, w, NAME) for w in words]
        for v in self.values:
            v.check_scalar() if self.mode == "scalar" else v.check_vector()
        if path is not None and path.endswith((".yaml", ".yml")):
            raise DemError("Fix ave/time YAML files are not supported by dem2d")
        if self.mode == "scalar":       # LAMMPS's extscalar / extlist
            self.extlist = [v.extensive for v in self.values]
            self.extensive = self.extlist[0]
        else:                           # a vector: the compute's extvector
            src = self.values[0].source()
            self.extvector = bool(getattr(src, "extvector", src.extensive))
        self.nrows = len(self.values[0].column()) if self.mode == "vector" else 1
        if self.mode == "vector" and any(len(v.column()) != self.nrows
                                         for v in self.values):
            raise DemError("Fix ave/time columns are inconsistent lengths")
        self.sum = np.zeros((self.nrows, len(self.values)))
        self.total = np.zeros_like(self.sum)
        self.history = []
        self.irepeat = 0
        self.norm = 0
        self.nvalid = self.next_valid()
        self.fh = None
        if path is not None and sim.me == 0:
            self.fh = self.open(path, append, titles, words)

    def open(self, path, append, titles, words):
        try:
            fh = open(path, "a" if append else "w")  # noqa: SIM115 (kept open)
        except OSError as exc:
            raise DemError(f"Cannot open fix ave/time file {path}: {exc.strerror}",
                           collective=False) from None
        names = " ".join(words)
        if self.mode == "scalar":
            lines = [titles[0], titles[1] or f"# TimeStep {names}"]
        else:
            lines = [titles[0], titles[1] or "# TimeStep Number-of-rows",
                     titles[2] or f"# Row {names}"]
        fh.write("".join(ln + "\n" for ln in lines))
        fh.flush()
        return fh

    def next_valid(self):
        """The first step that samples, as LAMMPS: the last Nrepeat-1 samples
        before the next multiple of Nfreq (at or after ``start``)."""
        step = self.sim.update.ntimestep
        nvalid = (step // self.nfreq) * self.nfreq + self.nfreq
        while nvalid < self.start:
            nvalid += self.nfreq
        if nvalid - self.nfreq == step and self.nrepeat == 1:
            return step
        nvalid -= (self.nrepeat - 1) * self.nevery
        return nvalid + self.nfreq if nvalid < step else nvalid

    def init(self):
        for v in self.values:
            v.source()
        if self.nvalid < self.sim.update.ntimestep:
            self.irepeat = 0
            self.nvalid = self.next_valid()
        thermo = self.sim.output.thermo
        if any(w.startswith(f"f_{self.id}") and w[len(self.id) + 2:][:1] in ("", "[")
               for w in thermo.keywords) and thermo.every % self.nfreq:
            raise DemError(f"Thermo and fix {self.id} not computed at compatible times")

    def wants_energy(self, step):
        return step == self.nvalid

    def setup(self):
        self.end_of_step()

    def end_of_step(self):
        step = self.sim.update.ntimestep
        if step != self.nvalid:
            return
        if self.irepeat == 0:
            self.sum[:] = 0.0
        for j, v in enumerate(self.values):
            self.sum[:, j] += v.value() if self.mode == "scalar" else v.column()
        self.irepeat += 1
        if self.irepeat < self.nrepeat:
            self.nvalid += self.nevery
            return
        self.irepeat = 0
        self.nvalid = step + self.nfreq - (self.nrepeat - 1) * self.nevery
        mean = self.sum / float(self.nrepeat)
        if self.ave == "one":
            self.total[:] = mean
            self.norm = 1
        elif self.ave == "running":
            self.total += mean
            self.norm += 1
        else:
            self.total += mean
            self.history.append(mean)
            if len(self.history) > self.nwindow:
                self.total -= self.history.pop(0)
            self.norm = len(self.history)
        if self.fh is not None:
            self.write(step)

    def write(self, step):
        avg = self.total / self.norm
        try:
            if self.mode == "scalar":
                text = f"{step}" + "".join(self.format % x for x in avg[0]) + "\n"
            else:
                text = f"{step} {self.nrows}\n" + "".join(
                    f"{i + 1}" + "".join(self.format % x for x in row) + "\n"
                    for i, row in enumerate(avg))
        except (TypeError, ValueError):
            raise DemError(f"Invalid fix ave/time format '{self.format}'",
                           collective=False) from None
        self.fh.write(text)
        self.fh.flush()

    # ---- the fix's own global values (for thermo, variables, other fixes) ----
    def scalar(self):
        return float(self.total[0, 0] / self.norm) if self.norm else 0.0

    def vector(self):
        avg = self.total / self.norm if self.norm else self.total
        return avg[0] if self.mode == "scalar" else avg[:, 0]

    def release(self):
        if self.fh is not None:
            self.fh.close()
            self.fh = None
