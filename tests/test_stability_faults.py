"""Failure modes found by benchmarks/stability.py, each now a clear error or a
bounded cost instead of a hang or silent tunnelling."""

import math

import pytest

from gran_scenes import Scene, rods_data
from dem2d.errors import DemError
from dem2d.kernels.integrate import wrap_angle

GRAN = """pair_style line/gran/hooke 1.0e4 NULL 0.0 NULL 0.0 0
pair_coeff * * 1.0 1.0
fix 1 all nve/line
timestep {dt}
thermo 1000
"""
TC = math.pi / math.sqrt(1.0e4 / (5.0 * 5.0 / (4 * 10.0)))   # rod-end masses


@pytest.mark.parametrize("theta", [0.3, math.pi, math.pi + 1e-9, -math.pi, -3.3,
                                   7.0, -7.0, 3 * math.pi, 1e11, -1e11])
def test_wrap_angle_is_one_turn_exact_and_bounded(theta):
    w = wrap_angle(theta)
    assert -math.pi < w <= math.pi
    assert abs(math.remainder(theta - w, 2 * math.pi)) < 1e-6 * max(1, abs(theta))
    if -3 * math.pi < theta <= 3 * math.pi and not -math.pi < theta <= math.pi:
        # one turn: the same single subtraction LAMMPS's loop does
        assert w in (theta - 2 * math.pi, theta + 2 * math.pi)


def test_parallel_rods_closing_too_fast_stop_instead_of_tunnelling(tmp_path):
    # two exactly parallel rods closing side-on at 200 (each step moves 0.1)
    data = rods_data(tmp_path / "d", (0, 40, 0, 40), [(20, 18.5), (20, 21.5)], 0.0,
                     5.0, v=[(0, 100), (0, -100)])
    scene = Scene(data, GRAN.format(dt=TC / 50), boundary="p p p")
    with pytest.raises(DemError, match="overlap by more than 3/4"):
        scene.run(200)


@pytest.mark.parametrize("jump", [1.5, 2.6])
def test_parallel_rods_passing_through_in_one_step_stop(tmp_path, jump):
    """Side on, 0.05 clear of contact, closing by ``jump`` contact distances in
    the first step: they end 0.45 deep on the wrong side (no deeper than 3/4,
    not crossing) or out of reach beyond each other; the swept test sees it."""
    dt = TC / 50
    v = 0.5 * jump / dt
    data = rods_data(tmp_path / "d", (0, 40, 0, 40), [(20, 20.0), (20, 21.05)], 0.0,
                     5.0, v=[(0, v), (0, -v)])
    scene = Scene(data, GRAN.format(dt=dt), boundary="p p p")
    with pytest.raises(DemError, match=r"Crossing rods at step 1: 1 pair.*passed that "
                                       r"close during the step, first rods 1 and 2"):
        scene.run(10)


def test_wall_jumping_past_a_rod_stops_with_an_error(tmp_path):
    """A v_ wall that moves through a rod's end disc within one step leaves the
    end past its plane: an error, never a rod silently outside the wall."""
    data = rods_data(tmp_path / "d", (0, 40, 0, 40), [(20, 21.0)], 0.0, 5.0)
    body = GRAN.format(dt=TC / 50) + "variable yw equal 20.0+1.2*step\n" + \
        "fix 2 all wall/gran hooke 1.0e4 NULL 0.0 NULL 0.0 0 yplane v_yw NULL\n"
    scene = Scene(data, body)
    with pytest.raises(DemError, match="Rod 1 has an end past the plane of wall 2 at "
                                       "step 1"):
        scene.run(10)


def test_parallel_rods_at_moderate_speed_bounce(tmp_path):
    data = rods_data(tmp_path / "d", (0, 40, 0, 40), [(20, 18.5), (20, 21.5)], 0.0,
                     5.0, v=[(0, 2), (0, -2)])
    scene = Scene(data, GRAN.format(dt=TC / 50), boundary="p p p")
    scene.run(3000)
    v = scene.by_tag("v")
    assert v[0, 1] < 0 < v[1, 1]            # they came apart, elastically
    assert abs(v[0, 1] + 2) < 1e-3          # restitution 1 to O(dt^2)


def test_rod_hitting_a_wall_too_fast_stops_with_an_error(tmp_path):
    data = rods_data(tmp_path / "d", (0, 40, 0, 40), [(20, 25)], 0.0, 5.0,
                     v=[(0, -3000)])
    body = GRAN.format(dt=TC / 50) + \
        "fix 2 all wall/gran hooke 1.0e4 NULL 0.0 NULL 0.0 0 yplane 20 NULL\n"
    scene = Scene(data, body)
    with pytest.raises(DemError, match="past the plane of wall 2"):
        scene.run(400)


def test_initial_overlaps_are_reported_with_count_and_largest(tmp_path):
    # rod 2 lies parallel on rod 1, 0.6 apart: 4 end-segment terms, 40% of R = 1
    data = rods_data(tmp_path / "d", (0, 40, 0, 40), [(20, 20), (20, 20.6), (5, 5)],
                     0.0, 5.0)
    scene = Scene(data, GRAN.format(dt=TC / 50), boundary="p p p")
    scene.run(0)
    text = scene.screen.getvalue()
    assert "4 overlapping contacts at setup, largest overlap 40%" in text
    assert "WARNING: Initial overlaps up to 40%" in text
