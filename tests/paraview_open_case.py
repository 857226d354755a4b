# Opens a finished demIsoFoam case the way a user does in ParaView and reports what ParaView read.
# Run by tests/test_paraview.py (not a test itself):
#     tools/pvbatch-headless tests/paraview_open_case.py <case>/<name>.foam <series> <png> <json>
# The fluid goes through ParaView's OpenFOAM reader (cell data, internal mesh), the particles
# through the VTK .series index; the last time of each is rendered to <png> (fluid coloured by
# alpha.water, particles as points), and the particle arrays of the last time as ParaView read
# them are written to <json> (doubles as Python floats, which JSON keeps exactly). It prints one line
#     PARAVIEW_RESULT {json}
# with the counts and ranges; the test compares them with the case (the script checks nothing
# itself, so a failure message always comes from the test, with its reference).
import json
import sys

from paraview import servermanager
from paraview.simple import (
    ColorBy,
    GetActiveViewOrCreate,
    MergeBlocks,
    OpenDataFile,
    OpenFOAMReader,
    Render,
    ResetCamera,
    SaveScreenshot,
    Show,
    UpdatePipeline,
)

foam_file, series_file, png_file, arrays_file = sys.argv[1:5]

fluid = OpenFOAMReader(FileName=foam_file)
fluid.MeshRegions = ["internalMesh"]
fluid.CellArrays = ["voidfraction", "alpha.water", "U", "p_rgh"]
# cell values as written, not interpolated to the points
fluid.Createcelltopointfiltereddata = 0
fluid_times = list(fluid.TimestepValues)
fluid_last = fluid_times[-1]
merged = MergeBlocks(Input=fluid)
UpdatePipeline(time=fluid_last, proxy=merged)
grid = servermanager.Fetch(merged)
cells = grid.GetCellData()
eps = cells.GetArray("voidfraction")
alpha = cells.GetArray("alpha.water")

particles = OpenDataFile(series_file)
particle_times = list(particles.TimestepValues)
particle_last = particle_times[-1]
UpdatePipeline(time=particle_last, proxy=particles)
cloud = servermanager.Fetch(particles)
diameter = cloud.GetPointData().GetArray("diameter")

view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [800, 600]
view.ViewTime = fluid_last
fluid_display = Show(merged, view)
ColorBy(fluid_display, ("CELLS", "alpha.water"))
# see-through, so the bed inside the 12 mm slab shows
fluid_display.Opacity = 0.4
particle_display = Show(particles, view)
particle_display.SetRepresentationType("Points")
particle_display.PointSize = 3
particle_display.AmbientColor = [0.9, 0.5, 0.1]
particle_display.DiffuseColor = [0.9, 0.5, 0.1]
ColorBy(particle_display, None)
ResetCamera(view)
Render(view)
SaveScreenshot(png_file, view, ImageResolution=[800, 600])

result = {
    "paraview": servermanager.vtkSMProxyManager.GetParaViewSourceVersion(),
    "fluid_times": fluid_times,
    "fluid_cells": grid.GetNumberOfCells(),
    "voidfraction": None if eps is None else list(eps.GetRange()),
    "voidfraction_tuples": 0 if eps is None else eps.GetNumberOfTuples(),
    "alpha": None if alpha is None else list(alpha.GetRange()),
    "particle_times": particle_times,
    "particle_points": cloud.GetNumberOfPoints(),
    "particle_verts": cloud.GetNumberOfVerts(),
    "diameter": None if diameter is None else list(diameter.GetRange()),
}

def tuples(array):
    return [list(array.GetTuple(i)) for i in range(array.GetNumberOfTuples())]


point_data = cloud.GetPointData()
arrays = {point_data.GetArrayName(k): tuples(point_data.GetArray(k))
          for k in range(point_data.GetNumberOfArrays())}
arrays["Points"] = [list(cloud.GetPoint(i)) for i in range(cloud.GetNumberOfPoints())]
with open(arrays_file, "w") as handle:
    json.dump(arrays, handle)

print("PARAVIEW_RESULT " + json.dumps(result))
