"""ParaView snapshot of the notched disc after one revolution: alpha.water of
the isoAdvector run, its interface (the alpha.water = 0.5 surface) in green,
MULES's in blue and the initial interface in black, on the finest mesh with
both free runs finished.

    ../../tools/pvbatch-headless snapshot.py        # writes snapshot.png next to this file
"""

import os
import re
import sys

from paraview.simple import (
    CellDatatoPointData, ColorBy, Contour, GetActiveViewOrCreate,
    GetColorTransferFunction, GetScalarBar, OpenFOAMReader, PolyLineSource, Render, SaveScreenshot,
    Show, Text,
)

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import notched_disc  # noqa: E402

RUNS = os.path.join(HERE, "runs")


def finest_mesh():
    done = {}
    for name in os.listdir(RUNS) if os.path.isdir(RUNS) else []:
        match = re.fullmatch(r"N(\d+)-(isoAdvector|MULES)-free", name)
        if match and os.path.isfile(os.path.join(RUNS, name, "log.time")):
            done.setdefault(int(match.group(1)), set()).add(match.group(2))
    both = [n for n, methods in done.items() if methods == {"isoAdvector", "MULES"}]
    if not both:
        sys.exit(f"snapshot.py: no mesh in {RUNS} with both free runs finished; run ./Allrun first")
    return max(both)


def reader(run):
    foam = os.path.join(RUNS, run, run + ".foam")
    if not os.path.isfile(foam):
        open(foam, "a").close()
    source = OpenFOAMReader(FileName=foam)
    source.MeshRegions = ["internalMesh"]
    source.CellArrays = ["alpha.water"]
    return source


def interface(source):
    points = CellDatatoPointData(Input=source)
    return Contour(Input=points, ContourBy=["POINTS", "alpha.water"], Isosurfaces=[0.5])


def main():
    n = finest_mesh()
    iso = reader(f"N{n}-isoAdvector-free")
    mules = reader(f"N{n}-MULES-free")
    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [900, 760]
    view.ViewTime = 1.0
    view.OrientationAxesVisibility = 0
    view.Background = [1, 1, 1]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass

    field = Show(iso, view)
    ColorBy(field, ("CELLS", "alpha.water"))
    lut = GetColorTransferFunction("alpha.water")
    lut.ApplyPreset("Blues", True)
    lut.InvertTransferFunction()
    lut.RescaleTransferFunction(0.0, 1.0)
    bar = GetScalarBar(lut, view)
    bar.Title = "alpha.water (isoAdvector)"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    field.SetScalarBarVisibility(view, True)

    # The exact shape, on the front face of the mesh (y = -0.025)
    x, z = notched_disc.exact_outline()
    outline = PolyLineSource(Points=[c for p in zip(x, [-0.03] * len(x), z) for c in p])
    for source, colour, width in (
        (outline, [0, 0, 0], 3.0),
        (interface(iso), [0.0, 0.65, 0.0], 2.5),
        (interface(mules), [0.85, 0.1, 0.1], 2.5),
    ):
        shown = Show(source, view)
        if source is not outline:
            ColorBy(shown, None)
        shown.AmbientColor = shown.DiffuseColor = colour
        shown.LineWidth = width
        shown.Representation = "Wireframe"

    label = Text(Text=f"Notched disc, {n} x {n} cells, after one revolution (t = 1)\n"
                      "black: exact (initial) shape, green: isoAdvector, red: MULES (alpha.water = 0.5)")
    shown = Show(label, view)
    shown.Color = [0, 0, 0]
    shown.FontSize = 14
    shown.WindowLocation = "Upper Center"

    Render(view)
    view.CameraParallelProjection = 1
    view.CameraFocalPoint = [0.5, 0.0, 0.75]
    view.CameraPosition = [0.5, -5.0, 0.75]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.CameraParallelScale = 0.2
    Render(view)
    SaveScreenshot(os.path.join(HERE, "snapshot.png"), view, ImageResolution=[900, 760])
    print(f"snapshot.png: N{n}, isoAdvector and MULES at t = 1")


main()
