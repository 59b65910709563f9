"""Scene building in the script (lattice, create_atoms, set, delete_atoms,
displace_atoms, reset_atoms): the same script in LAMMPS (one rank) and in dem2d
on 1 and 2 ranks; the written data files must agree row by row (IDs, types,
molecules, densities, centres, image flags, rod end points, velocities)."""


import numpy as np
import pytest
from lammps_ref import have_lmp, run_lmp
from scenes import data_sections, run_dem2d

pytestmark = pytest.mark.skipif(not have_lmp(), reason="LAMMPS lmp not installed")

HEAD = """units lj
dimension 2
atom_style line
"""

SCRIPTS = {
    # sq2 with an origin; single in lattice units; random with LAMMPS's Park stream
    "create": """boundary p p p
lattice sq2 0.5 origin 0.1 0.2 0
region box block 0 5 0 4 -0.5 0.5
create_box 2 box
create_atoms 1 box
create_atoms 2 single 1.3 1.7 0
create_atoms 2 random 25 4321 NULL
region r block 1 3 1 3 INF INF
create_atoms 1 random 6 777 r units box
""",
    # var/set: lattice points and random candidates kept where a formula holds
    "var": """boundary p p p
lattice sq 1.0
region box block 0 8 0 8 -0.5 0.5
create_box 2 box
variable xx internal 0.0
variable yy internal 0.0
variable disc equal "(v_xx-4)^2 + (v_yy-4)^2 < 9"
variable ring equal "(v_xx-4)^2 + (v_yy-4)^2 > 12"
create_atoms 1 box var disc set x xx set y yy
create_atoms 2 random 15 321 NULL var ring set x xx set y yy
""",
    # overlap (in lattice spacings unless units box) and maxtry; remap of a single point
    "overlap": """boundary p f p
lattice sq 0.25
region box block 0 5 0 4 -0.5 0.5
create_box 2 box
create_atoms 1 random 30 4321 NULL overlap 1.5 maxtry 5
create_atoms 2 random 30 99 NULL overlap 1.5 maxtry 50 units box
create_atoms 2 single 5.5 1 0 remap yes
create_atoms 2 single 5.5 4.5 0
""",
    # hex lattice with a basis type; every set keyword dem2d supports
    "set": """boundary p f p
lattice hex 0.6 origin 0.25 0.1 0
region box block 0 6 0 4 -0.5 0.5
create_box 3 box
create_atoms 1 box basis 2 2
region left block INF 3 INF INF INF INF
group g1 id 10:14
set atom 1*20 length 1.2
set atom 3 length 0
set group g1 theta 30
set region left vx 0.5 vy -0.25
set type 1 type/fraction 3 0.5 12345
set group g1 theta/random 777 omega 0 0 2.0 mol 4
set atom 21*30 density 2.0
set atom 5*8 density/disc 3.0
set atom 25 mass 2.5 image 1 0 0
set atom 26 length 1.0 image -2 NULL NULL
variable t atom 0.1*id
set atom 15*18 theta v_t
set atom 31*35 x 2.0 y 1.5
""",
    # deletion (region, overlap, compress yes/no), displacements, spatial ID reset
    "edit": """boundary p p p
lattice sq 0.8
region box block 0 8 0 6 -0.5 0.5
create_box 2 box
pair_style line/lj 2.5
pair_coeff * * 1.0 1.0 1.0 1.0 2.5
create_atoms 1 box
create_atoms 2 random 20 5151 NULL
set atom 1*48 length 0.9
set atom 1*48 theta 20
region hole block 2 4 2 4 INF INF
delete_atoms region hole
delete_atoms overlap 0.6 all all
group two type 2
displace_atoms two random 0.3 0.2 0 999
displace_atoms all move 1.5 -0.75 0
group low id 1:10
displace_atoms low rotate 3.0 3.0 0 0 0 1 35
delete_atoms group low compress no
reset_atoms id sort yes
""",
    # the old name, after a deletion that left gaps in the IDs
    "reset": """boundary p p p
lattice sq 1.0
region box block 0 6 0 5 -0.5 0.5
create_box 1 box
create_atoms 1 box
region inner block 1 3 1 3 INF INF
delete_atoms region inner compress no
displace_atoms all move 0.25 0.5 0
reset_atom_ids sort yes
""",
    # sort no keeps the order of the old IDs (LAMMPS: storage order, the same here)
    "reset_nosort": """boundary p p p
lattice sq 1.0
region box block 0 6 0 5 -0.5 0.5
create_box 1 box
create_atoms 1 box
create_atoms 1 single 2.5 2.5 0
set atom 31 mol 3
reset_atoms id
""",
    # 3500 random points, overlap deletion between groups and within all
    "overlap_pairs": """boundary p f p
region box block 0 60 0 50 -0.5 0.5
create_box 2 box
pair_style line/lj 2.5
pair_coeff * * 1.0 1.0 1.0 1.0 2.5
create_atoms 1 random 3000 5151 NULL
create_atoms 2 random 500 77 NULL
group two type 2
delete_atoms overlap 0.7 all two
delete_atoms overlap 0.5 all all
""",
    # custom cell, two basis types, rotated and shifted; mol yes; lattice none scale
    "custom": """boundary p p p
lattice custom 1.5 a1 1.0 0.0 0.0 a2 0.5 0.8 0.0 a3 0 0 1 basis 0.0 0.0 0.0 &
    basis 0.5 0.25 0.0 orient x 1 1 0 orient y -1 1 0 origin 0.2 0.3 0
region box block 0 6 0 5 -0.5 0.5
create_box 2 box
create_atoms 1 box basis 2 2
set type 2 mol 3
set atom 1*10 mol 4
region r block 1 3 1 3 INF INF
delete_atoms region r mol yes
lattice none 2.0
region r2 block 0 1 0 1 INF INF
delete_atoms region r2 compress no
displace_atoms all move 0.1 0.1 0
""",
    # units lattice (the default) in velocity set and change_box means the spacings
    "units": """boundary p p p
lattice hex 0.7
region box block 0 4 0 3 -0.5 0.5
create_box 1 box
create_atoms 1 box
velocity all set 0.5 -0.25 0
group g id 1:5
velocity g set 0.1 NULL 0 units box
change_box all x final 0 5 y delta -0.1 0.2 remap units lattice
change_box all triclinic xy final 0.3
""",
    # rotation about -z: centres turn by -30 degrees, rods by +30 (LAMMPS)
    "rotate_minus_z": """boundary p p p
lattice sq 1.0
region box block 0 4 0 4 -0.5 0.5
create_box 1 box
create_atoms 1 box
set atom * length 0.5
set atom * theta 10
displace_atoms all rotate 2 2 0 0 0 -2 30
""",
    # ramps along x and y, in lattice and box units
    "ramp": """boundary p f p
lattice sq 0.7
region box block 0 6 0 5 -0.5 0.5
create_box 1 box
create_atoms 1 box
displace_atoms all ramp x 0.0 1.5 y 1 4
displace_atoms all ramp y 0.05 0.3 x 0.5 5.0 units box
""",
    # a tilted box: lattice points and random candidates tested in lamda coordinates
    "triclinic": """boundary p p p
lattice hex 0.8 origin 0.1 0.1 0
region box block 0 5 0 3 -0.5 0.5
create_box 2 box
change_box all triclinic xy final 1.7 units box
create_atoms 1 box
create_atoms 2 random 40 8181 NULL
create_atoms 2 single 5.5 0.5 0
create_atoms 2 single 5.5 2.5 0
""",
    # copies from unwrapped centres; image flags and IDs as LAMMPS's
    "replicate": """boundary p f p
lattice sq 1.0
region box block 0 3 0 2 -0.5 0.5
create_box 2 box
create_atoms 1 box
set atom 1*4 length 0.8
set atom 2 theta 40 image 1 0 0 mol 2
set atom 3 mol 5 vx 0.3 omega 0 0 1
set atom 5 image -1 0 0
replicate 2 3 1
""",
    # a tilted box: copies shifted by iy xy, the tilt becomes ny xy
    "replicate_tilted": """boundary p p p
lattice sq 1.0
region box block 0 3 0 2 -0.5 0.5
create_box 1 box
create_atoms 1 box
set atom * length 0.6
set atom 2 image 1 -1 0
change_box all triclinic xy final 0.8 units box
replicate 2 2 1
""",
    # clear forgets the first scene but keeps variables
    "clear": """boundary p p p
variable n equal 7
lattice sq 1.0
region box block 0 3 0 2 -0.5 0.5
create_box 2 box
create_atoms 1 box
clear
units lj
dimension 2
atom_style line
boundary p f p
region box block 0 4 0 3 -0.5 0.5
create_box 1 box
create_atoms 1 random ${n} 31 NULL
""",
}


