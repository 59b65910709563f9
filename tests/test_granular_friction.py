"""Friction of sliding impacts against rigid-body impulse theory.

A rod that slides across the contact for the whole impact receives a
tangential impulse J_t = -xmu J_n (J_n the normal impulse) whatever the
contact law, and Coulomb friction never pushes along the slip, so the sliding
rod's tangential speed never grows.  Checked for every style and every
damping mode (classic gamma_n and coeff_restitution, dampflag 0 and 1), for a
rod landing flat on a floor (fix wall/gran, two contacts) and a rod falling
tip first onto the middle of another (a T; the pair style).  The slip stays
positive throughout: v_t = 3 against xmu (1 + e) v_n = 0.2 and the spin the
friction adds (checked at the end); for the T only J_t and the spin are
checked (rod 2 tilts under the off-centre push, so rod 1's v_x is not the
tangential motion alone).  Plain ``hooke`` with dampflag 0 has no
tangential force at all (its friction is the capped tangential damping, as
LAMMPS's gran/hooke): J_t = 0 there.
"""

import math

import pytest

from gran_scenes import Scene, rods_data

BOX = (-50.0, 50.0, -50.0, 50.0)
XMU = 0.1
KN = {"hooke": 1.0e4, "hooke/history": 1.0e4, "hertz/history": 4.0e4}
MODELS = ["hooke", "hooke/history", "hertz/history"]
# (gamma_n slot, keywords): a dashpot pulls the rods together at the end of
# a collision (F_n < 0: 0.1% of J_n at e = 0.9, 3.4% at e = 0.5), where
# Coulomb friction still acts (xmu |F_n|, as LAMMPS), so impulse theory is
# tested at e ~ 0.9 and, for strong damping, with limit_damping
DAMPING = [("2.0", ""), ("0.9", " damping coeff_restitution"),
           ("0.5", " limit_damping damping coeff_restitution")]


def law(model, damping, dampflag):
    """The history styles saturate on their spring (gamma_t NULL); plain hooke's
    friction is its tangential damping, made strong enough to saturate."""
    gamma, keyword = damping
    gammat = "100.0" if model == "hooke" else "NULL"
    return f"{model} {KN[model]:g} NULL {gamma} {gammat} {XMU} {dampflag}{keyword}"


def body(pair, wall, dt):
    return f"""pair_style line/gran/{pair}
pair_coeff * * 1.0 1.0
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/line
{wall}
timestep {dt}
thermo 0
"""


def check_impulse(model, dampflag, jn, jt):
    if model == "hooke" and dampflag == 0:
        assert abs(jt) < 1e-3 * jn       # (the normal of a tilting rod 2 aside)
        return False
    assert abs(-jt / (XMU * jn) - 1) < 0.02, (jt, jn)
    return True


def sliding_impact(scene, rod, steps, chunk=25):
    """Run through the impact; return (J_n, J_t, largest v_x seen) of ``rod``."""
    m = scene.by_tag("rmass")[rod]
    v0 = scene.by_tag("v")[rod].copy()
    vmax = v0[0]
    for _ in range(steps // chunk):
        scene.run(chunk)
        vmax = max(vmax, scene.by_tag("v")[rod, 0])
    v1 = scene.by_tag("v")[rod]
    return m * (v1[1] - v0[1]), m * (v1[0] - v0[0]), vmax


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("damping", DAMPING)
@pytest.mark.parametrize("dampflag", [0, 1])
def test_rod_sliding_flat_onto_a_floor(tmp_path, model, damping, dampflag):
    y0 = 0.5 + 1e-4
    path = rods_data(tmp_path / "data.f", BOX, [[0.0, y0]], [0.0], 5.0,
                     v=[[3.0, -1.0]])
    wall = f"fix 2 all wall/gran {law(model, damping, dampflag)} yplane 0.0 NULL"
    scene = Scene(path, body(law("hooke", ("0.0", ""), 0), wall, 1e-4))
    jn, jt, vmax = sliding_impact(scene, 0, 3000)
    assert jn > 5.0                                           # it bounced
    assert scene.by_tag("x")[0, 1] > 0.5 + 1e-3               # and left the floor
    assert vmax <= 3.0 + 1e-12, vmax                          # never along the slip
    check_impulse(model, dampflag, jn, jt)
    omega = scene.by_tag("omega")[0]
    assert scene.by_tag("v")[0, 0] + 0.5 * omega > 2.0        # slid all the way


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("damping", DAMPING)
@pytest.mark.parametrize("dampflag", [0, 1])
def test_rod_tip_sliding_across_a_rod(tmp_path, model, damping, dampflag):
    ya = 2.5 + 1.0 + 1e-4
    path = rods_data(tmp_path / "data.t", BOX, [[0.0, ya], [0.0, 0.0]],
                     [math.pi / 2, 0.0], 5.0, v=[[3.0, -1.0], [0.0, 0.0]])
    scene = Scene(path, body(law(model, damping, dampflag), "", 1e-4))
    jn, jt, _ = sliding_impact(scene, 0, 3000)
    assert jn > 2.5
    if not check_impulse(model, dampflag, jn, jt):
        return
    # the friction at the tip spins rod 1: I dw = 3 J_t (the contact point is
    # l/2 + d/2 below the centre)
    inertia = 5.0 * 25.0 / 12.0
    omega = scene.by_tag("omega")[0]
    assert abs(omega / (3.0 * jt / inertia) - 1) < 0.03, omega
