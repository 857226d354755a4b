# ParaView snapshot of a run of zhangSpoutedBed, the lower 0.44 m of the column at the last
# particle time: on the left the beads as spheres coloured by speed in front of the column's back
# wall (grey: the cone's inclined walls show as its edges), on the right, shifted by 0.24 m, the
# gas's void fraction on the mid-plane (y = 18 mm; single-phase, so the void fraction is the
# whole fluid), where the spout shows as the dilute channel above the slot.
#     ../../tools/pvbatch-headless snapshot.py <run directory> <png>
import os
import sys

from paraview.simple import (
    Calculator, ColorBy, GetActiveViewOrCreate, GetColorTransferFunction, Glyph, OpenDataFile,
    GetScalarBar, OpenFOAMReader, Render, SaveScreenshot, Show, Slice, Transform, UpdatePipeline,
)

SHIFT = 0.24          # m: the void-fraction panel's offset in x

run, png = sys.argv[1:3]
foam = os.path.join(run, "zhangSpoutedBed.foam")
open(foam, "a").close()

fluid = OpenFOAMReader(FileName=foam)
fluid.MeshRegions = ["internalMesh"]
fluid.CellArrays = ["voidfraction"]
particles = OpenDataFile(os.path.join(run, "particles", "particles.vtp.series"))
time = list(particles.TimestepValues)[-1]

view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [1000, 800]
view.ViewTime = time
view.OrientationAxesVisibility = 0
view.UseColorPaletteForBackground = 0
view.Background = [1, 1, 1]

back = Slice(Input=fluid)
back.SliceType.Origin = [0.105, 0.0359, 0.2]
back.SliceType.Normal = [0, 1, 0]
back_display = Show(back, view)
back_display.ColorArrayName = ["POINTS", ""]
back_display.AmbientColor = back_display.DiffuseColor = [0.85, 0.85, 0.85]

mid = Slice(Input=fluid)
mid.SliceType.Origin = [0.105, 0.018, 0.2]
mid.SliceType.Normal = [0, 1, 0]
plane = Transform(Input=mid)
plane.Transform.Translate = [SHIFT, 0, 0]
UpdatePipeline(time=time, proxy=plane)
plane_display = Show(plane, view)
ColorBy(plane_display, ("CELLS", "voidfraction"))
eps = GetColorTransferFunction("voidfraction")
eps.ApplyPreset("Grayscale", True)
eps.RescaleTransferFunction(0.3, 1.0)
plane_display.SetScalarBarVisibility(view, True)
eps_bar = GetScalarBar(eps, view)
eps_bar.WindowLocation = "Any Location"
eps_bar.Position = [0.62, 0.55]
eps_bar.Title = "voidfraction"
eps_bar.TitleColor = eps_bar.LabelColor = [0, 0, 0]

speed = Calculator(Input=particles, ResultArrayName="speed", Function="mag(velocity)")
beads = Glyph(Input=speed, GlyphType="Sphere")
beads.ScaleArray = ["POINTS", "diameter"]
beads.ScaleFactor = 1.0
beads.GlyphMode = "All Points"
beads.GlyphType.ThetaResolution = 10
beads.GlyphType.PhiResolution = 10
bead_display = Show(beads, view)
ColorBy(bead_display, ("POINTS", "speed"))
colours = GetColorTransferFunction("speed")
colours.ApplyPreset("Viridis (matplotlib)", True)
colours.RescaleTransferFunction(0.0, 1.5)
bead_display.SetScalarBarVisibility(view, True)
speed_bar = GetScalarBar(colours, view)
speed_bar.WindowLocation = "Any Location"
speed_bar.Position = [0.18, 0.55]
speed_bar.Title = "bead speed (m/s)"
speed_bar.TitleColor = speed_bar.LabelColor = [0, 0, 0]

# looking along +y at the front (y = 0), the lower 0.44 m of both panels
Render(view)
view.CameraPosition = [0.105 + SHIFT / 2, -1.0, 0.21]
view.CameraFocalPoint = [0.105 + SHIFT / 2, 0.018, 0.21]
view.CameraViewUp = [0, 0, 1]
view.CameraParallelProjection = 1
view.CameraParallelScale = 0.22
Render(view)
SaveScreenshot(png, view, ImageResolution=[1000, 800])
print(f"snapshot of {run} at t = {time} s: {png}")
