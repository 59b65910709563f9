"""Render one frame of a dem2d ``dump gsd`` trajectory to a PNG with OVITO, offscreen.

Rods are drawn from the file's own ``particles/type_shapes`` (no modifier):
each type's stadium mesh, placed and turned by the GSD positions and
orientations, one colour per type.  Needs ``pip install ovito`` and a Vulkan
driver for its renderer (Debian: ``mesa-vulkan-drivers``):

    python tools/ovito_frame.py rods.gsd rods.png [FRAME]

FRAME picks a frame (default: the last).
"""

import sys

from ovito.io import import_file
from ovito.vis import TachyonRenderer, Viewport

COLOURS = [(0.85, 0.25, 0.2), (0.2, 0.45, 0.8), (0.3, 0.65, 0.3), (0.9, 0.6, 0.1)]


def main(gsd, png, frame=None):
    pipeline = import_file(gsd)
    last = pipeline.source.num_frames - 1
    frame = last if frame is None else int(frame)

    def colour(frame_index, data):
        types = data.particles_.particle_types_
        for k, t in enumerate(types.types_):
            t.color = COLOURS[k % len(COLOURS)]
    pipeline.modifiers.append(colour)
    pipeline.add_to_scene()
    view = Viewport(type=Viewport.Type.Top)
    view.zoom_all()
    view.render_image(filename=png, size=(800, 800), frame=frame,
                      renderer=TachyonRenderer())


if __name__ == "__main__":
    main(*sys.argv[1:4])
