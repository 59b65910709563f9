"""``fix ID group halt N attribute operator avalue [error hard|soft|continue] [message yes|no] [path P]``.

Every N steps the attribute (``v_name``, an equal-style variable;
``tlimit``, seconds since the run started; ``diskfree``, megabytes free where
``path`` points) is compared with avalue.  When the condition holds: ``hard``
stops with an error; ``soft`` (the default) ends this run after the step and
skips later ``run`` commands; ``continue`` ends this run only; as LAMMPS, the
message ``Fix halt condition for fix-id ID met on step S with value V`` is
printed unless ``message no``.  ``bondmax`` is refused: rods have no bonds.
"""

import shutil

from mpi4py import MPI

from ..args import Args
from ..errors import DemError
from ..modify import Fix
from ..registry import register

OPERATORS = {"<": lambda a, b: a < b, "<=": lambda a, b: a <= b,
             ">": lambda a, b: a > b, ">=": lambda a, b: a >= b,
             "==": lambda a, b: a == b, "!=": lambda a, b: a != b,
             "|^": lambda a, b: (a == 0.0) != (b == 0.0)}


@register("fix", "halt")
class FixHalt(Fix):
    hooks = ("end_of_step",)

    def __init__(self, sim, fid, group, args):
        super().__init__(sim, fid, group, args)
        a = Args(args, "fix halt")
        self.nevery = a.integer("N", lo=1)
        attr = a.word("attribute")
        if attr == "bondmax":
            raise DemError("Fix halt bondmax is not supported: dem2d has no bonds")
        if attr.startswith("v_"):
            self.variable = attr[2:]
            self.check_variable()
        elif attr in ("tlimit", "diskfree"):
            self.variable = None
        else:
            raise DemError(f"Invalid fix halt attribute {attr}")
        self.attribute = attr
        op = a.word("operator")
        if op not in OPERATORS:
            raise DemError(f"Invalid fix halt operator {op}")
        self.test = OPERATORS[op]
        self.avalue = a.number("avalue")
        self.mode, self.show, self.path = "soft", True, "."
        while a.more():
            key = a.word("keyword")
            if key == "error":
                self.mode = a.choice("error", ("hard", "soft", "continue"))
            elif key == "message":
                self.show = a.yes_no("message")
            elif key == "path":
                self.path = a.word("path")
            else:
                a.unknown(key)

    def check_variable(self):
        var = self.sim.variable
        if not var.exists(self.variable):
            raise DemError("Could not find fix halt variable name")
        if var.is_atom_style(self.variable):
            raise DemError("Fix halt variable is not equal-style variable")

    def init(self):
        if self.variable is not None:
            self.check_variable()
        if self.attribute == "diskfree" and self.disk_free() < 0:
            raise DemError("Disk limit not supported by OS or illegal path")

    def wants_energy(self, step):
        return step % self.nevery == 0

    def disk_free(self):
        try:
            free = shutil.disk_usage(self.path).free / 1048576.0
        except OSError:
            free = -1.0
        return self.sim.world.bcast(free, root=0)

    def attribute_value(self):
        if self.variable is not None:
            return float(self.sim.variable.compute_equal(self.variable))
        if self.attribute == "diskfree":
            return self.disk_free()
        update = self.sim.update
        return self.sim.world.bcast(MPI.Wtime() - update.run_start, root=0)

    def end_of_step(self):
        sim = self.sim
        step = sim.update.ntimestep
        if step % self.nevery:
            return
        value = self.attribute_value()
        if not self.test(value, self.avalue):
            return
        shown = repr(value).removesuffix(".0")      # fmt's {} of a double
        text = f"Fix halt condition for fix-id {self.id} met on step {step} with value " \
               f"{shown}"
        if self.mode == "hard":
            raise DemError(text)
        if self.show:
            sim.message(text)
        sim.update.halt = self.mode
