"""`coupling off` with particles: granular flow in the mesh's walls and no
fluid solve.

Reference: free fall. One particle released at rest, far from every wall,
with no fluid forces moves at v = g t; velocity Verlet integrates a constant
acceleration exactly, so after 0.1 s its speed is 0.981 m/s to rounding
(1e-9 relative asserted). The fluid is not solved at all: no pressure solve
in the log and U still zero.
"""

import math
import os
import re

import numpy as np

from conftest import CASES
from foam_case import copy_case, read_internal_field, set_entry

RHO_P, D, G = 2500.0, 0.002, 9.81


def test_coupling_off_is_free_fall_without_fluid_solve(foam, tmp_path):
    case = copy_case(os.path.join(CASES, "particleDamBreak"), str(tmp_path / "case"))
    properties = os.path.join(case, "constant", "demProperties")
    with open(properties) as handle:
        text = handle.read()
    text = text.replace("coupling            twoWay;", "coupling            off;")
    text = text.replace("(0.0005 0.0005 0.0005) (0.0595 0.0295 0.0115)", "(0.099 0.149 0.005) (0.102 0.152 0.008)")
    text = text.replace("material    glass;", "material    glass;\n        count       1;")
    with open(properties, "w") as handle:
        handle.write(text)
    control = os.path.join(case, "system", "controlDict")
    set_entry(control, "endTime", "0.1")
    set_entry(control, "adjustTimeStep", "no")
    set_entry(control, "deltaT", "0.001")
    set_entry(control, "writeInterval", "0.1")
    foam.restore0(case)
    foam.run(case, "blockMesh")
    foam.run(case, "setFields")
    log = foam.run(case, "demIsoFoam")

    assert "Solving for p_rgh" not in log.split("Starting time loop", 1)[1]
    assert np.max(np.abs(read_internal_field(os.path.join(case, "0.1", "U"), 400))) == 0.0

    table = np.loadtxt(os.path.join(case, "postProcessing", "dem", "0", "demStats.dat"))
    assert table.shape[0] == 100 and np.all(table[:, 1] == 1)
    mass = RHO_P * math.pi * D**3 / 6
    speed = math.sqrt(2 * table[-1, 2] / mass)
    assert abs(speed - G * 0.1) <= 1e-9 * G * 0.1, speed
