"""Render one frame of a dem2d ParaView series (``dump vtk``) to a PNG, offscreen.

Rods are drawn as ParaView sees them: each 2-point line cell thickened by a
Tube filter (on the extracted surface, as Tube needs poly data) to the
rod's own thickness (cell data ``thickness``; granular pair
styles), coloured by speed |v|.  Needs pvpython (Debian: ``paraview``) and,
without a display, ``xvfb-run``:

    xvfb-run -a pvpython tools/paraview_frame.py frames/rods.pvd pour.png [STEP_INDEX]

STEP_INDEX picks a frame of the series (default: the last).
"""

import sys

from paraview.simple import (Calculator, CellDatatoPointData, ColorBy, ExtractSurface, GetScalarBar,
                             GetActiveViewOrCreate, GetAnimationScene, Hide, PVDReader,
                             SaveScreenshot, Show, Tube, UpdatePipeline)


def main(pvd, png, index=None):
    reader = PVDReader(FileName=pvd)
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    t = times[-1] if index is None else times[int(index)]
    scene = GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = t
    speed = Calculator(Input=reader, AttributeType="Cell Data", ResultArrayName="speed",
                       Function="sqrt(vx^2+vy^2)")
    points = CellDatatoPointData(Input=speed)
    tube = Tube(Input=ExtractSurface(Input=points), NumberofSides=12, Capping=1)
    tube.Scalars = ["POINTS", "thickness"]
    tube.VaryRadius = "By Absolute Scalar"
    tube.RadiusFactor = 0.5          # radius = thickness / 2
    UpdatePipeline(time=t, proxy=tube)
    x0, x1, y0, y1, _, _ = tube.GetDataInformation().GetBounds()
    height = 700
    width = min(max(int(height * (x1 - x0) / max(y1 - y0, 1e-9)), 500), 1800) + 200
    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [width, height]
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0
    view.Background = [1.0, 1.0, 1.0]
    view.OrientationAxesVisibility = 0
    shown = Show(tube, view)
    ColorBy(shown, ("POINTS", "speed"))
    lut = shown.LookupTable
    lut.ApplyPreset("Viridis (matplotlib)", True)
    shown.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(lut, view)
    bar.Title = "speed |v|"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0.1, 0.1, 0.1]
    bar.WindowLocation = "Upper Right Corner"
    Hide(reader, view)
    # fit the rods: parallel projection looking down z
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    aspect = view.ViewSize[0] / view.ViewSize[1]
    view.CameraParallelProjection = 1
    view.CameraFocalPoint = [cx, cy, 0.0]
    view.CameraPosition = [cx, cy, 10.0 * max(x1 - x0, y1 - y0)]
    view.CameraViewUp = [0, 1, 0]
    view.CameraParallelScale = 0.55 * max(y1 - y0, (x1 - x0) / aspect)
    SaveScreenshot(png, view, ImageResolution=[width, height])


if __name__ == "__main__":
    main(*sys.argv[1:4])
