"""``dump ID group image N file.* color diameter ...`` — LAMMPS's rendered frames.

The 2D view of LAMMPS's dump image: the camera looks down -z with +y up; one
pixel is ``2 max(xprd, yprd, zprd) / (height zoom)`` long, the image centre is
the point ``center`` (fractions of the box, default its middle), pixel column
``i`` sits at ``xc + (i - W/2) px`` (LAMMPS's rasteriser convention).  With the
``line`` keyword a rod is a flat stroke of the given width from end1 to end2
with round caps, in its type's colour; a point particle (or every atom without
``line``) is a disc of its ``diameter``.  The box outline is drawn as strokes of
``diam x min(xprd, yprd)``.  LAMMPS shades its 3D cylinders and spheres; dem2d
draws flat colours (what a 2D user reads from the picture is where the rods
are, and that is what the tests compare with LAMMPS).

Frames are gathered to rank 0, rasterised with NumPy (vectorised over rods,
see ``capsules``), saved by Pillow to a temporary name and renamed.  The
format follows the suffix as in LAMMPS: .png, .jpg/.jpeg, else PPM.
"""

import os

import numpy as np
from PIL import Image, ImageColor

from ..args import Args, type_range
from ..errors import DemError
from ..files import pending, real_target, temporary_name
from ..registry import register
from .custom import DumpCustom

# LAMMPS's default colour of type t is this list's entry (t - 1) mod 6
TYPE_COLORS = ("red", "green", "blue", "yellow", "aqua", "cyan")
REFUSED = ("bond", "autobond", "grid", "tri", "ellipsoid", "body", "compute", "fix", "up",
           "axes", "region", "subbox", "shiny", "fsaa", "ssao", "depthcue", "outline")
REFUSED_MODIFY = ("amap", "gmap", "bmap", "atrans", "backcolor2", "bcolor", "bdiam",
                  "btrans", "color", "gamma", "gtrans", "lights", "specular", "loadcolors",
                  "savecolors", "framerate", "bitrate", "axestrans", "boxtrans",
                  "subboxtrans", "ccolor", "ctrans", "fcolor", "ftrans", "sort", "format")
FIELDS = ["type", "x", "y", "length", "end1x", "end1y", "end2x", "end2y", "radius", "id"]


def rgb(name, what):
    try:
        return ImageColor.getrgb(name)[:3]
    except ValueError:
        raise DemError(f"Invalid color name {name} in {what}")


