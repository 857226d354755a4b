# ParaView snapshots of a sunSakaiDamBreak run: the particles as spheres of their diameter,
# coloured by speed, and the interface as the alpha.water = 0.5 surface, in the tank's outline.
#     ../../tools/pvbatch-headless snapshot.py CASE OUTDIR [TIME ...]
# writes OUTDIR/snapshot_<time>.png for each TIME (default 0.1 0.2 0.3 0.4 s, the paper's
# Figure 7) and prints each file's path. CASE is a run of this case (its own directory, or a
# copy such as bench/sun-sakai-dam-break.sh makes); the fluid is read through CASE/<name>.foam
# (created when missing), the particles through CASE/particles/particles.vtp.series.
import os
import sys

from paraview.simple import (
    ColorBy,
    Contour,
    GetActiveViewOrCreate,
    GetColorTransferFunction,
    Glyph,
    OpenDataFile,
    OpenFOAMReader,
    Outline,
    Render,
    SaveScreenshot,
    Show,
    Text,
)

if len(sys.argv) < 3:
    sys.exit("usage: pvbatch snapshot.py CASE OUTDIR [TIME ...]")
case, outdir = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
times = [float(t) for t in sys.argv[3:]] or [0.1, 0.2, 0.3, 0.4]
foam_file = os.path.join(case, os.path.basename(case) + ".foam")
if not os.path.exists(foam_file):
    open(foam_file, "w").close()
series = os.path.join(case, "particles", "particles.vtp.series")
os.makedirs(outdir, exist_ok=True)

fluid = OpenFOAMReader(FileName=foam_file)
fluid.MeshRegions = ["internalMesh"]
fluid.CellArrays = ["alpha.water"]
available = list(fluid.TimestepValues)
# alpha.water interpolated to the points, for a smooth 0.5 surface
interface = Contour(Input=fluid, ContourBy=["POINTS", "alpha.water"], Isosurfaces=[0.5])

view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [1000, 640]
view.Background = [1, 1, 1]
view.OrientationAxesVisibility = 0
try:
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass

outline = Show(Outline(Input=fluid), view)
outline.DiffuseColor = outline.AmbientColor = [0.2, 0.2, 0.2]
surface = Show(interface, view)
ColorBy(surface, None)
surface.DiffuseColor = surface.AmbientColor = [0.35, 0.6, 0.95]
surface.Opacity = 0.45

if os.path.isfile(series):
    particles = OpenDataFile(series)
    spheres = Glyph(Input=particles, GlyphType="Sphere")
    spheres.ScaleArray = ["POINTS", "diameter"]
    spheres.ScaleFactor = 1.0
    spheres.GlyphMode = "All Points"
    spheres.GlyphType.Radius = 0.5
    spheres.GlyphType.ThetaResolution = 8
    spheres.GlyphType.PhiResolution = 8
    shown = Show(spheres, view)
    ColorBy(shown, ("POINTS", "velocity", "Magnitude"))
    speed = GetColorTransferFunction("velocity")
    speed.ApplyPreset("Jet", True)
    speed.RescaleTransferFunction(0.0, 1.5)
    shown.SetScalarBarVisibility(view, True)
    bar = speed.GetScalarBarWidget(view) if hasattr(speed, "GetScalarBarWidget") else None
    try:
        from paraview.simple import GetScalarBar
        bar = GetScalarBar(speed, view)
        bar.Title = "particle speed (m/s)"
        bar.ComponentTitle = ""
        bar.TitleColor = bar.LabelColor = [0, 0, 0]
    except Exception:  # an older ParaView keeps its default bar
        pass

label = Text()
label_display = Show(label, view)
label_display.Color = [0, 0, 0]
label_display.FontSize = 18
label_display.WindowLocation = "Upper Left Corner"

# Looking at the front (y = 0) side from a little above and to the left (after a first render,
# which would reset the camera)
Render(view)
view.CameraPosition = [-0.07, -0.40, 0.25]
view.CameraFocalPoint = [0.1, 0.05, 0.1]
view.CameraViewUp = [0, 0, 1]
view.CameraViewAngle = 30

for time in times:
    # the nearest written time of the fluid (the particles are written every 0.01 s)
    nearest = min(available, key=lambda t: abs(t - time)) if available else time
    view.ViewTime = nearest
    label.Text = f"t = {nearest:g} s"
    Render(view)
    png = os.path.join(outdir, f"snapshot_{nearest:g}.png")
    SaveScreenshot(png, view, ImageResolution=[1000, 640])
    print(png)
