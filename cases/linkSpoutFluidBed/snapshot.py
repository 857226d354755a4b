# ParaView snapshots of the spout-fluid bed, rendered headless:
#     ../../tools/pvbatch-headless snapshot.py [case directory] [time]
# (default: this directory, t = 0.08 s, the time of the paper's Fig. 4).
# Writes next to this script
#   spoutAnnulus.png  the spout-annulus interface: the iso-surface of solid
#                     fraction 1 - voidfraction = 0.3 (the paper's Fig. 4),
#                     inside the outline of the lower part of the column;
#   snapshot.png      the same time: the void fraction on the mid-depth plane,
#                     half transparent, and behind it the particles of the back
#                     half of the bed coloured by speed.
import os
import sys

from paraview.simple import (
    Calculator,
    Clip,
    CellDatatoPointData,
    ColorBy,
    Contour,
    GetActiveViewOrCreate,
    GetColorTransferFunction,
    GetScalarBar,
    Hide,
    OpenDataFile,
    OpenFOAMReader,
    Outline,
    Render,
    SaveScreenshot,
    Show,
    Slice,
    Text,
)

here = os.path.dirname(os.path.abspath(__file__))
case = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else here
time = float(sys.argv[2]) if len(sys.argv) > 2 else 0.08

foam_file = os.path.join(case, os.path.basename(case) + ".foam")
open(foam_file, "a").close()
series = os.path.join(case, "particles", "particles.vtp.series")
if not os.path.isfile(series):
    sys.exit(f"snapshot.py: {series} not found: run the case first (./Allrun)")

WIDTH, DEPTH = 0.154, 0.084
# The bed and the fountain stay in the lower 0.35 m of the 1 m column
SHOWN_HEIGHT = 0.35

fluid = OpenFOAMReader(FileName=foam_file)
fluid.MeshRegions = ["internalMesh"]
fluid.CellArrays = ["voidfraction"]
times = list(fluid.TimestepValues)
nearest = min(times, key=lambda t: abs(t - time))
if abs(nearest - time) > 1e-9:
    sys.exit(f"snapshot.py: no fluid fields written at t = {time} s in {case} "
             f"(written: {times}); system/controlDict writeInterval")
# The lower part of the column only
lower = Clip(Input=fluid)
lower.ClipType = "Plane"
lower.ClipType.Origin = [0, 0, SHOWN_HEIGHT]
lower.ClipType.Normal = [0, 0, 1]
lower.Invert = 1
lower.Crinkleclip = 1
solid = Calculator(Input=lower, AttributeType="Cell Data", ResultArrayName="solidFraction",
                   Function="1 - voidfraction")
solid_points = CellDatatoPointData(Input=solid)
interface = Contour(Input=solid_points, ContourBy=["POINTS", "solidFraction"],
                    Isosurfaces=[0.3], ComputeScalars=0)
outline = Outline(Input=lower)
mid_plane = Slice(Input=solid)
mid_plane.SliceType = "Plane"
mid_plane.SliceType.Origin = [0.5 * WIDTH, 0.5 * DEPTH, 0.5 * SHOWN_HEIGHT]
mid_plane.SliceType.Normal = [0, 1, 0]

particles = OpenDataFile(series)
speed = Calculator(Input=particles, AttributeType="Point Data", ResultArrayName="speed",
                   Function="mag(velocity)")
# The beads behind the mid-depth plane, seen through it
back_half = Clip(Input=speed)
back_half.ClipType = "Plane"
back_half.ClipType.Origin = [0.5 * WIDTH, 0.5 * DEPTH, 0]
back_half.ClipType.Normal = [0, 1, 0]
back_half.Invert = 0


# One view for both pictures (pvbatch without a display renders one window)
def setup_view():
    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [560, 900]
    view.ViewTime = nearest
    view.OrientationAxesVisibility = 0
    view.Background = [1, 1, 1]
    view.UseColorPaletteForBackground = 0
    return view


def place_camera(view):
    """From the front (-y), a little from above and the side; after Show, which resets it."""
    view.CameraFocalPoint = [0.5 * WIDTH, 0.5 * DEPTH, 0.5 * SHOWN_HEIGHT]
    view.CameraPosition = [0.5 * WIDTH + 0.3, 0.5 * DEPTH - 1.0, 0.5 * SHOWN_HEIGHT + 0.35]
    view.CameraViewUp = [0, 0, 1]
    view.CameraParallelProjection = 0
    view.CameraViewAngle = 25


def label(view, text):
    title = Text(Text=text)
    display = Show(title, view)
    display.FontSize = 14
    display.Color = [0, 0, 0]
    display.WindowLocation = "Upper Center"
    return title


# Fig. 4: the spout-annulus interface
view = setup_view()
box = Show(outline, view)
box.DiffuseColor = box.AmbientColor = [0, 0, 0]
surface = Show(interface, view)
surface.ColorArrayName = ["POINTS", ""]
surface.DiffuseColor = surface.AmbientColor = [0.85, 0.33, 0.1]
title = label(view, f"solid fraction 0.3, t = {nearest:g} s")
place_camera(view)
Render(view)
SaveScreenshot(os.path.join(here, "spoutAnnulus.png"), view, ImageResolution=[560, 900])

# Particles by speed, void fraction on the mid-depth plane
Hide(interface, view)
Hide(title, view)
plane = Show(mid_plane, view)
plane.Opacity = 0.55
ColorBy(plane, ("CELLS", "voidfraction"))
eps_colours = GetColorTransferFunction("voidfraction")
eps_colours.ApplyPreset("Grayscale", True)
eps_colours.RescaleTransferFunction(0.35, 1.0)
eps_bar = GetScalarBar(eps_colours, view)
eps_bar.Title = "voidfraction, mid-depth"
eps_bar.ComponentTitle = ""
eps_bar.TitleColor = eps_bar.LabelColor = [0, 0, 0]
eps_bar.WindowLocation = "Any Location"
eps_bar.Orientation = "Horizontal"
eps_bar.Position = [0.04, 0.02]
eps_bar.ScalarBarLength = 0.42
eps_bar.RangeLabelFormat = "%-#.2f"
plane.SetScalarBarVisibility(view, True)
beads = Show(back_half, view)
beads.SetRepresentationType("Point Gaussian")
beads.GaussianRadius = 0.00125
beads.ShaderPreset = "Sphere"
ColorBy(beads, ("POINTS", "speed"))
speed_colours = GetColorTransferFunction("speed")
speed_colours.ApplyPreset("Jet", True)
speed_colours.RescaleTransferFunction(0.0, 5.0)
speed_bar = GetScalarBar(speed_colours, view)
speed_bar.Title = "particle speed (m/s)"
speed_bar.ComponentTitle = ""
speed_bar.TitleColor = speed_bar.LabelColor = [0, 0, 0]
speed_bar.WindowLocation = "Any Location"
speed_bar.Orientation = "Horizontal"
speed_bar.Position = [0.54, 0.02]
speed_bar.ScalarBarLength = 0.42
speed_bar.RangeLabelFormat = "%-#.1f"
beads.SetScalarBarVisibility(view, True)
label(view, f"voidfraction at mid-depth, beads behind it by speed, t = {nearest:g} s")
place_camera(view)
Render(view)
SaveScreenshot(os.path.join(here, "snapshot.png"), view, ImageResolution=[560, 900])
print(f"snapshot.py: spoutAnnulus.png, snapshot.png at t = {nearest:g} s from {case}")
