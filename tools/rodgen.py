"""Random non-crossing rod configurations and LAMMPS ``atom_style line`` data files.

Pure NumPy, no MPI.  Conventions follow LAMMPS ``atom_style line`` in 2d:

* a rod is a centre ``x``, an angle ``theta`` and a length ``l``;
  ``t = (cos theta, sin theta)``, ``end1 = x - l/2 t``, ``end2 = x + l/2 t``,
  so ``theta`` is the angle of ``end2 - end1``;
* mass = density * length (the ``density`` column of ``Atoms # line`` is a
  mass per unit length for a line particle);
* the box is square and periodic, z bounds -0.5 0.5.

``random_rods`` does random sequential addition (RSA): candidates are drawn
uniformly in position and angle and kept only if their segment stays at least
``thickness + min_gap`` away from every rod already placed (periodic minimum
image).  Candidates are processed in vectorised batches, looked up on a cell
grid of side >= ``length + thickness + min_gap`` so the cost is O(n) per batch
and the whole fill is quick for n = 10^5.
"""

import numpy as np

__all__ = [
    "segment_distance",
    "rod_endpoints",
    "min_pair_distance_bruteforce",
    "random_rods",
    "thermal_velocities",
    "write_data",
    "line_geometry_from_ends",
    "endpoints_not_shorter",
]


# ---------------------------------------------------------------------------
# geometry
# ---------------------------------------------------------------------------

