"""The rod geometry kernels against their references: the polynomial sin and
cos of rod_ends against libm (NumPy), and the ends against the definition
end = centre -+ (l/2) (cos theta, sin theta) evaluated with libm."""

import numpy as np

from dem2d.kernels.geometry import rod_ends


def angles():
    rng = np.random.default_rng(7)
    edges = np.array([np.pi, -np.pi, np.pi / 2, -np.pi / 2, np.pi / 4, -3 * np.pi / 4,
                      0.0, -0.0, 1e-300, np.nextafter(np.pi, 0.0)])
    return np.concatenate([np.linspace(-np.pi, np.pi, 400001), rng.uniform(-np.pi, np.pi,
                                                                           200000), edges])


def test_sin_cos_within_round_off_of_libm():
    """Rods of length 2 at the origin: end2 is (cos theta, sin theta) itself."""
    th = angles()
    n = len(th)
    ends = rod_ends(np.zeros((n, 2)), np.arange(n, dtype=np.int32), np.full(n, 2.0), th, n)
    assert np.abs(ends[:, 2] - np.cos(th)).max() <= 2.3e-16
    assert np.abs(ends[:, 3] - np.sin(th)).max() <= 2.3e-16
    assert np.array_equal(ends[:, 0], -ends[:, 2]) and np.array_equal(ends[:, 1], -ends[:, 3])


def test_rod_ends_against_the_definition():
    th = angles()
    n = len(th)
    rng = np.random.default_rng(3)
    x = np.column_stack([rng.uniform(-1e3, 1e3, n), rng.uniform(-1e3, 1e3, n)])
    length = rng.uniform(0.5, 20.0, n)
    ends = rod_ends(x, np.arange(n, dtype=np.int32), length, th, n)
    h = 0.5 * length
    c, s = h * np.cos(th), h * np.sin(th)
    want = np.column_stack([x[:, 0] - c, x[:, 1] - s, x[:, 0] + c, x[:, 1] + s])
    # the half axis within 2.3e-16 h of libm's, plus one rounding of the sum
    slack = 2.3e-16 * h + np.spacing(np.abs(want).max(axis=1))
    assert np.all(np.abs(ends[:, :4] - want) <= slack[:, None])
    assert np.array_equal(ends[:, 4], h)


def test_rod_ends_of_point_particles_sit_at_the_centre():
    x = np.array([[1.5, -2.0], [3.0, 4.0]])
    line = np.array([-1, 0], np.int32)
    ends = rod_ends(x, line, np.array([2.0]), np.array([np.pi / 2]), 2)
    assert np.array_equal(ends[0], [1.5, -2.0, 1.5, -2.0, 0.0])
    np.testing.assert_allclose(ends[1], [3.0, 3.0, 3.0, 5.0, 1.0], atol=1e-15)
