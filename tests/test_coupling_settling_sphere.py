"""A single glass sphere settling in still water reaches the terminal
velocity of the selected drag correlation within 2 %.

Reference: the force balance of a sphere at terminal velocity v_t,
    (rho_p - rho_f) g pi d^3 / 6 = 1/2 C_d(Re) rho_f (pi d^2 / 4) v_t^2,
with the Dallavalle C_d(Re) = (0.63 + 4.8 / sqrt(Re))^2, Re = rho_f d v_t / mu,
which is Di Felice's (1994) drag at eps = 1 (the sphere occupies 5e-4 of its
cell). Solved by bisection in tools/reference_correlations.py, independently of rust-dem. The particle
speed is read from postProcessing/dem/0/demStats.dat (kinetic energy of the
one particle: a falling sphere does not rotate), and checked against its
mean-velocity columns.

With coarseGraining k the sphere is a parcel of k d standing for k^3 real spheres of d: its
weight and its drag (k^3 times a real sphere's at the same slip) both scale with k^3, so it
must settle at the same terminal velocity, that of the real sphere.

Coupling oneWay: the still water stays still, so the slip is the particle
velocity (two-way, the water in the particle's cell would follow it). The
buoyancy is the pressureGradient force -V_p grad p of the hydrostatic p.
"""

import math
import os
import sys

import numpy as np
import pytest

from conftest import CASES, ROOT
from foam_case import close_atmosphere, copy_case, set_entry

sys.path.insert(0, os.path.join(ROOT, "tools"))
from reference_correlations import terminal_velocity  # noqa: E402

RHO_P, RHO_F, MU, D, G = 2500.0, 1000.0, 1.0e-3, 0.002, 9.81

BLOCK_MESH = """FoamFile { version 2.0; format ascii; class dictionary; object blockMeshDict; }
// 0.04 x 0.24 x 0.04 m, 20 mm cells
vertices
(
    (0 0 0) (0.04 0 0) (0.04 0.24 0) (0 0.24 0)
    (0 0 0.04) (0.04 0 0.04) (0.04 0.24 0.04) (0 0.24 0.04)
);
blocks ( hex (0 1 2 3 4 5 6 7) (2 12 2) simpleGrading (1 1 1) );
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
coarseGraining      K;
voidFractionModel   divided;
voidFractionMin     0.3;
demTimeStepFraction 0.2;
dragModel           DiFelice;
forces              (pressureGradient viscousStress);
materials
{
    glass { density 2500; youngsModulus 5e6; poissonRatio 0.25; restitution 0.9; friction 0.3; }
}
particles
{
    one
    {
        type        lattice;
        box         BOX;
        diameter    0.002;
        count       1;
    }
}
"""

SET_FIELDS = """FoamFile { version 2.0; format ascii; class dictionary; object setFieldsDict; }
// water up to y = 0.22 m, air in the top cell row of the closed box
defaultFieldValues ( volScalarFieldValue alpha.water 0 );
regions ( boxToCell { box (-1 -1 -1) (1 0.22 1); fieldValues ( volScalarFieldValue alpha.water 1 ); } );
"""


def dallavalle_terminal_velocity():
    return terminal_velocity(RHO_P, RHO_F, MU, D, G)


@pytest.mark.parametrize("k", [1, 2], ids=["real", "coarseGraining2"])
def test_sphere_reaches_the_di_felice_terminal_velocity(foam, tmp_path, k):
    case = copy_case(os.path.join(CASES, "particleDamBreak"), str(tmp_path / "case"))
    # A box just larger than the parcel, centred at (0.01, 0.19, 0.01)
    half = 0.5 * k * D + 0.0005
    box = f"({0.01 - half} {0.19 - half} {0.01 - half}) ({0.01 + half} {0.19 + half} {0.01 + half})"
    dem_properties = DEM_PROPERTIES.replace("BOX", box).replace("K;", f"{k};")
    for name, text in (("system/blockMeshDict", BLOCK_MESH), ("constant/demProperties", dem_properties),
                       ("system/setFieldsDict", SET_FIELDS)):
        with open(os.path.join(case, name), "w") as handle:
            handle.write(text)
    control = os.path.join(case, "system", "controlDict")
    set_entry(control, "endTime", "0.3")
    set_entry(control, "adjustTimeStep", "no")
    set_entry(control, "deltaT", "0.001")
    set_entry(control, "writeInterval", "0.1")
    foam.restore0(case)
    # A closed box (the open top of particleDamBreak, on this coarse 3-D mesh,
    # lets the pool start moving by itself: max Co 0.03 after 20 steps
    # without particles, seen while writing this test)
    close_atmosphere(case)
    foam.run(case, "blockMesh")
    foam.run(case, "setFields")
    foam.run(case, "demIsoFoam")

    table = np.loadtxt(os.path.join(case, "postProcessing", "dem", "0", "demStats.dat"))
    assert np.all(table[:, 1] == 1), "one particle"
    mass = RHO_P * math.pi * (k * D)**3 / 6
    speed = np.sqrt(2 * table[:, 2] / mass)
    reference = dallavalle_terminal_velocity()
    # settled: the last 50 steps (0.05 s, > 1 relaxation time) change by < 0.1 %
    assert np.ptp(speed[-50:]) < 1e-3 * reference
    assert abs(speed[-1] - reference) <= 0.02 * reference, (speed[-1], reference)
    # The mean-velocity columns (the one sphere's velocity) agree with the
    # kinetic energy's speed (1e-9: both from the same state), pointing down;
    # the sphere touches no wall, so the walls' force on it is zero up to the
    # round-off of the momentum balance (1e-9 of its weight), first row
    # included (the first sub-step's half kick uses the force of the step
    # before; tests/cfd_dem_step.rs checks the same in rust-dem)
    velocity = table[:, 18:21]
    assert np.allclose(np.linalg.norm(velocity, axis=1), speed, rtol=1e-9, atol=0)
    assert np.all(velocity[1:, 1] < 0)
    weight = mass * G
    assert np.max(np.abs(table[:, 13:16])) < 1e-9 * weight, np.max(np.abs(table[:, 13:16]))
