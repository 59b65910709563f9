"""Force: the pair style and the newton setting (LAMMPS's Force)."""

import numpy as np

from .errors import DemError
from .registry import lookup


class Force:
    def __init__(self, sim):
        self.sim = sim
        self.pair = None
        self.pair_style = None
        self.pair_args = []
        self.pair_coeffs = []
        self.newton_pair = True
        self.newton_bond = True

    def set_pair_style(self, args):
        if not args:
            raise DemError("Illegal pair_style command: missing style")
        if self.pair is not None and args[0] != self.pair_style:
            self.pair.release()         # a new style: drop what the old one installed
        if args[0] == "none":
            self.pair, self.pair_style = None, "none"
            return
        cls = lookup("pair", args[0])
        self.pair = cls(self.sim, args[1:])
        self.pair_style = args[0]
        self.pair_args = list(args[1:])     # restart files replay these
        self.pair_coeffs = []

    def pair_coeff(self, args):
        self.pair.coeff(args)
        self.pair_coeffs.append(list(args))

    def set_newton(self, args):
        """``newton pair [bond]``: one value sets both, as in LAMMPS."""
        if len(args) not in (1, 2) or any(a not in ("on", "off") for a in args):
            raise DemError("Illegal newton command: expected on or off")
        bond = args[-1] == "on"
        if self.sim.domain.box_exist and bond != self.newton_bond:
            raise DemError("Newton bond change after simulation box is defined")
        self.newton_pair = args[0] == "on"
        self.newton_bond = bond


class Pair:
    """Base for pair styles: per-type-pair tables validated once at ``pair_coeff``.

    Subclasses fill tables in ``coeff`` and implement ``compute``; they report
    ``centre_cutoff()`` (largest centre-centre distance at which two rods of
    types i, j can interact) used for neighbor lists and ghosts.
    """

    needs_rotation_check = False
    needs_ghost_velocity = False

    def __init__(self, sim):
        self.sim = sim
        nt = sim.atom.ntypes
        if nt == 0:
            raise DemError("Pair_style command before simulation box is defined")
        self.ntypes = nt
        self.setflag = np.zeros((nt + 1, nt + 1), bool)
        self.eng_vdwl = 0.0
        self.virial = np.zeros(3)   # xx, yy, xy

    def type_bounds(self, word):
        """LAMMPS type ranges: ``*``, ``n*``, ``*n``, ``m*n``, or a number."""
        nt = self.ntypes
        try:
            if "*" not in word:
                lo = hi = int(word)
            else:
                a, b = word.split("*", 1)
                lo = int(a) if a else 1
                hi = int(b) if b else nt
        except ValueError:
            raise DemError(f"Invalid type range {word} in pair_coeff")
        if lo < 1 or hi > nt or lo > hi:
            raise DemError(f"Numeric index {word} is out of bounds (1-{nt})")
        return lo, hi

    def type_pairs(self, wi, wj):
        ilo, ihi = self.type_bounds(wi)
        jlo, jhi = self.type_bounds(wj)
        pairs = [(i, j) for i in range(ilo, ihi + 1) for j in range(max(jlo, i), jhi + 1)]
        if not pairs:
            raise DemError("Incorrect args for pair coefficients")
        return pairs

    def release(self):
        """Undo what the style set up elsewhere (internal fixes); called when replaced."""

    def check_coeffs(self):
        for i in range(1, self.ntypes + 1):
            for j in range(i, self.ntypes + 1):
                if not self.setflag[i, j]:
                    raise DemError("All pair coeffs are not set")