def _rows(path):
    s = data_sections(path)
    return {k: v[np.argsort(v[:, 0])] for k, v in s.items() if len(v)}


@pytest.mark.parametrize("name", sorted(SCRIPTS))
def test_written_data_equals_lammps(tmp_path, name):
    body = HEAD + SCRIPTS[name]
    run_lmp(body + "write_data lmp.data\n", str(tmp_path))
    ref = _rows(str(tmp_path / "lmp.data"))
    assert len(ref["Atoms"]) > 5
    for nprocs in (1, 2):
        out = f"dem2d{nprocs}.data"
        run_dem2d(body + f"write_data {out}\n", str(tmp_path), nprocs=nprocs)
        got = _rows(str(tmp_path / out))
        assert sorted(got) == sorted(ref), (nprocs, sorted(got))
        for section, want in ref.items():
            have = got[section]
            assert have.shape == want.shape, (section, nprocs)
            np.testing.assert_allclose(have, want, rtol=0, atol=1e-12,
                                       err_msg=f"{section} on {nprocs} ranks")


@pytest.mark.parametrize("name", ["create", "overlap", "clear"])
def test_two_rank_lammps_agrees(tmp_path, name):
    """LAMMPS on 2 ranks numbers created atoms by rank; after a spatial
    ``reset_atoms id sort yes`` both codes on 2 ranks agree row by row.
    (Not ``overlap_pairs``: which atom of a pair LAMMPS deletes follows its
    IDs, so its answer there changes with its rank count; dem2d gives its
    one-rank answer on any rank count.)"""
    body = HEAD + SCRIPTS[name] + "reset_atoms id sort yes\n"
    run_lmp(body + "write_data lmp2.data\n", str(tmp_path), nprocs=2)
    run_dem2d(body + "write_data dem2.data\n", str(tmp_path), nprocs=2)
    ref, got = _rows(str(tmp_path / "lmp2.data")), _rows(str(tmp_path / "dem2.data"))
    assert sorted(got) == sorted(ref)
    for section, want in ref.items():
        np.testing.assert_allclose(got[section], want, rtol=0, atol=1e-12,
                                   err_msg=section)


