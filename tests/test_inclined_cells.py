"""Uniform flow through cells with inclined faces stays uniform.

Reference (analytic): in a straight channel whose walls are all parallel to the
flow, a uniform velocity with slip walls is an exact steady solution of the
Navier-Stokes equations (no shear, no pressure gradient beyond hydrostatics),
and Gauss's theorem makes fvc::reconstruct exact for a uniform field on any
mesh. The channel is one sheared hex block: its side walls lean 26.6 deg off the
vertical, so every cell's face-area tensor has off-diagonal entries. demIsoFoam
must keep U = U0 to round-off. OpenFOAM v1912's field loops, compiled at -O3
with their __restrict__ pointers, gave 22 % too large a velocity on such cells
(foam-solver/demIsoFoam/Make/options) and the run diverged within a few steps.
"""

import os
import re

import numpy as np

from conftest import CASES
from foam_case import copy_case, read_internal_field, set_entry

N_CELLS = 10 * 2 * 10
SPEED = 4.39
# Along the shear of the block: 50 mm in x over 100 mm in z.
DIRECTION = np.array([0.5, 0.0, 1.0]) / np.linalg.norm([0.5, 0.0, 1.0])

BLOCK_MESH = """FoamFile { version 2.0; format ascii; class dictionary; object blockMeshDict; }
convertToMeters 0.001;
vertices ((0 0 0) (100 0 0) (100 36 0) (0 36 0) (50 0 100) (150 0 100) (150 36 100) (50 36 100));
blocks (hex (0 1 2 3 4 5 6 7) (10 2 10) simpleGrading (1 1 1));
boundary
(
    inlet { type patch; faces ((0 3 2 1)); }
    outlet { type patch; faces ((4 5 6 7)); }
    walls { type wall; faces ((0 4 7 3) (1 2 6 5) (0 1 5 4) (3 7 6 2)); }
);
"""


def field_file(name, cls, dims, internal, patches):
    body = "\n".join(f"    {patch} {{ {spec} }}" for patch, spec in patches.items())
    return (
        f"FoamFile {{ version 2.0; format ascii; class {cls}; object {name}; }}\n"
        f"dimensions {dims};\ninternalField uniform {internal};\n"
        f"boundaryField\n{{\n{body}\n}}\n"
    )


def write_case(case):
    with open(os.path.join(case, "system", "blockMeshDict"), "w") as handle:
        handle.write(BLOCK_MESH)
    u0 = "({:.17g} {:.17g} {:.17g})".format(*(SPEED * DIRECTION))
    fields = {
        "U": ("volVectorField", "[0 1 -1 0 0 0 0]", u0, {
            "inlet": f"type fixedValue; value uniform {u0};",
            "outlet": "type zeroGradient;",
            "walls": "type slip;",
        }),
        "p_rgh": ("volScalarField", "[1 -1 -2 0 0 0 0]", "0", {
            "inlet": "type fixedFluxPressure; value uniform 0;",
            "outlet": "type fixedValue; value uniform 0;",
            "walls": "type fixedFluxPressure; value uniform 0;",
        }),
        "alpha.water": ("volScalarField", "[0 0 0 0 0 0 0]", "0", {
            "inlet": "type fixedValue; value uniform 0;",
            "outlet": "type zeroGradient;",
            "walls": "type zeroGradient;",
        }),
        "voidfraction": ("volScalarField", "[0 0 0 0 0 0 0]", "1", {
            "inlet": "type zeroGradient;",
            "outlet": "type zeroGradient;",
            "walls": "type zeroGradient;",
        }),
    }
    for name, (cls, dims, internal, patches) in fields.items():
        with open(os.path.join(case, "0.orig", name), "w") as handle:
            handle.write(field_file(name, cls, dims, internal, patches))
    with open(os.path.join(case, "constant", "g"), "w") as handle:
        handle.write(
            "FoamFile { version 2.0; format ascii; class uniformDimensionedVectorField; object g; }\n"
            "dimensions [0 1 -2 0 0 0 0];\nvalue (0 0 -9.81);\n"
        )
    control = os.path.join(case, "system", "controlDict")
    set_entry(control, "deltaT", "1e-4")
    set_entry(control, "endTime", "0.002")
    set_entry(control, "writeInterval", 20)
    os.remove(os.path.join(case, "system", "setFieldsDict"))


def test_uniform_flow_along_inclined_walls_stays_uniform(foam, tmp_path):
    case = copy_case(os.path.join(CASES, "porousBox"), str(tmp_path / "shearedColumn"))
    write_case(case)
    foam.restore0(case)
    foam.run(case, "blockMesh")
    log = foam.run(case, "demIsoFoam")
    assert re.search(r"^End$", log, re.MULTILINE)
    U = read_internal_field(os.path.join(case, "0.002", "U"), N_CELLS)
    error = float(np.max(np.linalg.norm(U - SPEED * DIRECTION, axis=1))) / SPEED
    print(f"max |U - U0| / |U0| after 20 steps: {error:.3e}")
    assert error < 1e-8
