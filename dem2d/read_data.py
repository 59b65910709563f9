"""``read_data FILE`` for atom style line (LAMMPS data file format).

Rank 0 parses the whole file (so every error is found once, with its line
number), the arrays are broadcast, and each rank keeps the rods whose centre
lies in its subdomain.
"""

import numpy as np

from .errors import DemError

HEADER_COUNTS = {"atoms": "natoms", "lines": "nlines", "atom types": "ntypes"}
IGNORED_HEADER = ("bonds", "angles", "dihedrals", "impropers", "bond types",
                  "angle types", "dihedral types", "improper types",
                  "extra bond per atom", "extra angle per atom",
                  "extra special per atom", "ellipsoids", "triangles", "bodies")
SECTIONS = ("Atoms", "Lines", "Velocities", "Masses", "Pair Coeffs")


def DataFileError(path, lineno, message):
    """A DemError located at a line of the data file rather than the script."""
    err = DemError(message)
    err.where = (path, lineno)
    return err


def parse(path):
    """Read a data file into a dict of arrays (rank 0 only)."""
    try:
        with open(path) as fh:
            lines = fh.read().splitlines()
    except OSError as exc:
        raise DemError(f"Cannot open file {path}: {exc.strerror}")
    head = {"natoms": 0, "nlines": 0, "ntypes": 0}
    head_line = {}
    box = {}
    i = 1   # first line is a title
    while i < len(lines):
        text = lines[i].split("#", 1)[0].strip()
        if not text:
            i += 1
            continue
        if text.split()[0] in SECTIONS or text in SECTIONS:
            break
        words = text.split()
        try:
            if text.endswith("xlo xhi") or text.endswith("ylo yhi") or \
                    text.endswith("zlo zhi"):
                box[words[2][0]] = (float(words[0]), float(words[1]))
            elif text.endswith("xy xz yz"):
                if any(float(w) != 0.0 for w in words[:3]):
                    raise DataFileError(path, i + 1, "Triclinic boxes are not "
                                        "supported yet")
            else:
                key = " ".join(words[1:])
                if key in HEADER_COUNTS:
                    head[HEADER_COUNTS[key]] = int(words[0])
                    head_line[HEADER_COUNTS[key]] = i + 1
                elif key not in IGNORED_HEADER:
                    raise DataFileError(path, i + 1,
                                        f"Unknown identifier in data file: {text}")
        except ValueError:
            raise DataFileError(path, i + 1, f"Invalid header line in data file: {text}")
        i += 1
    for d in "xy":
        if d not in box:
            raise DataFileError(path, i, f"Data file is missing {d}lo {d}hi")
    if head["ntypes"] < 1:
        raise DataFileError(path, i, "Data file must define at least 1 atom type")
    if any(v < 0 for v in head.values()):
        raise DataFileError(path, i, "Negative count in data file header")
    data = dict(head=head, box=box, head_line=head_line)
    counts = {"Atoms": head["natoms"], "Lines": head["nlines"],
              "Velocities": head["natoms"], "Masses": head["ntypes"],
              "Pair Coeffs": head["ntypes"]}
    prev = None
    while i < len(lines):
        text = lines[i].split("#", 1)[0].strip()
        if not text:
            i += 1
            continue
        name = text
        if name not in SECTIONS and prev is not None and _numeric(text.split()[0]):
            raise DataFileError(path, i + 1, f"{prev} section is longer than the "
                                f"header declares ({counts[prev]})")
        if name not in SECTIONS:
            raise DataFileError(path, i + 1, f"Unknown section in data file: {name}")
        if name in data:
            raise DataFileError(path, i + 1, f"Data file has two {name} sections")
        hint = lines[i].split("#", 1)[1].strip() if "#" in lines[i] else ""
        if name == "Atoms" and hint and hint != "line":
            raise DataFileError(path, i + 1, f"Atoms section is for atom style "
                                f"{hint}, not line")
        i += 1
        rows, first = [], None
        while i < len(lines) and len(rows) < counts[name]:
            t = lines[i].split("#", 1)[0].strip()
            if t:
                if first is None:
                    first = i + 1
                rows.append((i + 1, t.split()))
            i += 1
        if len(rows) < counts[name]:
            raise DataFileError(path, i, f"Unexpected end of data file: {name} "
                                f"section has {len(rows)} of {counts[name]} lines")
        data[name] = _table(path, name, rows)
        prev = name
    if head["natoms"] and "Atoms" not in data:
        raise DataFileError(path, len(lines), "Data file has no Atoms section")
    if head["nlines"] and "Lines" not in data:
        raise DataFileError(path, len(lines), "Data file has no Lines section")
    return data