def _point_segment_dist2(p, a, b):
    """Squared distance from points p to segments [a, b]; arrays (..., 2)."""
    ab = b - a
    ap = p - a
    denom = np.einsum("...i,...i->...", ab, ab)
    num = np.einsum("...i,...i->...", ap, ab)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(denom > 0.0, num / np.where(denom > 0.0, denom, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    d = ap - t[..., None] * ab
    return np.einsum("...i,...i->...", d, d)


def _cross(u, v):
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def segment_distance(p1, q1, p2, q2):
    """Minimum distance between 2d segments [p1, q1] and [p2, q2].

    All arguments are arrays of shape (..., 2) (broadcastable); returns an array
    of shape (...).  Segments that cross (or touch) are at distance 0; otherwise
    the minimum is attained at an endpoint of one of the two segments.
    """
    p1 = np.asarray(p1, dtype=float)
    q1 = np.asarray(q1, dtype=float)
    p2 = np.asarray(p2, dtype=float)
    q2 = np.asarray(q2, dtype=float)
    d2 = np.minimum(
        np.minimum(_point_segment_dist2(p1, p2, q2), _point_segment_dist2(q1, p2, q2)),
        np.minimum(_point_segment_dist2(p2, p1, q1), _point_segment_dist2(q2, p1, q1)),
    )
    # proper crossing: the endpoints of each segment lie strictly on opposite
    # sides of the other (touching / collinear cases give d2 == 0 above).
    r = q1 - p1
    s = q2 - p2
    o1 = _cross(r, p2 - p1)
    o2 = _cross(r, q2 - p1)
    o3 = _cross(s, p1 - p2)
    o4 = _cross(s, q1 - p2)
    crossing = (o1 * o2 < 0.0) & (o3 * o4 < 0.0)
    return np.where(crossing, 0.0, np.sqrt(d2))


def rod_endpoints(x, theta, length):
    """(end1, end2), each (n, 2), for centres x (n, 2), angles and lengths."""
    x = np.asarray(x, dtype=float)
    theta = np.asarray(theta, dtype=float)
    length = np.broadcast_to(np.asarray(length, dtype=float), theta.shape)
    h = 0.5 * length[:, None] * np.stack([np.cos(theta), np.sin(theta)], axis=1)
    return x - h, x + h


def _pair_distance(xi, ti, li, xj, tj, lj, box_len):
    """Periodic distance between rod i and rod j (arrays over pairs).

    Rod i is put at the origin and rod j at its minimum-image centre offset.
    When the box is too small for the minimum image to be the only candidate
    (box side < 2 * interaction range), the 3x3 images are also checked.
    """
    lx, ly = box_len
    dx = xj - xi
    dx[:, 0] -= lx * np.rint(dx[:, 0] / lx)
    dx[:, 1] -= ly * np.rint(dx[:, 1] / ly)
    hi = 0.5 * li[:, None] * np.stack([np.cos(ti), np.sin(ti)], axis=1)
    hj = 0.5 * lj[:, None] * np.stack([np.cos(tj), np.sin(tj)], axis=1)
    reach = np.max(li, initial=0.0) + np.max(lj, initial=0.0)
    if 2.0 * reach < min(lx, ly) - 1e-12 or len(xi) == 0:
        return segment_distance(-hi, hi, dx - hj, dx + hj)
    best = None
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            c = dx + np.array([sx * lx, sy * ly])
            d = segment_distance(-hi, hi, c - hj, c + hj)
            best = d if best is None else np.minimum(best, d)
    return best


def min_pair_distance_bruteforce(rods):
    """All-pairs (O(n^2)) minimum periodic segment distance; for checking only."""
    x = np.asarray(rods["x"], dtype=float)
    th = np.asarray(rods["theta"], dtype=float)
    ln = np.asarray(rods["length"], dtype=float)
    xlo, xhi, ylo, yhi = rods["box"]
    n = len(th)
    i, j = np.triu_indices(n, k=1)
    out = np.inf
    chunk = 200000
    for s in range(0, len(i), chunk):
        a, b = i[s:s + chunk], j[s:s + chunk]
        d = _pair_distance(x[a], th[a], ln[a], x[b], th[b], ln[b], (xhi - xlo, yhi - ylo))
        out = min(out, float(d.min()))
    return out


# ---------------------------------------------------------------------------
# random sequential addition on a cell grid
# ---------------------------------------------------------------------------

class _Grid:
    """Rods binned by centre into an ncx x ncy periodic cell grid.

    Stored as tables ``ids[cell, k]`` (-1 = empty) and ``px, py[cell, k]``
    (NaN = empty) with ``count[cell]``, so rods can be added in vectorised
    batches without re-sorting, and a query gathers dense (m, 9, cap) blocks.
    Row ``ncell`` is an always-empty dummy cell (used on tiny grids where a
    3x3 neighbourhood would list the same cell twice).
    """

    def __init__(self, box, cell_min):
        xlo, xhi, ylo, yhi = box
        self.lo = np.array([xlo, ylo])
        self.len = np.array([xhi - xlo, yhi - ylo])
        self.nc = np.maximum(1, np.floor(self.len / cell_min).astype(np.int64))
        self.csize = self.len / self.nc
        ncell = int(self.nc[0] * self.nc[1])
        self.ids = np.full((ncell + 1, 1), -1, dtype=np.int64)
        self.px = np.full((ncell + 1, 1), np.nan)
        self.py = np.full((ncell + 1, 1), np.nan)
        self.count = np.zeros(ncell + 1, dtype=np.int64)
        # the 3x3 neighbourhood of each cell (periodic)
        cx, cy = np.divmod(np.arange(ncell), self.nc[1])
        nb, shx, shy = [], [], []
        for ox in (-1, 0, 1):
            for oy in (-1, 0, 1):
                nx, ny = cx + ox, cy + oy
                nb.append((nx % self.nc[0]) * self.nc[1] + ny % self.nc[1])
                # image shift that brings the neighbour cell next to this one
                shx.append(np.where(nx < 0, -self.len[0],
                                    np.where(nx >= self.nc[0], self.len[0], 0.0)))
                shy.append(np.where(ny < 0, -self.len[1],
                                    np.where(ny >= self.nc[1], self.len[1], 0.0)))
        nb = np.stack(nb, axis=1)
        # grids of at least 3 x 3 cells: each neighbour is distinct and the
        # shift gives the minimum image; smaller grids list every cell once
        # and rely on explicit minimum-image wrapping
        self.small = bool(self.nc.min() < 3)
        if self.small:
            nb.sort(axis=1)
            dup = np.zeros_like(nb, dtype=bool)
            dup[:, 1:] = nb[:, 1:] == nb[:, :-1]
            nb[dup] = ncell
        self.nbr = nb
        self.shx = np.stack(shx, axis=1)[:, :, None]
        self.shy = np.stack(shy, axis=1)[:, :, None]

    def empty_copy(self):
        """A new empty grid sharing this one's geometry tables."""
        g = object.__new__(_Grid)
        g.__dict__.update(self.__dict__)
        rows = self.ids.shape[0]
        g.ids = np.full((rows, 1), -1, dtype=np.int64)
        g.px = np.full((rows, 1), np.nan)
        g.py = np.full((rows, 1), np.nan)
        g.count = np.zeros(rows, dtype=np.int64)
        return g

    def cell_of(self, x):
        c = np.floor((x - self.lo) / self.csize).astype(np.int64)
        c[:, 0] %= self.nc[0]
        c[:, 1] %= self.nc[1]
        return c[:, 0] * self.nc[1] + c[:, 1]

    def add(self, x, ids):
        """Insert rods with centres x (m, 2) and indices ids (m,)."""
        if len(ids) == 0:
            return
        cell = self.cell_of(x)
        order = np.argsort(cell, kind="stable")
        cell, ids, x = cell[order], np.asarray(ids)[order], x[order]
        first = np.searchsorted(cell, cell, side="left")
        pos = self.count[cell] + np.arange(len(cell)) - first
        need = int(pos.max()) + 1
        if need > self.ids.shape[1]:
            extra = need - self.ids.shape[1]
            rows = self.ids.shape[0]
            self.ids = np.hstack([self.ids, np.full((rows, extra), -1, dtype=np.int64)])
            self.px = np.hstack([self.px, np.full((rows, extra), np.nan)])
            self.py = np.hstack([self.py, np.full((rows, extra), np.nan)])
        self.ids[cell, pos] = ids
        self.px[cell, pos] = x[:, 0]
        self.py[cell, pos] = x[:, 1]
        np.add.at(self.count, cell, 1)

    def close_pairs(self, xq, reach, exclude_later=False, own_cell_only=False):
        """Pairs (query q, stored s) with periodic centre distance < reach,
        looked up in the 3x3 cells around each query; also returns the
        minimum-image offset (dx, dy) = x[s] - xq[q].  With exclude_later,
        only pairs with s < q are kept (queries = the stored rods)."""
        if len(xq) == 0 or self.count.max() == 0:
            z = np.zeros(0, dtype=np.int64)
            return z, z, np.zeros(0), np.zeros(0)
        cq = self.cell_of(xq)
        rows = self.nbr[cq]                               # (m, 9)
        lx, ly = self.len
        if own_cell_only and not self.small:
            rows = cq[:, None]
            dx = np.take(self.px, rows, axis=0) - xq[:, 0, None, None]
            dy = np.take(self.py, rows, axis=0) - xq[:, 1, None, None]
        elif self.small:
            dx = np.take(self.px, rows, axis=0) - xq[:, 0, None, None]     # (m, 9, cap)
            dy = np.take(self.py, rows, axis=0) - xq[:, 1, None, None]
            dx -= lx * np.rint(dx / lx)
            dy -= ly * np.rint(dy / ly)
        else:
            dx = np.take(self.px, rows, axis=0) + (
                np.take(self.shx, cq, axis=0) - xq[:, 0, None, None])
            dy = np.take(self.py, rows, axis=0) + (
                np.take(self.shy, cq, axis=0) - xq[:, 1, None, None])
        r2 = reach * reach
        shifts = [(0, 0)] if min(lx, ly) > 2.0 * reach else \
            [(sx, sy) for sx in (-1, 0, 1) for sy in (-1, 0, 1)]
        sid = np.take(self.ids, rows, axis=0)
        if exclude_later:
            later = sid >= np.arange(len(xq))[:, None, None]
        out = ([], [], [], [])
        for sx, sy in shifts:
            ex = dx + sx * lx if sx else dx
            ey = dy + sy * ly if sy else dy
            keep = ex * ex + ey * ey < r2                 # NaN (empty) -> False
            if exclude_later:
                keep &= ~later
            q = np.nonzero(keep)[0]
            for lst, arr in zip(out, (q, sid[keep], ex[keep], ey[keep])):
                lst.append(arr)
        if len(shifts) == 1:
            return tuple(lst[0] for lst in out)
        return tuple(np.concatenate(lst) for lst in out)


def _seg_dist_rel(dx, dy, ci, si, hi, cj, sj, hj):
    """Distance between segment A (centre 0, unit direction (ci, si), half
    length hi) and segment B (centre (dx, dy), direction (cj, sj), half hj).
    Component-wise version of ``segment_distance`` for the RSA inner loop."""
    def pt_a(px, py):       # squared distance from P to A
        t = np.clip(px * ci + py * si, -hi, hi)
        ex, ey = px - t * ci, py - t * si
        return ex * ex + ey * ey

    def pt_b(px, py):       # squared distance from P to B
        qx, qy = px - dx, py - dy
        t = np.clip(qx * cj + qy * sj, -hj, hj)
        ex, ey = qx - t * cj, qy - t * sj
        return ex * ex + ey * ey

    bx1, by1 = dx - hj * cj, dy - hj * sj
    bx2, by2 = dx + hj * cj, dy + hj * sj
    ax, ay = hi * ci, hi * si
    d2 = np.minimum(np.minimum(pt_a(bx1, by1), pt_a(bx2, by2)),
                    np.minimum(pt_b(ax, ay), pt_b(-ax, -ay)))
    # crossing: B's ends on opposite sides of A's line and vice versa
    o1 = ci * by1 - si * bx1
    o2 = ci * by2 - si * bx2
    o3 = cj * (ay - dy) - sj * (ax - dx)
    o4 = cj * (-ay - dy) - sj * (-ax - dx)
    cross = (o1 * o2 < 0.0) & (o3 * o4 < 0.0)
    return np.where(cross, 0.0, np.sqrt(d2))


def random_rods(n, length, area_fraction, thickness=1.0, seed=0, min_gap=0.0,
                max_attempts=None):
    """Place n non-crossing rods of one length at random in a square periodic box.

    The box side L is chosen so that ``n * length * thickness / L**2`` equals
    ``area_fraction``.  Every pair of segments is at least ``thickness + min_gap``
    apart (periodic minimum image).  Returns a dict with ``box`` (xlo, xhi, ylo,
    yhi), ``x`` (n, 2) centres in [lo, hi), ``theta`` (n,) in [-pi, pi) and
    ``length`` (n,).  The result depends only on the arguments (``seed`` fixes
    the random stream).  Raises RuntimeError if the fill stalls (too dense for
    RSA) after ``max_attempts`` candidates (default 1000 n + 10^5).
    """
    n = int(n)
    if n < 0:
        raise ValueError("n must be >= 0")
    if length <= 0 or thickness < 0 or area_fraction <= 0 or min_gap < 0:
        raise ValueError("need length > 0, area_fraction > 0, thickness >= 0, min_gap >= 0")
    length = float(length)
    side = float(np.sqrt(n * length * thickness / area_fraction)) if n else 1.0
    box = (0.0, side, 0.0, side)
    dmin = float(thickness + min_gap)
    if n and length + dmin > side:
        raise ValueError(f"box side {side:g} too small for rods of length {length:g} "
                         f"at separation {dmin:g} (rod would meet its own image)")
    rng = np.random.default_rng(seed)
    if max_attempts is None:
        max_attempts = 1000 * n + 100000
    # two segments can only be closer than dmin if their centres are within
    # length + dmin of each other
    reach = length + dmin
    grid = _Grid(box, reach)

    acc_x = np.zeros((n, 2))
    acc_t = np.zeros(n)
    acc_c = np.zeros(n)
    acc_s = np.zeros(n)
    half = 0.5 * length
    nacc = 0
    attempts = 0
    rate = 1.0           # running estimate of the acceptance probability
    while nacc < n:
        if attempts >= max_attempts:
            raise RuntimeError(
                f"random_rods: only {nacc} of {n} rods placed after {attempts} "
                f"attempts (area fraction {area_fraction} too dense for RSA?)")
        need = n - nacc
        m = int(np.ceil(1.2 * need / max(rate, 1e-4))) + 16
        m = max(64, min(m, 100000, max(1024, n // 4), max_attempts - attempts))
        attempts += m
        cx = rng.uniform(0.0, side, size=(m, 2))
        ct = rng.uniform(-np.pi, np.pi, size=m)
        ccos, csin = np.cos(ct), np.sin(ct)
        ok = np.ones(m, dtype=bool)
        # 1) against rods already placed
        if nacc:
            # cheap first pass against the rods in the candidate's own cell
            # (most late candidates fail here), then the full 3x3 check
            q, s, dx, dy = grid.close_pairs(cx, reach, own_cell_only=True)
            if len(q):
                d = _seg_dist_rel(dx, dy, ccos[q], csin[q], half,
                                  acc_c[s], acc_s[s], half)
                ok[q[d < dmin]] = False
            live = np.nonzero(ok)[0]
            q, s, dx, dy = grid.close_pairs(cx[live], reach)
            if len(q):
                d = _seg_dist_rel(dx, dy, ccos[live][q], csin[live][q], half,
                                  acc_c[s], acc_s[s], half)
                ok[live[q[d < dmin]]] = False
        rate = 0.5 * rate + 0.5 * max(ok.mean(), 1.0 / m)
        # 2) among survivors of this batch, in order: a candidate is dropped if
        #    it conflicts with an earlier candidate that was kept (greedy RSA)
        idx = np.nonzero(ok)[0]
        if len(idx) > 1:
            bx = cx[idx]
            bgrid = grid.empty_copy()
            bgrid.add(bx, np.arange(len(idx)))
            q, s, dx, dy = bgrid.close_pairs(bx, reach, exclude_later=True)
            if len(q):
                bc, bs = ccos[idx], csin[idx]
                d = _seg_dist_rel(dx, dy, bc[q], bs[q], half, bc[s], bs[s], half)
                conf = d < dmin
                conf_q, conf_s = q[conf], s[conf]
                if len(conf_q):
                    o = np.argsort(conf_q, kind="stable")
                    conf_q, conf_s = conf_q[o], conf_s[o]
                    bounds = np.searchsorted(conf_q, np.arange(len(idx) + 1))
                    keep = np.ones(len(idx), dtype=bool)
                    for k in np.unique(conf_q):
                        if keep[conf_s[bounds[k]:bounds[k + 1]]].any():
                            keep[k] = False
                    idx = idx[keep]
        idx = idx[: n - nacc]
        k = len(idx)
        acc_x[nacc:nacc + k] = cx[idx]
        acc_t[nacc:nacc + k] = ct[idx]
        acc_c[nacc:nacc + k] = ccos[idx]
        acc_s[nacc:nacc + k] = csin[idx]
        grid.add(cx[idx], np.arange(nacc, nacc + k))
        nacc += k

    x = acc_x.copy()
    # keep centres strictly inside [0, side)
    x[x >= side] -= side
    x[x < 0.0] += side
    return {"box": box, "x": x, "theta": acc_t.copy(),
            "length": np.full(n, length),
            "thickness": float(thickness), "min_gap": float(min_gap)}


# ---------------------------------------------------------------------------
# velocities
# ---------------------------------------------------------------------------

def thermal_velocities(n, temperature, mass, length, seed=0, exact=False):
    """Gaussian translational and angular velocities at ``temperature`` (kB = 1).

    ``mass`` and ``length`` are scalars or (n,) arrays.  Returns (v, omega):
    v is (n, 2) with zero total momentum, omega is (n,) (z component), drawn
    with variance T/m and T/I, I = m l^2 / 12 (thin rod about its centre).
    With ``exact`` the draws are rescaled so that the translational temperature
    as LAMMPS ``compute temp`` reports it in 2d (sum m v^2 / (2n - 2)) and the
    rotational one (sum I w^2 / n) both equal ``temperature``.
    """
    rng = np.random.default_rng(seed)
    m = np.broadcast_to(np.asarray(mass, dtype=float), (n,)).copy()
    ln = np.broadcast_to(np.asarray(length, dtype=float), (n,)).copy()
    v = rng.standard_normal((n, 2)) * np.sqrt(temperature / m)[:, None]
    if n:
        vcm = (m[:, None] * v).sum(axis=0) / m.sum()
        v -= vcm
    inertia = m * ln * ln / 12.0
    omega = rng.standard_normal(n) * np.sqrt(temperature / inertia)
    if exact and n > 1:
        t_now = (m[:, None] * v * v).sum() / (2 * n - 2)
        if t_now > 0:
            v *= np.sqrt(temperature / t_now)
        r_now = (inertia * omega * omega).sum() / n
        if r_now > 0:
            omega *= np.sqrt(temperature / r_now)
    return v, omega


# ---------------------------------------------------------------------------
# data files
# ---------------------------------------------------------------------------

def line_geometry_from_ends(e1, e2):
    """(length, theta, centre) the way LAMMPS derives them from a ``Lines``
    entry: length = sqrt(dx*dx + dy*dy), theta = +-acos(dx/length) (sign of
    dy, + for dy >= 0), centre = 0.5*(end1 + end2), all in double precision."""
    e1 = np.asarray(e1, dtype=float)
    e2 = np.asarray(e2, dtype=float)
    dx = e2[..., 0] - e1[..., 0]
    dy = e2[..., 1] - e1[..., 1]
    length = np.sqrt(dx * dx + dy * dy)
    theta = np.arccos(dx / length)
    theta = np.where(dy >= 0.0, theta, -theta)
    centre = 0.5 * (e1 + e2)
    return length, theta, centre


def endpoints_not_shorter(x, theta, length, max_iter=8):
    """Endpoints (end1, end2) of the rods, nudged outward by a few ulps where
    needed so that the length recomputed from them (as LAMMPS does on
    ``read_data``) is never below the nominal ``length``.

    ``pair line/lj`` splits a line into int(length/size) + 1 sub-particles, so
    for a length that is a multiple of the size (5 and 1, say) a last-bit
    round-off of the endpoints would otherwise change the count of some rods.
    """
    length = np.broadcast_to(np.asarray(length, dtype=float), np.shape(theta))
    e1, e2 = rod_endpoints(x, theta, length)
    t = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    for _ in range(max_iter):
        got = line_geometry_from_ends(e1, e2)[0]
        short = got < length
        if not short.any():
            break
        # one ulp outward along the rod on each end (symmetric keeps the centre)
        out2 = np.where(t[short] >= 0.0, np.inf, -np.inf)
        e2[short] = np.where(t[short] != 0.0, np.nextafter(e2[short], out2), e2[short])
        e1[short] = np.where(t[short] != 0.0, np.nextafter(e1[short], -out2), e1[short])
    return e1, e2


def write_data(path, rods, velocities=None, omega=None, types=None,
               molecules=None, density=1.0, title=None, exact_length=True,
               images=None):
    """Write a LAMMPS data file for ``atom_style line`` (2d, z bounds -0.5 0.5).

    ``Atoms # line`` lines are ``id molecule type lineflag density x y z`` with
    lineflag 1; ``Lines`` lines are ``id x1 y1 x2 y2``.  ``velocities`` (n, 2 or
    3) and ``omega`` (n,) or (n, 3) add a ``Velocities`` section
    ``id vx vy vz wx wy wz``.  Default molecule ID is the atom ID, default type 1.
    ``images`` (n, 2) integers appends ``ix iy 0`` to every Atoms line.

    All reals are written with %.17g (exact round trip).  The centre written
    is the midpoint of the written endpoints, which is what LAMMPS resets the
    atom position to.  With ``exact_length`` (default) the endpoints are
    nudged by at most a few ulps so that the length LAMMPS recomputes is not
    below the nominal one (see ``endpoints_not_shorter``).
    """
    x = np.asarray(rods["x"], dtype=float)
    theta = np.asarray(rods["theta"], dtype=float)
    n = len(theta)
    length = np.broadcast_to(np.asarray(rods["length"], dtype=float), (n,))
    xlo, xhi, ylo, yhi = rods["box"]
    ids = np.arange(1, n + 1)
    types = np.ones(n, dtype=np.int64) if types is None else np.asarray(types, dtype=np.int64)
    mols = ids if molecules is None else np.asarray(molecules, dtype=np.int64)
    dens = np.broadcast_to(np.asarray(density, dtype=float), (n,))
    ntypes = int(types.max()) if n else 1
    if exact_length:
        e1, e2 = endpoints_not_shorter(x, theta, length)
    else:
        e1, e2 = rod_endpoints(x, theta, length)
    x = 0.5 * (e1 + e2)
    g = "%.17g"
    lines = [title or "LAMMPS data file (atom_style line) written by tools/rodgen.py", ""]
    lines.append(f"{n} atoms")
    lines.append(f"{n} lines")
    lines.append(f"{ntypes} atom types")
    lines.append("")
    lines.append(f"{g % xlo} {g % xhi} xlo xhi")
    lines.append(f"{g % ylo} {g % yhi} ylo yhi")
    lines.append("-0.5 0.5 zlo zhi")
    lines.append("")
    lines.append("Atoms # line")
    lines.append("")
    img = [""] * n if images is None else \
        [f" {a} {b} 0" for a, b in np.asarray(images, dtype=np.int64)]
    for k in range(n):
        lines.append(f"{ids[k]} {mols[k]} {types[k]} 1 {g % dens[k]} "
                     f"{g % x[k, 0]} {g % x[k, 1]} 0{img[k]}")
    lines.append("")
    lines.append("Lines")
    lines.append("")
    for k in range(n):
        lines.append(f"{ids[k]} {g % e1[k, 0]} {g % e1[k, 1]} {g % e2[k, 0]} {g % e2[k, 1]}")
    if velocities is not None or omega is not None:
        v = np.zeros((n, 3))
        if velocities is not None:
            va = np.asarray(velocities, dtype=float).reshape(n, -1)
            v[:, :va.shape[1]] = va
        w = np.zeros((n, 3))
        if omega is not None:
            wa = np.asarray(omega, dtype=float)
            if wa.ndim == 1:
                w[:, 2] = wa
            else:
                w[:, :wa.shape[1]] = wa
        lines.append("")
        lines.append("Velocities")
        lines.append("")
        for k in range(n):
            lines.append(f"{ids[k]} {g % v[k, 0]} {g % v[k, 1]} {g % v[k, 2]} "
                         f"{g % w[k, 0]} {g % w[k, 1]} {g % w[k, 2]}")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
