# Opens a rust-dem particle series with ParaView (pvbatch) and checks what ParaView reads:
#   pvbatch check_vtp_paraview.py <dir>/particles.vtp.series <particle count>
# Expected (written by rust-dem/examples/vtp_sample.rs): 3 time steps 0, 0.5, 1.0 s; point arrays
# id, diameter, velocity, angular_velocity, force; diameter 1 mm; x velocity 0.01 m/s; the block
# moves 0.01 m/s * t along x.
import sys
from paraview.simple import OpenDataFile, UpdatePipeline
from paraview import servermanager

series, count = sys.argv[1], int(sys.argv[2])
reader = OpenDataFile(series)
times = list(reader.TimestepValues)
assert times == [0.0, 0.5, 1.0], times
failures = []
x_min = []
for t in times:
    UpdatePipeline(time=t, proxy=reader)
    data = servermanager.Fetch(reader)
    n = data.GetNumberOfPoints()
    if n != count or data.GetNumberOfVerts() != count:
        failures.append("t=%g: %d points, %d verts, expected %d" % (t, n, data.GetNumberOfVerts(), count))
    pd = data.GetPointData()
    for name, comps in [("id", 1), ("diameter", 1), ("velocity", 3), ("angular_velocity", 3), ("force", 3)]:
        a = pd.GetArray(name)
        if a is None or a.GetNumberOfComponents() != comps or a.GetNumberOfTuples() != count:
            failures.append("t=%g: array %s missing or wrong shape" % (t, name))
    d = pd.GetArray("diameter").GetRange()
    if abs(d[0] - 1e-3) > 1e-15 or abs(d[1] - 1e-3) > 1e-15:
        failures.append("diameter range %s" % (d,))
    ids = pd.GetArray("id").GetRange()
    if ids != (0.0, float(count - 1)):
        failures.append("id range %s" % (ids,))
    vx = pd.GetArray("velocity").GetRange(0)
    if abs(vx[0] - 0.01) > 1e-15 or abs(vx[1] - 0.01) > 1e-15:
        failures.append("velocity x range %s" % (vx,))
    x_min.append(data.GetBounds()[0])
shift = [x - x_min[0] for x in x_min]
if any(abs(s - 0.01 * t) > 1e-12 for s, t in zip(shift, times)):
    failures.append("x shift %s, expected 0.01*t" % (shift,))
if failures:
    print("PARAVIEW CHECK FAILED:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("%s read %s: %d time steps, %d particles each, arrays and values as written" % (
    servermanager.vtkSMProxyManager.GetParaViewSourceVersion(), series, len(times), count))