def _numeric(word):
    try:
        float(word)
        return True
    except ValueError:
        return False


WIDTH = {"Atoms": (8, 11), "Lines": (5, 5), "Velocities": (7, 7),
         "Masses": (2, 2), "Pair Coeffs": (1, 99)}


def _table(path, name, rows):
    lo, hi = WIDTH[name]
    out = []
    for lineno, words in rows:
        if not lo <= len(words) <= hi:
            raise DataFileError(path, lineno, f"Incorrect format in {name} section "
                                f"of data file: expected {lo} values, got {len(words)}")
        try:
            vals = [float(w) for w in words[:lo]]
            if len(words) > lo:
                vals += [float(w) for w in words[lo:]]
        except ValueError:
            raise DataFileError(path, lineno, f"Invalid number in {name} section "
                                "of data file")
        if not np.all(np.isfinite(vals)):
            raise DataFileError(path, lineno, f"Non-finite value in {name} section "
                                "of data file")
        if name == "Atoms":
            vals = vals[:8] + ([0.0, 0.0, 0.0] if len(vals) == 8 else vals[8:11])
            if len(vals) != 11:
                raise DataFileError(path, lineno, "Atoms line needs 0 or 3 image flags")
        out.append(vals)
    table = np.array(out, float).reshape(len(out), -1) if out else np.zeros((0, hi))
    return dict(values=table, lines=np.array([r[0] for r in rows], np.int64))


def _check_ids(path, ids, lines, what):
    if len(ids) and np.any(ids != np.round(ids)) or np.any(ids <= 0):
        bad = np.flatnonzero((ids != np.round(ids)) | (ids <= 0))[0]
        raise DataFileError(path, int(lines[bad]), f"Invalid atom ID in {what} "
                            "section of data file")


def read_data(sim, args):
    """The read_data command (no keywords beyond the file name yet)."""
    from . import create_box
    if len(args) != 1:
        raise DemError("read_data keywords (add, offset, shift, extra/...) are not "
                       "supported; use: read_data FILE")
    if sim.domain.box_exist:
        raise DemError("Cannot read_data after simulation box is defined")
    if sim.atom.avec is None:
        sim.atom.set_style("line")
    path = args[0]
    data = None
    err = None
    if sim.me == 0:
        sim.message("Reading data file ...")
        try:
            data = build_arrays(path, parse(path))
        except DemError as exc:
            err = exc
    err = sim.world.bcast((err.message, err.where) if err is not None else None)
    if err is not None:
        exc = DemError(err[0])
        exc.where = err[1]
        raise exc
    data = sim.world.bcast(data)
    box = data["box"]
    zlo, zhi = box.get("z", (-0.5, 0.5))
    create_box.setup_box(sim, data["ntypes"], (box["x"][0], box["y"][0]),
                         (box["x"][1], box["y"][1]), zlo, zhi)
    dom = sim.domain
    sim.message(f"  orthogonal box = ({box['x'][0]:g} {box['y'][0]:g} {zlo:g}) to "
                f"({box['x'][1]:g} {box['y'][1]:g} {zhi:g})")
    x = data["x"]
    image = data["image"].copy()
    # wrap periodic dimensions; reject rods outside a fixed boundary
    for d in range(2):
        lo, hi, p = dom.boxlo[d], dom.boxhi[d], dom.prd[d]
        if dom.periodicity[d]:
            shift = np.floor((x[:, d] - lo) / p)
            x[:, d] -= shift * p
            x[:, d] = np.where(x[:, d] >= hi, lo, x[:, d])
            image[:, d] += shift.astype(np.int32)
        else:
            out = (x[:, d] < lo) | (x[:, d] >= hi)
            if out.any():
                k = int(np.flatnonzero(out)[0])
                raise DataFileError(path, int(data["atom_line"][k]),
                                    f"Atom {int(data['tag'][k])} centre is outside "
                                    "the non-periodic box")
    comm = sim.comm
    mine = np.ones(len(x), bool)
    for d in range(2):
        mine &= (x[:, d] >= comm.sublo[d]) & (x[:, d] < comm.subhi[d])
    idx = np.flatnonzero(mine)
    atom, avec = sim.atom, sim.atom.avec
    first = atom.nlocal
    avec.data_atom(data["tag"][idx], data["atomvals"][idx], x[idx])
    atom.image[first:first + len(idx)] = image[idx]
    isline = data["atomvals"][idx, 2] == 1
    local = first + np.flatnonzero(isline)
    avec.data_atom_bonus(local, data["ends"][idx[isline]])
    if data["vel"] is not None:
        avec.data_vel(np.arange(first, first + len(idx)), data["vel"][idx])
    atom.count_global()
    sim.message(f"  {atom.natoms} atoms")
    sim.message(f"  {int(data['nlines'])} lines")
    if data["vel"] is not None:
        sim.message(f"  {atom.natoms} velocities")


