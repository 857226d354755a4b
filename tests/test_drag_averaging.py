"""On cells of the particle's size and smaller, a lone sphere settles at its
terminal velocity when the drag sees the void fraction averaged around it
(`dragAveragingRadius 3`), with and without smoothing.

Reference: the Dallavalle terminal velocity of a 2 mm glass sphere in water
(Di Felice's drag at eps = 1; the bisection of test_coupling_settling_sphere.py:
0.232 m/s, Re = 465). Without the average the sphere sees its own volume in
the void fraction of the cells it maps into - on 1 mm cells most of a cell -
and settles far too slowly; with it, the sphere's own volume counts as
V_p / (4/3 pi (3 d)^3) = 0.46 % of the void fraction, which moves the terminal
velocity by about 1 % (the drag grows as eps^-3.5 and the terminal velocity as
the drag to the power -1/1.5 at this Re), inside the 2 % of the assertion.

Case: a closed box, 16 x 44 x 16 mm, of water up to 38 mm under air (a
uniform pool gives p_rgh no right-hand side to converge on), the sphere
released 6 mm below the surface at the reference terminal velocity, coupling oneWay (the water stays
still: the slip is the particle velocity and no wall effect enters). It runs
0.12 s, 4.8 relaxation times of the linearised equation of motion
(tau = 2 v_t / (3 g (1 - rho_f / rho_p)) = 0.026 s for a drag growing as
slip^1.5), so the speed it ends at is within 1 % of the difference between
its own terminal velocity and the reference of that terminal velocity. Cells
of 2 mm (dx/dp = 1) and 1 mm (0.5); smoothing none and lambda = 3 d = 6 mm.
Cost: about 5-20 s each (11,264 cells at 1 mm, 60 steps).
"""

import math
import os
import re

import numpy as np
import pytest

from conftest import CASES
from foam_case import close_atmosphere, copy_case, set_entry
from test_coupling_settling_sphere import D, G, RHO_F, RHO_P, dallavalle_terminal_velocity

WIDTH, HEIGHT, SURFACE = 0.016, 0.044, 0.038
START = (0.008, SURFACE - 0.006, 0.008)
END_TIME = 0.12

BLOCK_MESH = """FoamFile { version 2.0; format ascii; class dictionary; object blockMeshDict; }
vertices
(
    (0 0 0) (@W 0 0) (@W @H 0) (0 @H 0)
    (0 0 @W) (@W 0 @W) (@W @H @W) (0 @H @W)
);
blocks ( hex (0 1 2 3 4 5 6 7) (@NX @NY @NX) simpleGrading (1 1 1) );
boundary
(
    leftWall    { type wall; faces ((0 4 7 3)); }
    rightWall   { type wall; faces ((1 2 6 5)); }
    lowerWall   { type wall; faces ((0 1 5 4)); }
    atmosphere  { type wall; faces ((3 7 6 2)); }
    frontAndBack { type wall; faces ((0 3 2 1) (4 5 6 7)); }
);
"""

DEM_PROPERTIES = """FoamFile { version 2.0; format ascii; class dictionary; object demProperties; }
coupling            oneWay;
voidFractionModel   divided;
voidFractionMin     0.3;
SMOOTHING
dragAveragingRadius RADIUS;
demTimeStepFraction 0.2;
dragModel           DiFelice;
forces              (pressureGradient viscousStress);
materials
{
    glass { density 2500; youngsModulus 5e6; poissonRatio 0.25; restitution 0.9; friction 0.3; }
}
particles
{
    one { type lattice; box BOX; diameter 0.002; count 1; velocity (0 VY 0); }
}
"""

SET_FIELDS = """FoamFile { version 2.0; format ascii; class dictionary; object setFieldsDict; }
defaultFieldValues ( volScalarFieldValue alpha.water 0 );
regions ( boxToCell { box (-1 -1 -1) (1 @SURFACE 1); fieldValues ( volScalarFieldValue alpha.water 1 ); } );
"""


def _settle(foam, tmp_path, name, cell, smoothing, radius):
    case = copy_case(os.path.join(CASES, "particleDamBreak"), str(tmp_path / name))
    n_width, n_height = round(WIDTH / cell), round(HEIGHT / cell)
    mesh = (BLOCK_MESH.replace("@W", str(WIDTH)).replace("@H", str(HEIGHT))
            .replace("@NX", str(n_width)).replace("@NY", str(n_height)))
    half = 0.5 * D + 0.0002
    box = "({} {} {}) ({} {} {})".format(*(c - half for c in START), *(c + half for c in START))
    smoothing_entry = ("smoothing { type diffusion; length %g; }" % smoothing) if smoothing else \
        "smoothing { type none; }"
    properties = DEM_PROPERTIES.replace("BOX", box).replace("SMOOTHING", smoothing_entry) \
        .replace("RADIUS", str(radius)).replace("VY", str(-dallavalle_terminal_velocity()))
    for path, text in (("system/blockMeshDict", mesh), ("constant/demProperties", properties),
                       ("system/setFieldsDict", SET_FIELDS.replace("@SURFACE", str(SURFACE)))):
        with open(os.path.join(case, path), "w") as handle:
            handle.write(text)
    control = os.path.join(case, "system", "controlDict")
    set_entry(control, "endTime", str(END_TIME))
    set_entry(control, "adjustTimeStep", "no")
    set_entry(control, "deltaT", "0.002")
    set_entry(control, "writeInterval", str(END_TIME))
    foam.restore0(case)
    close_atmosphere(case)
    foam.run(case, "blockMesh")
    foam.run(case, "setFields")
    log = foam.run(case, "demIsoFoam")
    assert re.search(rf"^\s*dragAveragingRadius\s+{radius}$", log, re.M), "the setting in effect is printed"
    table = np.loadtxt(os.path.join(case, "postProcessing", "dem", "0", "demStats.dat"))
    assert np.all(table[:, 1] == 1), "one particle"
    mass = RHO_P * math.pi * D**3 / 6
    return np.sqrt(2 * table[:, 2] / mass)


def test_the_run_time_covers_the_relaxation():
    """tau = 2 v_t / (3 g (1 - rho_f / rho_p)) of the docstring, against the run time."""
    tau = 2 * dallavalle_terminal_velocity() / (3 * G * (1 - RHO_F / RHO_P))
    assert END_TIME / tau > 4.5, (END_TIME, tau)


@pytest.mark.parametrize("cell", [0.002, 0.001], ids=["dx1dp", "dx0.5dp"])
@pytest.mark.parametrize("smoothing", [0.0, 3 * D], ids=["unsmoothed", "smoothed3dp"])
def test_lone_sphere_settles_at_its_terminal_velocity_on_fine_cells(foam, tmp_path, cell, smoothing):
    speed = _settle(foam, tmp_path, "case", cell, smoothing, 3)
    reference = dallavalle_terminal_velocity()
    print(f"cell {cell} smoothing {smoothing}: {speed[-1]:.5f} m/s against {reference:.5f}")
    assert abs(speed[-1] - reference) <= 0.02 * reference, (speed[-1], reference)
    # settled: the last 10 steps (0.02 s) change by < 0.2 %
    assert np.ptp(speed[-10:]) < 2e-3 * reference
