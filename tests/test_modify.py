"""Fix lifecycle in Modify (LAMMPS's Modify::add_fix / delete_fix semantics).

A fix replaced by one of another style is an error; a replaced or deleted fix
is released (what it set outside itself is undone, its per-rod storage leaves
``atom.extra``); a pair style that is replaced drops the internal fix it
installed.  In process, on a two-rod periodic scene.
"""

import io

import pytest
from mpi4py import MPI

import dem2d.styles  # noqa: F401  (registers the commands and styles)
from dem2d.errors import DemError
from dem2d.simulation import Simulation

SCENE = """units lj
dimension 2
atom_style line
boundary p p p
region box block 0 20 0 20 -0.5 0.5
create_box 1 box
change_box all triclinic
create_lines 2 type 1 length 2 thickness 1 density 1 seed 5
"""
GRAN_HISTORY = "pair_style line/gran/hooke/history 1000 NULL 1 NULL 0.5 0\npair_coeff * * 1 1\n"
WALL = "fix w all wall/gran hooke/history 1000 NULL 1 NULL {xmu} 0 yplane -1 NULL\n"


def simulation(extra=""):
    sim = Simulation(world=MPI.COMM_SELF, screen=io.StringIO(), logname=None)
    for line in (SCENE + extra).strip().splitlines():
        sim.input.one(line)
    return sim


def test_replacing_a_fix_by_another_style_is_an_error():
    sim = simulation(GRAN_HISTORY + "fix 1 all nve/line\n"
                     "fix 3 all deform 1 xy erate 0.1 remap v\nrun 0 post no\n")
    assert sim.domain.deform_vremap
    with pytest.raises(DemError, match="Replacing a fix, but new style != old style"):
        sim.input.one("fix 3 all viscous 0.1")
    assert sim.modify.fixes["3"].style == "deform" and sim.domain.deform_vremap


def test_replaced_and_deleted_fixes_are_released():
    sim = simulation(GRAN_HISTORY + "fix 1 all nve/line\nfix 2 all enforce2d\n"
                     "fix 3 all deform 1 xy erate 0.1 remap v\nrun 2 post no\n")
    assert sim.domain.deform_vremap and sim.domain.h_rate[2] != 0.0
    sim.input.one("fix 3 all deform 1 x scale 1.0 remap x")
    assert not sim.domain.deform_vremap and not sim.domain.h_rate.any()
    assert list(sim.modify.fixes) == ["CONTACT_HISTORY", "1", "2", "3"]   # same place
    sim.input.one("fix 3 all deform 1 xy erate 0.1 remap v")
    sim.input.one("run 1 post no")
    assert sim.domain.deform_vremap
    sim.input.one("unfix 3")
    assert not sim.domain.deform_vremap and "3" not in sim.modify.fixes


def test_per_rod_storage_follows_the_fix():
    sim = simulation(GRAN_HISTORY + WALL.format(xmu=0.5))
    wall = sim.modify.fixes["w"]
    history = sim.modify.fixes["CONTACT_HISTORY"]
    assert sim.atom.extra == [history, wall]
    sim.input.one(WALL.format(xmu=0.5).strip())          # same style, new instance
    assert sim.atom.extra == [history, sim.modify.fixes["w"]]
    assert all(f is not wall for f in sim.atom.extra)
    sim.input.one(WALL.format(xmu=0.0).strip())          # no friction: no history kept
    assert sim.atom.extra == [history]
    sim.input.one("unfix w")
    assert sim.atom.extra == [history]


def test_a_replaced_pair_style_drops_its_contact_history():
    sim = simulation(GRAN_HISTORY + "fix 1 all nve/line\nrun 1 post no\n")
    assert "CONTACT_HISTORY" in sim.modify.fixes and len(sim.atom.extra) == 1
    sim.input.one("pair_style line/gran/hooke/history 1000 NULL 1 NULL 0.5 0")
    assert "CONTACT_HISTORY" in sim.modify.fixes     # same style: history kept
    sim.input.one("pair_style line/lj 2.5")
    assert "CONTACT_HISTORY" not in sim.modify.fixes and sim.atom.extra == []
    sim.input.one("pair_coeff * * 1 1 1 1 2.5")
    sim.input.one("run 1 post no")
    assert sim.atom.extra == []


def test_compute_pe_fix_sums_the_fixes_energies():
    """As in LAMMPS, fix gravity's energy is not part of pe (no fix_modify energy):
    pe fix is exactly 0 and pe is the pair energy alone."""
    sim = simulation(GRAN_HISTORY + "fix g all gravity 1 vector 0 -1 0\nfix 1 all nve/line\n"
                     "compute pf all pe fix\ncompute pp all pe pair\n"
                     "thermo_style custom step c_pf c_pp pe\nrun 0 post no\n")
    pf = sim.modify.computes["pf"].scalar()
    pp = sim.modify.computes["pp"].scalar()
    assert pf == 0.0 and pp == sim.force.pair.eng_vdwl


def test_thickness_is_asked_of_the_current_pair_style():
    """The ParaView thickness, fix wall/gran and fix pour ask the pair style
    (extract("thickness")): after a change to line/lj nothing stale is left."""
    from dem2d.dump.vtk import type_thickness
    sim = simulation(GRAN_HISTORY.replace("pair_coeff * * 1 1", "pair_coeff * * 0.7 0.7")
                     + "fix 1 all nve/line\nrun 0 post no\n")
    assert list(type_thickness(sim)) == [0.0, 0.7]
    sim.input.one("pair_style line/lj 2.5")
    sim.input.one("pair_coeff * * 1 1 1 1 2.5")
    sim.input.one("run 0 post no")
    assert type_thickness(sim) is None
    sim.input.one(WALL.format(xmu=0.5).strip())
    with pytest.raises(DemError, match="Fix wall/gran needs the rod thickness"):
        sim.input.one("run 0 post no")