def build_arrays(path, data):
    """Cross-check sections and produce per-atom arrays ordered as in Atoms."""
    head = data["head"]
    atoms = data.get("Atoms", {"values": np.zeros((0, 11)), "lines": np.zeros(0, int)})
    a, alines = atoms["values"], atoms["lines"]
    tags = a[:, 0]
    _check_ids(path, tags, alines, "Atoms")
    tags = tags.astype(np.int64)
    order = np.argsort(tags, kind="stable")
    dup = np.flatnonzero(np.diff(tags[order]) == 0)
    if len(dup):
        k = order[dup[0] + 1]
        raise DataFileError(path, int(alines[k]), f"Duplicate atom ID {tags[k]} in "
                            "Atoms section of data file")
    types = a[:, 2]
    bad = np.flatnonzero((types < 1) | (types > head["ntypes"]) | (types != np.round(types)))
    if len(bad):
        raise DataFileError(path, int(alines[bad[0]]), "Invalid atom type "
                            f"{types[bad[0]]:g} in Atoms section of data file "
                            f"(atom types = {head['ntypes']})")
    flags = a[:, 3]
    bad = np.flatnonzero((flags != 0) & (flags != 1))
    if len(bad):
        raise DataFileError(path, int(alines[bad[0]]), "Invalid lineflag in Atoms "
                            "section of data file (must be 0 or 1)")
    bad = np.flatnonzero(~(a[:, 4] > 0))
    if len(bad):
        raise DataFileError(path, int(alines[bad[0]]), "Invalid density in Atoms "
                            "section of data file (must be > 0)")
    nflag = int(np.sum(flags == 1))
    if nflag != head["nlines"]:
        raise DataFileError(path, data["head_line"].get("nlines", 1),
                            f"{nflag} atoms have lineflag 1 but the header declares "
                            f"{head['nlines']} lines")

    def lookup(section):
        sec = data[section]
        ids = sec["values"][:, 0]
        _check_ids(path, ids, sec["lines"], section)
        ids = ids.astype(np.int64)
        pos = np.searchsorted(tags[order], ids)
        pos = np.minimum(pos, len(tags) - 1)
        found = tags[order][pos] == ids
        if not found.all():
            k = int(np.flatnonzero(~found)[0])
            raise DataFileError(path, int(sec["lines"][k]), f"Invalid atom ID "
                                f"{ids[k]} in {section} section of data file")
        rows = order[pos]
        seen = np.zeros(len(tags), bool)
        dupl = np.flatnonzero(np.bincount(rows, minlength=len(tags)) > 1)
        if len(dupl):
            k = int(np.flatnonzero(rows == dupl[0])[1])
            raise DataFileError(path, int(sec["lines"][k]), f"Duplicate atom ID "
                                f"{ids[k]} in {section} section of data file")
        seen[rows] = True
        return rows, seen

    ends = np.zeros((len(tags), 4))
    if head["nlines"]:
        rows, _ = lookup("Lines")
        notline = flags[rows] != 1
        if notline.any():
            k = int(np.flatnonzero(notline)[0])
            raise DataFileError(path, int(data["Lines"]["lines"][k]),
                                "Assigning line parameters to non-line atom")
        ends[rows] = data["Lines"]["values"][:, 1:5]
        e = data["Lines"]["values"][:, 1:5]
        length = np.hypot(e[:, 2] - e[:, 0], e[:, 3] - e[:, 1])
        centre = 0.5 * (e[:, 0:2] + e[:, 2:4])
        delta = np.hypot(*(centre - a[rows, 5:7]).T)
        bad = np.flatnonzero(~(length > 0) | (delta > 0.001 * length))
        if len(bad):
            k = int(bad[0])
            what = "zero length" if not length[k] > 0 else "midpoint differs from atom position"
            raise DataFileError(path, int(data["Lines"]["lines"][k]),
                                f"Inconsistent line segment in data file ({what})")
    vel = None
    if "Velocities" in data:
        rows, _ = lookup("Velocities")
        vel = np.zeros((len(tags), 6))
        vel[rows] = data["Velocities"]["values"][:, 1:7]
    isline = flags == 1
    x = a[:, 5:7].copy()
    x[isline] = 0.5 * (ends[isline, 0:2] + ends[isline, 2:4])
    return dict(ntypes=head["ntypes"], nlines=head["nlines"], box=data["box"],
                tag=tags, atomvals=a[:, 1:5].copy(), x=x, ends=ends, vel=vel,
                image=a[:, 8:10].astype(np.int32), atom_line=alines)
