"""The quasi-2D spouted bed of Zhang et al. (2017) (cases/zhangSpoutedBed, the method paper's
section 3.1): the quick variant with the gas at 15 m/s through the slot, `./Allrun -quick -Ug 15`
(the committed settled bed of H_b = 124 mm, 1 s), run once on a copy of the case as committed.
The cone's inclined walls are blockMesh faces, and the particle walls are the mesh's wall
patches. At the paper's 4.39 m/s, and at 10 m/s, this bed stays at rest (below minimum spouting:
the case README); at 15 m/s it spouts, with a low fountain. The run shows what such a bed must:

- every bead inside the bed's walls at every particle file (the column 210 x 36 mm and the true
  cone of the paper's Table 1: 45 mm bottom, walls 30 deg off the vertical; a bead may overlap a
  wall by its contact overlap only, bounded here by 0.05 d), and none lost;
- the beads in contact with the inclined walls slide along them: their mean velocity normal to
  the wall vanishes (a bead on a rigid plane can neither enter it nor, while it stays in
  contact, leave it), here within 5 % of their mean speed down the wall, which is downward;
- the time-averaged vertical bead velocity Usz (from 0.4 s) upward on the centreline in the
  spout (z = 0.02 - 0.10 m) and downward next to both inclined walls at z = 0.03, 0.06 and
  0.09 m (the annulus): what the gas lifts in the spout comes down in the annulus (mass balance
  of the solids; Mathur & Epstein, Spouted Beds, 1974, ch. 1);
- the gas leaves through the top as it enters through the slot: the inlet's volume flux is
  Ug A_slot = 15 m/s x 30 mm x 36 mm (the boundary condition), and the outlet's, averaged
  over the run, equals it within 1 % (an incompressible gas; the solid volume inside the column
  is constant as no bead leaves; the mapped volume changes only where eps is bounded).
The quick run takes about 70 s of CPU time.
"""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import CASES, ROOT
from foam_case import copy_case

sys.path.insert(0, os.path.join(ROOT, "tools"))
import vtp_particles  # noqa: E402

CASE = os.path.join(CASES, "zhangSpoutedBed")
D = 0.006
WIDTH, THICKNESS, HEIGHT = 0.21, 0.036, 1.2
BOTTOM_LEFT, BOTTOM_RIGHT = 0.0825, 0.1275
TAN30 = math.tan(math.radians(30))
CONE = 0.0825 / TAN30
UG, SLOT = 15.0, 0.03 * 0.036
START = 0.4          # the averages start after the spout has opened


@pytest.fixture(scope="module")
def quick(foam, tmp_path_factory):
    case = copy_case(CASE, str(tmp_path_factory.mktemp("zhang") / "zhangSpoutedBed"))
    result = subprocess.run(["./Allrun", "-quick", "-Ug", "15"], cwd=case, env=foam.env,
                            capture_output=True, text=True)
    log = os.path.join(case, "log.demIsoFoam")
    tail = open(log).read()[-3000:] if os.path.exists(log) else ""
    assert result.returncode == 0 and "End" in tail, result.stdout + result.stderr + tail
    return case


def series(case):
    return os.path.join(case, "particles", "particles.vtp.series")


def test_beads_stay_inside_the_walls(quick):
    beads = sum(1 for line in open(os.path.join(quick, "constant", "bed"))
                if line.strip() and not line.startswith("#"))
    tolerance = 0.05 * D
    frames = 0
    for time, frame in vtp_particles.read_series(series(quick)):
        frames += 1
        x, y, z = frame["Points"].T
        r = frame["diameter"] / 2
        assert len(x) == beads, f"t = {time}: {len(x)} beads of {beads}"
        # signed distance of each centre inside the inclined walls (positive inside)
        left = ((x - (BOTTOM_LEFT - z * TAN30)) * math.cos(math.radians(30)))
        right = (((BOTTOM_RIGHT + z * TAN30) - x) * math.cos(math.radians(30)))
        in_cone = z < CONE
        gaps = {
            "bottom": z - r, "top": HEIGHT - z - r,
            "front": y - r, "back": THICKNESS - y - r,
            "left wall": x - r, "right wall": WIDTH - x - r,
            "left cone wall": np.where(in_cone, left - r, np.inf),
            "right cone wall": np.where(in_cone, right - r, np.inf),
        }
        for wall, gap in gaps.items():
            worst = int(np.argmin(gap))
            assert gap[worst] > -tolerance, (
                f"t = {time}: bead at {frame['Points'][worst]} crosses the {wall} by "
                f"{-gap[worst] * 1000:.3f} mm (bound {tolerance * 1000:.2f} mm)")
    assert frames >= 90          # particleWriteInterval 0.01 s over 1 s


