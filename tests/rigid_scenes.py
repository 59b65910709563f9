"""Scenes of rigid polygons made of rods, written as LAMMPS data files.

``polygon_gas`` places triangles and squares (alternating) at random in a
periodic box, with random per-rod velocities; bodies near the edges straddle
the periodic boundaries, their rods wrapped into the box with image flags.
"""

import numpy as np
from scenes import data_sections

from dem2d import polygons
from tools import rodgen


def polygon_gas(path, nbody=16, side=1.0, box=10.0, seed=3, speed=0.5, gap=0.4, nfree=0,
                rod_length=None):
    """Triangles and squares of rods (molecules 1..nbody) and ``nfree`` free
    rods (molecules nbody+1...), at random in a periodic box.  Rods are the
    polygon edges, or with ``rod_length`` shorter rods centred on the edges."""
    rng = np.random.default_rng(seed)
    tri = polygons.regular_vertices(3, side)
    sq = polygons.regular_vertices(4, side)
    radius = np.where(np.arange(nbody) % 2 == 0, np.hypot(*tri[0]), np.hypot(*sq[0]))
    radius = np.concatenate([radius, np.full(nfree, 0.5 * side)])
    bounds = (0.0, box, 0.0, box)
    centres, angles = polygons.place_polygons(nbody + nfree, radius, bounds, seed=seed,
                                              gap=gap)
    parts = []
    for b in range(nbody):
        parts.append(polygons.polygon_rods(tri if b % 2 == 0 else sq, centres[b:b + 1],
                                           angles[b:b + 1], first_molecule=b + 1))
    if nfree:
        t = angles[nbody:]
        parts.append(dict(x=centres[nbody:], theta=t, length=np.full(nfree, side),
                          molecule=np.arange(nbody, nbody + nfree) + 1))
    rods = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    if rod_length is not None:
        rods["length"] = np.full(len(rods["x"]), float(rod_length))
    x, image = polygons.wrap_into_box(rods["x"], bounds)
    n = len(x)
    vel = rng.normal(0.0, speed, (n, 2))
    omega = rng.normal(0.0, speed, n)
    rodgen.write_data(path, dict(box=bounds, x=x, theta=rods["theta"], length=rods["length"]),
                      velocities=vel, omega=omega, molecules=rods["molecule"],
                      images=image, exact_length=False)
    return dict(nbody=nbody, nrod=n, straddle=int(np.any(image != 0)))


def mass_properties(data_path):
    """Closed-form body properties from a data file (molecule = body): per
    molecule ID, mass, unwrapped centre, Izz = sum m |d|^2 + m l^2 / 12, vcm
    and angular momentum about the centre (rod spins included)."""
    s = data_sections(data_path)
    a, ln, v = s["Atoms"], s["Lines"], s["Velocities"]
    box = _box(data_path)
    length = np.hypot(ln[:, 3] - ln[:, 1], ln[:, 4] - ln[:, 2])
    m = a[:, 4] * length
    x = a[:, 5:7] + a[:, 8:10] * (box[:, 1] - box[:, 0])
    out = {}
    for mol in np.unique(a[:, 1].astype(int)):
        k = a[:, 1].astype(int) == mol
        mass = m[k].sum()
        xc = (m[k, None] * x[k]).sum(0) / mass
        d = x[k] - xc
        izz = (m[k] * (d ** 2).sum(1)).sum() + (m[k] * length[k] ** 2 / 12).sum()
        vc = (m[k, None] * v[k, 1:3]).sum(0) / mass
        lz = (m[k] * (d[:, 0] * v[k, 2] - d[:, 1] * v[k, 1])).sum() + \
            (m[k] * length[k] ** 2 / 12 * v[k, 6]).sum()
        out[int(mol)] = dict(mass=mass, xcm=xc, izz=izz, vcm=vc, lz=lz, n=int(k.sum()))
    return out


def write_infile(path, props, mols, box_lo=0.0, box_len=10.0):
    """A fix rigid infile for the molecules ``mols``: the centre wrapped into the
    box with its image flags; ixx = iyy = Izz / 2 (in-plane moments play no role
    in 2D; below Izz they keep z LAMMPS's third principal axis)."""
    rows = []
    for mol in mols:
        p = props[mol]
        img = np.floor((p["xcm"] - box_lo) / box_len).astype(int)
        xw = p["xcm"] - img * box_len
        g = "%.17g"
        rows.append(f"{mol} {g % p['mass']} {g % xw[0]} {g % xw[1]} 0 "
                    f"{g % (p['izz'] / 2)} {g % (p['izz'] / 2)} {g % p['izz']} 0 0 0 "
                    f"{g % p['vcm'][0]} {g % p['vcm'][1]} 0 0 0 {g % p['lz']} "
                    f"{img[0]} {img[1]} 0")
    with open(path, "w") as fh:
        fh.write(f"# bodies\n{len(rows)}\n" + "\n".join(rows) + "\n")


def _box(path):
    box = []
    with open(path) as fh:
        for line in fh:
            w = line.split()
            if len(w) == 4 and w[2] in ("xlo", "ylo"):
                box.append([float(w[0]), float(w[1])])
    return np.array(box)


def polygon_pile(path, nbody=20, side=2.0, width=16.0, height=30.0, seed=2, gap=0.6):
    """Triangles and squares (alternating) at rest, at random above y = 1 in a
    box periodic in x only (0..width, 0..height)."""
    tri = polygons.regular_vertices(3, side)
    sq = polygons.regular_vertices(4, side)
    radius = np.where(np.arange(nbody) % 2 == 0, np.hypot(*tri[0]), np.hypot(*sq[0]))
    bounds = (0.0, width, 1.0, height)
    centres, angles = polygons.place_polygons(nbody, radius, bounds, seed=seed, gap=gap,
                                              periodic=(True, False))
    parts = [polygons.polygon_rods(tri if b % 2 == 0 else sq, centres[b:b + 1],
                                   angles[b:b + 1], first_molecule=b + 1)
             for b in range(nbody)]
    rods = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    x, image = polygons.wrap_into_box(rods["x"], (0.0, width, 0.0, height),
                                      periodic=(True, False))
    rodgen.write_data(path, dict(box=(0.0, width, 0.0, height), x=x, theta=rods["theta"],
                                 length=rods["length"]),
                      molecules=rods["molecule"], images=image, exact_length=False)
    return rods
