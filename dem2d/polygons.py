"""Rigid polygons made of rods: geometry and placement (pure NumPy, no MPI).

A polygon is a closed chain of rods, one per edge, all with the molecule ID of
their body (``fix rigid molecule`` glues them).  A regular N-gon of side ``s``
has circumradius ``s / (2 sin(pi/N))``; a rectangle is given by its two sides.
Vertices are listed counter-clockwise in the body frame, the first vertex at
angle ``-pi/2 - pi/N`` so that an unrotated polygon stands on a flat edge.

``place_polygons`` draws centres and angles by random sequential addition on
the circumscribed circles (periodic minimum image where the box is periodic),
from one seeded generator: the same scene whatever the caller's rank count.
"""

import numpy as np


def regular_vertices(nsides, side):
    """Body-frame vertices (nsides, 2) of a regular polygon centred on 0."""
    nsides = int(nsides)
    if nsides < 3 or not side > 0:
        raise ValueError("a polygon needs at least 3 sides of positive length")
    r = side / (2.0 * np.sin(np.pi / nsides))
    a = -0.5 * np.pi - np.pi / nsides + 2.0 * np.pi * np.arange(nsides) / nsides
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


def rectangle_vertices(width, height):
    """Body-frame vertices (4, 2) of a width x height rectangle centred on 0."""
    if not (width > 0 and height > 0):
        raise ValueError("a rectangle needs positive sides")
    w, h = 0.5 * width, 0.5 * height
    return np.array([[-w, -h], [w, -h], [w, h], [-w, h]], float)


def polygon_rods(vertices, centres, angles, first_molecule=1):
    """Rods of polygons with the given body-frame vertices at centres (m, 2)
    rotated by angles (m,): dict(x, theta, length, molecule), edge k of body b
    running from vertex k to vertex k+1 (rod ``b * nv + k``)."""
    vertices = np.asarray(vertices, float)
    centres = np.asarray(centres, float).reshape(-1, 2)
    angles = np.asarray(angles, float).reshape(-1)
    nv = len(vertices)
    c, s = np.cos(angles), np.sin(angles)
    rot = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)   # (m, 2, 2)
    p = centres[:, None, :] + np.einsum("mij,kj->mki", rot, vertices)   # (m, nv, 2)
    q = np.roll(p, -1, axis=1)
    d = (q - p).reshape(-1, 2)
    return dict(x=0.5 * (p + q).reshape(-1, 2),
                theta=np.arctan2(d[:, 1], d[:, 0]),
                length=np.hypot(d[:, 0], d[:, 1]),
                molecule=np.repeat(np.arange(len(centres)) + first_molecule, nv))


def wrap_into_box(x, box, periodic=(True, True)):
    """Centres wrapped into an orthogonal box (xlo, xhi, ylo, yhi) and the image
    flags that unwrap them (x_unwrapped = x + image * L)."""
    x = np.array(x, float)
    image = np.zeros(x.shape, np.int64)
    for d in range(2):
        if not periodic[d]:
            continue
        lo, hi = box[2 * d], box[2 * d + 1]
        n = np.floor((x[:, d] - lo) / (hi - lo)).astype(np.int64)
        x[:, d] -= n * (hi - lo)
        image[:, d] = n
    return x, image


def place_polygons(count, radius, box, seed=0, gap=0.0, periodic=(True, True),
                   max_tries=200000, existing=None):
    """Centres (count, 2) and angles (count,) of non-overlapping discs of the
    given circumradius (scalar or per body) in box, by random sequential
    addition, also clear of ``existing`` discs (centres (m, 2), radii (m,));
    raises ValueError when the box is too full."""
    rng = np.random.default_rng(seed)
    radius = np.broadcast_to(np.asarray(radius, float), (count,))
    lo = np.array([box[0], box[2]], float)
    hi = np.array([box[1], box[3]], float)
    L = hi - lo
    pad = np.where(periodic, 0.0, radius.max() + 0.5 * gap)
    centres = np.zeros((count, 2))
    old_x, old_r = existing if existing is not None else (np.zeros((0, 2)), np.zeros(0))
    placed = 0
    tries = 0
    while placed < count:
        tries += 1
        if tries > max_tries:
            raise ValueError(f"placed only {placed} of {count} polygons")
        p = lo + pad + rng.random(2) * (L - 2 * pad)
        d = np.concatenate([centres[:placed], old_x]) - p
        for k in range(2):
            if periodic[k]:
                d[:, k] -= L[k] * np.round(d[:, k] / L[k])
        need = np.concatenate([radius[:placed], old_r]) + radius[placed] + gap
        if len(d) and np.any(np.einsum("ij,ij->i", d, d) < need * need):
            continue
        centres[placed] = p
        placed += 1
    angles = rng.uniform(-np.pi, np.pi, count)
    return centres, angles