RUN = """boundary p p p
lattice sq 0.5
region box block 0 6 0 6 -0.5 0.5
create_box 2 box
create_atoms 1 box
set atom * length 1.2
set type 1 type/fraction 2 0.5 4242
set atom * theta/random 31
set atom * density 1.0
set atom * vx 0.2 vy -0.1 omega 0 0 0.3
set atom 1*12 vx -0.3
pair_style line/lj 2.5
pair_coeff * * 0.5 0.5 1.0 0.5 1.12
fix 1 all nve/line
timestep 0.002
run 200
"""


def test_built_scene_runs_as_lammps(tmp_path):
    """Rods made by create_atoms + set interact and move as LAMMPS's do."""
    body = HEAD + RUN
    run_lmp(body + "write_data lmp.data\n", str(tmp_path))
    ref = _rows(str(tmp_path / "lmp.data"))
    moved = np.abs(ref["Velocities"][:, 1:3] - [0.2, -0.1]).max()
    assert moved > 0.05          # the rods did collide
    for nprocs in (1, 2):
        out = f"dem2d{nprocs}.data"
        run_dem2d(body + f"write_data {out}\n", str(tmp_path), nprocs=nprocs)
        got = _rows(str(tmp_path / out))
        for section, want in ref.items():
            np.testing.assert_allclose(got[section], want, rtol=0, atol=1e-10,
                                       err_msg=f"{section} on {nprocs} ranks")


ERRORS = [
    ("create_atoms 1 single 1 1 0 mol m 5", "keyword 'mol' is not supported"),
    ("create_atoms 1 box var v", "Incomplete use of variables in create_atoms command"),
    ("set atom 1 theta 10", "Cannot set theta for atom which is not a line"),
    ("set atom 1 quat 0 0 1 10", "keyword 'quat' is not supported"),
    ("create_atoms 1 random 5 0 NULL", "seed > 0"),
    ("lattice fcc 1.0", "Lattice style incompatible with simulation dimension"),
    ("delete_atoms porosity box 0.1 1", "style 'porosity' is not supported"),
    ("displace_atoms all move 0 0 1", "non-zero dz is not supported"),
    ("clear all", "Illegal clear command"),
    ("replicate 2 2 2", "Cannot replicate 2d simulation in z dimension"),
]


@pytest.mark.parametrize("line,message", ERRORS)
def test_refused_by_name(tmp_path, line, message):
    script = HEAD + """boundary p p p
lattice sq 1.0
region box block 0 4 0 4 -0.5 0.5
create_box 1 box
create_atoms 1 box
""" + line + "\n"
    proc = run_dem2d(script, str(tmp_path), check=False)
    assert proc.returncode != 0
    err = [ln for ln in (proc.stdout + proc.stderr).splitlines() if ln.startswith("ERROR")]
    assert len(err) == 1 and message in err[0], proc.stdout[-500:]
    assert "Traceback" not in proc.stdout + proc.stderr


def test_renumbering_with_contact_history_is_refused(tmp_path):
    """History fixes store partner IDs: new IDs would silently detach them."""
    script = HEAD + """boundary p p p
lattice sq 0.5
region box block 0 4 0 4 -0.5 0.5
create_box 1 box
create_atoms 1 box
set atom * length 1.0
pair_style line/gran/hooke/history 1000.0 NULL 0.0 NULL 0.5 0
pair_coeff * * 0.5 0.5
fix 1 all nve/line
run 0
delete_atoms group all compress no
reset_atoms id
"""
    proc = run_dem2d(script, str(tmp_path), check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "Traceback" not in out
    assert "reset_atoms id: cannot renumber atom IDs while fixes store" in out, out[-800:]