def test_beads_slide_along_the_inclined_walls(quick):
    cos30, sin30 = math.cos(math.radians(30)), 0.5
    normal, tangent = [], []
    for time, frame in vtp_particles.read_series(series(quick), START):
        x, y, z = frame["Points"].T
        r = frame["diameter"] / 2
        u, w = frame["velocity"][:, 0], frame["velocity"][:, 2]
        # within 0.1 d of touching, below the cone's top less a bead; normal into the bed,
        # tangent up the wall
        band = (z > 0.01) & (z < CONE - D)
        left = band & (((x - (BOTTOM_LEFT - z * TAN30)) * cos30 - r) < 0.1 * D)
        right = band & ((((BOTTOM_RIGHT + z * TAN30) - x) * cos30 - r) < 0.1 * D)
        normal += [u[left] * cos30 + w[left] * sin30, -u[right] * cos30 + w[right] * sin30]
        tangent += [-u[left] * sin30 + w[left] * cos30, u[right] * sin30 + w[right] * cos30]
    normal, tangent = np.concatenate(normal), np.concatenate(tangent)
    assert len(normal) >= 1000, len(normal)
    assert tangent.mean() < 0, f"mean velocity up the wall {tangent.mean():.4f} m/s"
    assert abs(normal.mean()) < 0.05 * abs(tangent.mean()), (
        f"mean velocity into the bed {normal.mean():.5f} m/s against "
        f"{tangent.mean():.5f} m/s along the wall ({len(normal)} bead samples)")


def test_spout_rises_and_annulus_descends(quick):
    # the centreline in the spout above the slot, above the first bead layer
    edges = np.array([0.02, 0.04, 0.06, 0.08, 0.10])
    spout = vtp_particles.binned_statistics(series(quick), "velocity", 2, edges, start=START,
                                            bands=[(0, 0.105 - 0.0075, 0.105 + 0.0075)])
    assert spout.frames >= 50 and np.all(spout.count >= 20), spout.count
    usz = spout.mean[:, 2]
    assert np.all(usz > 0), f"centreline Usz {usz} m/s at z = {edges[:-1]} - {edges[1:]} m"
    # next to the inclined walls: a band 15 mm wide along each wall in 10 mm slabs
    for z0 in (0.03, 0.06, 0.09):
        x_left, x_right = BOTTOM_LEFT - z0 * TAN30, BOTTOM_RIGHT + z0 * TAN30
        for low, high in ((x_left, x_left + 0.015), (x_right - 0.015, x_right)):
            stats = vtp_particles.binned_statistics(series(quick), "velocity", 0, [low, high],
                                                    start=START,
                                                    bands=[(2, z0 - 0.005, z0 + 0.005)])
            assert stats.count[0] >= 20, stats.count
            assert stats.mean[0, 2] < 0, (
                f"Usz {stats.mean[0, 2]:.4f} m/s next to the wall at z = {z0} m, "
                f"x = {low:.4f} - {high:.4f} m")


def surface_values(case, name):
    path = os.path.join(case, "postProcessing", name, "0", "surfaceFieldValue.dat")
    rows = np.loadtxt(path, comments="#")
    return rows[:, 0], rows[:, 1]


def test_gas_leaves_as_it_enters(quick):
    time, inlet = surface_values(quick, "inletFlux")
    time_out, outlet = surface_values(quick, "outletFlux")
    assert len(time) == len(time_out) and len(time) > 100
    np.testing.assert_allclose(inlet, -UG * SLOT, rtol=1e-6)
    steps = np.diff(np.concatenate([[0.0], time]))
    late = time > 0.1
    mean_out = float(np.sum(outlet[late] * steps[late]) / np.sum(steps[late]))
    assert abs(mean_out - UG * SLOT) < 0.01 * UG * SLOT, (mean_out, UG * SLOT)