@register("dump", "image")
class DumpImage(DumpCustom):
    def __init__(self, sim, did, group, every, filename, args):
        super().__init__(sim, did, group, every, filename, FIELDS)
        if not self.multifile:
            raise DemError("Dump image requires one snapshot per file")
        a = Args(args, "dump image")
        if a.word("color attribute") != "type":
            raise DemError("dump image: dem2d supports the color attribute type only")
        diam = a.word("diameter attribute")
        if diam not in ("type", "diameter"):
            raise DemError("dump image: dem2d supports the diameter attribute type "
                           "or diameter only")
        self.diam_attr = diam
        ntypes = sim.atom.ntypes
        self.colortype = [None] + [rgb(TYPE_COLORS[(t - 1) % 6], "dump image")
                                   for t in range(1, ntypes + 1)]
        self.diamtype = np.ones(ntypes + 1)
        self.atomflag, self.adiam, self.line_width = True, None, None
        self.width = self.height = 512
        self.zoom, self.dynamic, self.center = 1.0, False, (0.5, 0.5)
        self.boxflag, self.boxdiam = True, 0.02
        self.background, self.boxcolor = (0, 0, 0), rgb("yellow", "dump image")
        self.pad = 0
        self._parse(a)
        self.view = None if self.dynamic else self._view()

    def _parse(self, a):
        while a.more():
            key = a.word("keyword")
            if key == "atom":
                self.atomflag = a.yes_no("atom")
            elif key == "adiam":
                self.adiam = a.number("adiam", lo=0.0, lo_open=True)
            elif key == "line":
                if a.word("line color") != "type":
                    raise DemError("Illegal dump image command: line color must be type")
                self.line_width = a.number("line width")
            elif key == "size":
                self.width = a.integer("width", lo=1)
                self.height = a.integer("height", lo=1)
            elif key == "view":
                theta, phi = a.number("theta"), a.number("phi")
                if theta != 0.0 or phi != 0.0:
                    raise DemError("dump image view: dem2d draws the 2D view 0 0 only")
            elif key == "center":
                self.dynamic = a.choice("center flag", ("s", "d")) == "d"
                cx, cy = a.number("Cx"), a.number("Cy")
                a.number("Cz")                  # the plane z = 0 is drawn wherever it is
                self.center = (cx, cy)
            elif key == "zoom":
                self.zoom = a.number("zoom", lo=0.0, lo_open=True)
            elif key == "box":
                self.boxflag = a.yes_no("box")
                self.boxdiam = a.number("box diam", lo=0.0)
            elif key in REFUSED:
                raise DemError(f"dump image keyword {key} is not supported by dem2d")
            else:
                a.unknown(key)

    def modify(self, args):
        rest = []
        a = Args(args, "dump_modify")
        ntypes = self.sim.atom.ntypes
        while a.more():
            key = a.word("keyword")
            if key == "backcolor":
                self.background = rgb(a.word("color"), "dump_modify backcolor")
            elif key == "boxcolor":
                self.boxcolor = rgb(a.word("color"), "dump_modify boxcolor")
            elif key in ("acolor", "adiam"):
                lo, hi = type_range(a.word("type"), ntypes, "dump_modify " + key)
                if key == "adiam":
                    self.diamtype[lo:hi + 1] = a.number("diameter", lo=0.0, lo_open=True)
                    continue
                names = a.word("color").split("/")       # cycled over the range
                for k, t in enumerate(range(lo, hi + 1)):
                    self.colortype[t] = rgb(names[k % len(names)], "dump_modify acolor")
            elif key == "pad":
                self.pad = a.integer("pad", lo=0)
            elif key in REFUSED_MODIFY:
                raise DemError(f"dump_modify {key} is not supported by dem2d's dump image")
            else:
                rest += [key, a.word(f"{key} value")]
        if rest:
            super().modify(rest)

    # ---- camera ------------------------------------------------------------------
    def _view(self):
        """(centre x, centre y, pixel length) of LAMMPS's 2D camera for this box."""
        dom = self.sim.domain
        lo, prd = np.asarray(dom.boxlo[:2], float), np.asarray(dom.prd[:2], float)
        maxdel = 2.0 * max(prd[0], prd[1], dom.zhi - dom.zlo)
        c = lo + prd * np.asarray(self.center)
        return c[0], c[1], maxdel / (self.height * self.zoom)

    def _pixels(self, view, x, y):
        """Pillow coordinates (pixel centres at integers, row 0 at the top)."""
        cx, cy, px = view
        return (self.width // 2 + (x - cx) / px,
                self.height - 1 - (self.height // 2 + (y - cy) / px))

    # ---- drawing ------------------------------------------------------------------
    def render(self, data):
        """The frame as an (H, W, 3) uint8 array: box, then rods, then points."""
        view = self._view() if self.dynamic else self.view
        px = view[2]
        img = np.empty((self.height, self.width, 3), np.uint8)
        img[:] = self.background
        color = np.array([(0, 0, 0)] + self.colortype[1:], np.uint8)
        if self.boxflag:
            self._draw_box(img, view)
        types = data[:, 0].astype(int)
        isline = (data[:, 3] > 0) if self.line_width is not None else np.zeros(len(data), bool)
        if self.line_width is not None and self.line_width > 0:
            p = np.stack(self._pixels(view, data[isline, 4], data[isline, 5]), 1)
            q = np.stack(self._pixels(view, data[isline, 6], data[isline, 7]), 1)
            r = np.full(len(p), 0.5 * self.line_width / px)
            capsules(img, p, q, r, color[types[isline]])
        if self.atomflag:
            pts = ~isline
            if self.adiam is not None:
                diam = np.full(pts.sum(), self.adiam)
            elif self.diam_attr == "diameter":
                diam = 2.0 * data[pts, 8]
            else:
                diam = self.diamtype[types[pts]]
            c = np.stack(self._pixels(view, data[pts, 1], data[pts, 2]), 1)
            capsules(img, c, c, 0.5 * diam / px, color[types[pts]])
        return img

    def _draw_box(self, img, view):
        dom = self.sim.domain
        lo, hi = dom.boxlo[:2], dom.boxhi[:2]
        xy = dom.xy if dom.triclinic else 0.0
        corners = np.array([(lo[0], lo[1]), (hi[0], lo[1]), (hi[0] + xy, hi[1]),
                            (lo[0] + xy, hi[1])])
        p = np.stack(self._pixels(view, corners[:, 0], corners[:, 1]), 1)
        # at least half a pixel, so a thin outline stays visible
        r = max(0.5, 0.5 * self.boxdiam * min(dom.prd[0], dom.prd[1]) / view[2])
        capsules(img, p, np.roll(p, -1, axis=0), np.full(4, r),
                 np.tile(np.array(self.boxcolor, np.uint8), (4, 1)))

    # ---- writing --------------------------------------------------------------------
    def write(self):
        sim = self.sim
        step = sim.update.ntimestep
        self.last_step = step
        data = self.gather()
        if sim.me != 0:
            return
        path = self.filename.replace("*", str(step).zfill(self.pad))
        name = path.lower()
        fmt = "PNG" if name.endswith(".png") else \
            "JPEG" if name.endswith((".jpg", ".jpeg")) else "PPM"
        # drawn in id order: where strokes overlap, any number of ranks paints alike
        data = data[np.argsort(data[:, 9], kind="stable")]
        img = Image.fromarray(self.render(data), "RGB")
        try:
            real = real_target(path)
            with pending(temporary_name(real)) as tmp:
                img.save(tmp, format=fmt)
                os.replace(tmp, real)
        except OSError as exc:
            raise DemError(f"Cannot write dump file {path}: {exc.strerror}",
                           collective=False)


def capsules(img, p, q, r, color, budget=4_000_000):
    """Paint, in order, every pixel whose centre lies within r[k] of the segment
    p[k]-q[k] (pixel coordinates, centres at integers) with color[k]: a round-capped
    stroke, or a disc when p == q.  Vectorised over the rods' bounding boxes, in
    chunks of at most ``budget`` candidate pixels."""
    h, w = img.shape[:2]
    lo = np.floor(np.minimum(p, q) - r[:, None]).astype(int)
    hi = np.ceil(np.maximum(p, q) + r[:, None]).astype(int)
    lo, hi = np.maximum(lo, 0), np.minimum(hi, [w - 1, h - 1])
    keep = np.all(hi >= lo, axis=1)
    p, q, r, color, lo, hi = p[keep], q[keep], r[keep], color[keep], lo[keep], hi[keep]
    start = 0
    while start < len(p):
        ext = np.maximum.accumulate((hi[start:] - lo[start:] + 1).max(axis=1))
        n = max(1, int(np.searchsorted(ext * ext * np.arange(1, len(ext) + 1), budget)))
        sl = slice(start, start + n)
        k = int(ext[n - 1])
        X = lo[sl, 0, None, None] + np.arange(k)[None, None, :]      # (n, 1, k)
        Y = lo[sl, 1, None, None] + np.arange(k)[None, :, None]      # (n, k, 1)
        d = q[sl] - p[sl]
        dd = np.maximum((d * d).sum(1), 1e-300)[:, None, None]
        ax, ay = X - p[sl, 0, None, None], Y - p[sl, 1, None, None]
        t = np.clip((ax * d[:, 0, None, None] + ay * d[:, 1, None, None]) / dd, 0.0, 1.0)
        ex = ax - t * d[:, 0, None, None]
        ey = ay - t * d[:, 1, None, None]
        inside = ((ex * ex + ey * ey <= (r[sl] ** 2)[:, None, None])
                  & (X <= hi[sl, 0, None, None]) & (Y <= hi[sl, 1, None, None]))
        kk, iy, ix = np.nonzero(inside)
        img[Y[kk, iy, 0], X[kk, 0, ix]] = color[sl][kk]
        start += n
