"""The output opens in ParaView: pvbatch (under tools/pvbatch-headless) on a small finished
case reads the fluid through ParaView's OpenFOAM reader and the particles
(zlib-compressed VTK PolyData) through their VTK .series, and renders a PNG.
The project's own particle reader (tools/vtp_particles.py) reads the same
file to the same values as ParaView, bit for bit.

Case: cases/particleDamBreak (2,030 beads, 20 x 20 cells) run to 0.02 s
with writes at 0.01 and 0.02 s (about 20 steps, 1 s). The pvbatch script is
tests/paraview_open_case.py; it only reports what ParaView read, the
comparisons are here. References: the particle count is what the solver
reports for its particles (log line `DEM: particles = N`; the demProperties
lattice is 29 x 14 x 5 = 2030); the void fraction must lie in
[voidFractionMin, 1] (voidFractionMin from the case's demProperties) and
equal, to float precision, what the solver wrote in the last time directory.

Needs ParaView (pvbatch) and an X server (Debian packages paraview, xvfb,
xauth; ./Allrun installs them, also under CI=true). Missing ones make the
test fail, not skip. Cost: about 10 s (pvbatch start-up and rendering).
"""

import json
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from conftest import CASES, ROOT, TESTS
from foam_case import copy_case, read_internal_field, set_entry, time_dirs

N_CELLS = 400
PVBATCH_HEADLESS = os.path.join(ROOT, "tools", "pvbatch-headless")


def _tools(foam):
    missing = [name for name in ("pvbatch", "Xvfb", "xauth") if shutil.which(name, path=foam.env.get("PATH")) is None]
    if missing:
        pytest.fail(
            "ParaView test needs " + " and ".join(missing) + " on PATH: install the Debian packages "
            "paraview xvfb xauth (./Allrun installs them)"
        )


def _run_case(foam, case):
    control = os.path.join(case, "system", "controlDict")
    set_entry(control, "endTime", "0.02")
    set_entry(control, "writeInterval", "0.01")
    foam.restore0(case)
    foam.run(case, "blockMesh")
    foam.run(case, "setFields")
    return foam.run(case, "demIsoFoam")


def test_case_opens_in_paraview(foam, tmp_path):
    _tools(foam)
    case = copy_case(os.path.join(CASES, "particleDamBreak"), str(tmp_path / "particleDamBreak"))
    log = _run_case(foam, case)
    counts = [int(n) for n in re.findall(r"DEM: particles = (\d+)", log)]
    assert counts, "no DEM log line"
    expected_particles = counts[-1]
    assert expected_particles == 2030
    with open(os.path.join(case, "constant", "demProperties")) as handle:
        eps_min = float(re.search(r"^\s*voidFractionMin\s+([^;]+);", handle.read(), re.M).group(1))

    foam_file = os.path.join(case, "particleDamBreak.foam")
    open(foam_file, "w").close()
    series = os.path.join(case, "particles", "particles.vtp.series")
    png = os.path.join(case, "particleDamBreak.png")
    arrays_file = os.path.join(case, "paraview-particles.json")
    command = [PVBATCH_HEADLESS, os.path.join(TESTS, "paraview_open_case.py"), foam_file, series, png, arrays_file]
    result = subprocess.run(command, env=foam.env, capture_output=True, text=True, timeout=600)
    output = result.stdout + result.stderr
    with open(os.path.join(case, "log.pvbatch"), "w") as handle:
        handle.write(output)
    lines = [line for line in output.splitlines() if line.startswith("PARAVIEW_RESULT ")]
    assert result.returncode == 0 and lines, f"pvbatch failed (status {result.returncode}):\n{output[-3000:]}"
    read = json.loads(lines[-1][len("PARAVIEW_RESULT "):])
    print(f"ParaView read: {read}")

    # the fluid: every written time, every cell, voidfraction in [eps_min, 1]
    written = time_dirs(case)
    assert written == ["0.01", "0.02"], written
    assert np.allclose(read["fluid_times"], [float(t) for t in written], rtol=0, atol=1e-12)
    assert read["fluid_cells"] == N_CELLS
    assert read["voidfraction_tuples"] == N_CELLS, "voidfraction is not a cell array of the internal mesh"
    eps_low, eps_high = read["voidfraction"]
    assert eps_min <= eps_low and eps_high <= 1.0, (eps_low, eps_high, eps_min)
    eps_file = read_internal_field(os.path.join(case, written[-1], "voidfraction"), N_CELLS)
    # ParaView's reader holds the values as 32-bit floats
    assert eps_low == pytest.approx(eps_file.min(), rel=1e-6)
    assert eps_high == pytest.approx(eps_file.max(), rel=1e-6)
    assert eps_low < 0.7, "the bed is mapped (not a field of ones)"
    assert read["alpha"] == [0.0, 1.0]

    # the particles: the series' last file has every particle, at the fluid's last time
    with open(series) as handle:
        entries = json.load(handle)["files"]
    assert read["particle_times"] == pytest.approx([entry["time"] for entry in entries], abs=1e-15)
    assert read["particle_times"][-1] == pytest.approx(read["fluid_times"][-1], abs=1e-12)
    assert read["particle_points"] == expected_particles
    assert read["particle_verts"] == expected_particles
    assert read["diameter"] == pytest.approx([0.002, 0.002], abs=1e-15)
    with open(os.path.join(os.path.dirname(series), entries[-1]["name"])) as handle:
        assert 'compressor="vtkZLibDataCompressor"' in handle.read(400)

    # the project's reader gives what ParaView gives, bit for bit
    sys.path.insert(0, os.path.join(ROOT, "tools"))
    import vtp_particles

    with open(arrays_file) as handle:
        paraview_arrays = json.load(handle)
    time, ours = list(vtp_particles.read_series(series))[-1]
    assert time == entries[-1]["time"]
    assert ours["TimeValue"][0] == time
    names = {"id", "diameter", "velocity", "angular_velocity", "force", "Points"}
    assert names <= set(paraview_arrays) and names <= set(ours), (sorted(paraview_arrays), sorted(ours))
    for name in names:
        theirs = np.array(paraview_arrays[name]).reshape(ours[name].shape)
        assert np.array_equal(ours[name].astype(float), theirs), f"{name}: the readers differ"
    assert len(np.unique(ours["id"])) == expected_particles
    assert np.any(ours["velocity"] != 0), "a field of zeros compares trivially"

    # the picture: 800 x 600, not blank (the fluid, the interface and the bed differ in colour)
    from PIL import Image

    assert os.path.getsize(png) > 3000, f"{png}: {os.path.getsize(png)} bytes"
    pixels = np.asarray(Image.open(png).convert("RGB"), dtype=float)
    assert pixels.shape == (600, 800, 3)
    colours = np.unique(pixels.reshape(-1, 3), axis=0)
    print(f"{png}: {os.path.getsize(png)} bytes, pixel std {pixels.std():.1f}, {len(colours)} colours")
    assert pixels.std() > 10.0
    assert len(colours) >= 10
    # the particles are drawn orange (0.9, 0.5, 0.1) over the liquid: reddish pixels with green
    orange = (pixels[..., 0] > 150) & (pixels[..., 1] > 50) & (pixels[..., 1] < 130) & (pixels[..., 2] < 80)
    assert orange.mean() > 0.005, f"no particles visible ({orange.mean():.4f} of the pixels orange)"
