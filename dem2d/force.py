"""Force: the pair style and the newton setting (LAMMPS's Force)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from .errors import DemError
from .registry import lookup

if TYPE_CHECKING:
    from .simulation import Simulation


NO_VATOM = np.zeros((0, 3))     # Pair.vatom on steps without a per-rod virial


class Force:
    def __init__(self, sim: Simulation):
        self.sim = sim
        self.pair: Pair | None = None
        self.pair_style: str | None = None
        self.pair_args: list[str] = []
        self.pair_coeffs: list[list[str]] = []
        self.newton_pair = True
        self.newton_bond = True

    def set_pair_style(self, args: Sequence[str]) -> None:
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

    def pair_coeff(self, args: Sequence[str]) -> None:
        self.pair.ensure_allocated()
        self.pair.coeff(args)
        self.pair_coeffs.append(list(args))

    def set_newton(self, args: Sequence[str]) -> None:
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

    Subclasses make their tables in ``allocate``, fill them in ``coeff`` and
    implement ``compute``; they report ``centre_cutoff()`` (largest
    centre-centre distance at which two rods of types i, j can interact) used
    for neighbor lists and ghosts.  As in LAMMPS, ``pair_style`` may come
    before the box exists: the tables are made at the first ``pair_coeff``
    (or at the run), when the number of types is known.  Everything else a
    style may offer is a method or flag here with a do-nothing default (as
    LAMMPS's virtuals), so callers never probe for attributes.
    """

    style = ""
    needs_rotation_check = False    # rotation moves contact points: skin counts it
    needs_ghost_velocity = False    # damping needs ghost v and omega
    skips_far_pairs = False         # the neighbor list keeps segment distances
    contacts_enable = False         # contacts() gives compute contact/local rows
    vatom_enable = False            # compute() tallies the per-rod virial when asked

    def __init__(self, sim: Simulation):
        self.sim = sim
        self.ntypes = 0             # known once allocated
        self.eng_vdwl = 0.0
        self.virial = np.zeros(3)   # xx, yy, xy
        self.vatom = NO_VATOM       # per-rod virial xx, yy, xy (owned + ghost rows)

    def ensure_allocated(self) -> None:
        """Make the per-type tables once the box (and so ntypes) exists."""
        if self.ntypes:
            return
        nt = self.sim.atom.ntypes
        if nt == 0:
            raise DemError("Pair_coeff command before simulation box is defined")
        self.ntypes = nt
        self.setflag = np.zeros((nt + 1, nt + 1), bool)
        self.allocate(nt + 1)

    def allocate(self, n: int) -> None:
        """Per-type tables of size ``n`` = ntypes + 1 (subclasses)."""

    def type_bounds(self, word: str) -> tuple[int, int]:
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

    def type_pairs(self, wi: str, wj: str) -> list[tuple[int, int]]:
        ilo, ihi = self.type_bounds(wi)
        jlo, jhi = self.type_bounds(wj)
        pairs = [(i, j) for i in range(ilo, ihi + 1) for j in range(max(jlo, i), jhi + 1)]
        if not pairs:
            raise DemError("Incorrect args for pair coefficients")
        return pairs

    # ---- what every style implements ------------------------------------------
    def coeff(self, args: Sequence[str]) -> None:
        """``pair_coeff I J ...``: validate and fill the per-type-pair tables."""
        raise NotImplementedError

    def init(self) -> None:
        """Before a run: check coefficients, derive what ``compute`` needs."""
        self.check_coeffs()

    def preload(self) -> None:
        """At the end of run setup: make ready what the steps use and the
        setup's force compute did not (a list, kernels: jit.preload)."""

    def centre_cutoff(self) -> np.ndarray:
        """Per type pair (ntypes+1 square), the largest centre distance that interacts."""
        raise NotImplementedError

    def compute(self, eflag: bool) -> None:
        """Forces and torques on owned and ghost rods; energy and virial if
        eflag; the per-rod virial into ``self.vatom`` when it has rows (a
        style with ``vatom_enable`` passes it to its kernel, which adds half of
        each pair's centre virial to each rod: kernels/tally.py tally_vatom)."""
        raise NotImplementedError

    def ev_setup(self, vflag_atom: bool) -> None:
        """Before ``compute``: a zeroed per-rod virial over owned and ghost rods
        on the steps a compute asked for it (LAMMPS's ev_setup with
        vflag_atom), an array without rows on the other steps."""
        if not vflag_atom:
            self.vatom = NO_VATOM
            return
        self.vatom = np.zeros((self.sim.atom.nall, 3))

    # ---- optional capabilities (do-nothing defaults) ---------------------------
    def write_restart_state(self) -> dict | None:
        """State beyond the coefficients for a restart file, or None."""
        return None

    def read_restart_state(self, state: dict) -> None:
        """Take back ``write_restart_state()``'s value (idempotent)."""

    def release(self) -> None:
        """Undo what the style set up elsewhere (internal fixes); called when replaced."""

    def extract(self, name: str) -> Any:
        """A named quantity other styles may ask for (LAMMPS's Pair::extract), or
        None.  ``"thickness"``: per-type rod thickness [distance], index = type."""
        return None

    def segment_cutoff(self) -> np.ndarray:
        """Per type pair, the segment distance beyond which rods cannot interact
        (0: no pruning by segment distance)."""
        return np.zeros((self.ntypes + 1, self.ntypes + 1))

    def report_overlaps(self) -> None:
        """At run setup: say how the rods overlap (granular styles)."""

    def explain_nonfinite(self, comm) -> None:
        """Before a non-finite force error: raise what the style knows about
        it.  ``comm``: the ranks that call it together (the world, or this
        rank alone when a deferred check reports what it found)."""

    def contacts(self, groupbit: int) -> np.ndarray:
        """Rows of compute contact/local for this rank's touching pairs."""
        raise DemError(f"Pair style {self.style} gives no contact rows")

    def check_coeffs(self) -> None:
        for i in range(1, self.ntypes + 1):
            for j in range(i, self.ntypes + 1):
                if not self.setflag[i, j]:
                    raise DemError("All pair coeffs are not set")
