"""An unstable run stops with a message naming the likely cause, never writes
NaN, and loses the time directories already written (stabilityCheck.H).

Case: cases/particleDamBreak with a fixed deltaT of 0.02 s, 40 times the
largest step its own adjustTimeStep allows (maxDeltaT 1 ms), every step
written. The first step ends with a flow Courant number of about 35 (the
collapsing column gains 3 m/s over 0.02 s in 1 cm cells), the second with
about 1,500: demIsoFoam must stop at 0.04 s before writing it, name the
Courant number, deltaT, the cell and the time step as the cause, and leave
0.02 as written. Without the check the third step's pressure solve runs to
its iteration limit for minutes and then overflows (OpenFOAM's SIGFPE trap).

Reference for the Courant number reported before the failing step: the
velocity written at 0.02 s, Co = deltaT (|Ux|/dx + |Uy|/dy) on the 1 cm
cells (the solver's face-flux form, 0.5 sum|phi_f|/V deltaT, is the same
with face-interpolated velocities; a factor 2 allows for that).
Cost: about 5 s.
"""

import os
import re

import numpy as np

from conftest import CASES
from foam_case import copy_case, read_internal_field, replace_once, set_entry, time_dirs

N_CELLS = 400
DX = 0.01  # cases/particleDamBreak: 0.2 m / 20 cells
DELTA_T = 0.02


def _text_files(case):
    for directory, _, names in os.walk(case):
        for name in names:
            path = os.path.join(directory, name)
            if name.endswith((".vtp", ".bin")):
                continue
            with open(path, "rb") as handle:
                data = handle.read()
            yield path, data.decode("latin-1")


def test_absurd_time_step_stops_before_writing(foam, tmp_path):
    case = copy_case(os.path.join(CASES, "particleDamBreak"), str(tmp_path / "particleDamBreak"))
    control = os.path.join(case, "system", "controlDict")
    set_entry(control, "adjustTimeStep", "no")
    set_entry(control, "deltaT", str(DELTA_T))
    set_entry(control, "writeControl", "timeStep")
    set_entry(control, "writeInterval", "1")
    set_entry(control, "endTime", "1")
    foam.restore0(case)
    foam.run(case, "blockMesh")
    foam.run(case, "setFields")
    log = foam.run(case, "demIsoFoam", expect_failure=True)

    assert "FOAM FATAL ERROR" in log, log[-2000:]
    message = log[log.index("FOAM FATAL ERROR"):]
    assert "The fluid solution became unstable at time 0.04 (step 2, deltaT 0.02 s)" in message
    assert "Likely cause: the time step is too large for the velocity and the cell size" in message
    assert "adjustTimeStep is off" in message
    assert "in cell" in message and "Courant number" in message
    assert "This time step was not written; the last time written is 0.02" in message

    # what was written before is intact and finite; the failing step is not there
    assert time_dirs(case) == ["0.02"]
    for field in ("U", "p_rgh", "alpha.water", "voidfraction"):
        values = read_internal_field(os.path.join(case, "0.02", field), N_CELLS)
        assert np.all(np.isfinite(values)), field
    assert os.path.isfile(os.path.join(case, "0.02", "dem", "restart.bin"))
    for path, text in _text_files(case):
        if os.path.basename(path).startswith("log."):
            continue
        assert not re.search(r"\b(nan|inf)\b", text, re.IGNORECASE), f"{path} holds nan/inf"

    # the Courant number before the failing step, against the written velocity
    before = float(re.search(r"Courant number max \S+ after the step, (\S+) before it", message).group(1))
    u = read_internal_field(os.path.join(case, "0.02", "U"), N_CELLS)
    reference = DELTA_T * np.max(np.abs(u[:, 0]) + np.abs(u[:, 1])) / DX
    assert 0.5 < before / reference < 2.0, (before, reference)
    assert before > 10, "the test must start the failing step far beyond Courant number 1"


def test_dem_blow_up_stops_the_same_way(foam, tmp_path):
    """The DEM side's blow-up (rust-dem's BlowUp error: an overlap above 0.1
    d) goes through the same path: a FatalError naming the time and the
    DEM's likely cause, before anything of the step is written. Beads thrown
    at the floor at 200 m/s overlap it by about 0.15 d in the first DEM
    sub-step (24 us: 200 m/s x 24 us = 4.8 mm > d)."""
    case = copy_case(os.path.join(CASES, "particleDamBreak"), str(tmp_path / "particleDamBreak"))
    control = os.path.join(case, "system", "controlDict")
    set_entry(control, "adjustTimeStep", "no")
    set_entry(control, "writeControl", "timeStep")
    set_entry(control, "writeInterval", "1")
    set_entry(control, "endTime", "0.01")
    replace_once(os.path.join(case, "constant", "demProperties"), "        material    glass;\n",
                 "        material    glass;\n        velocity    (0 -200 0);\n")
    foam.restore0(case)
    foam.run(case, "blockMesh")
    foam.run(case, "setFields")
    log = foam.run(case, "demIsoFoam", expect_failure=True)

    message = log[log.index("FOAM FATAL ERROR"):]
    assert "dem-bridge: the particle step at time 0.0005 failed" in message
    assert "DEM run stopped at step 1" in message
    assert "of the diameter, above the limit 0.1" in message
    # 200 m/s into the floor: the collision lasts a few DEM steps (the step is the cause) and
    # at 3 MPa would go deeper than the diameter (so is the stiffness): both are named
    assert "likely cause:" in message and "time step too large for the collision" in message
    assert "lower demTimeStepFraction" in message and "too soft for its speed" in message
    # nothing of the step written: no time directory, only the initial particle frame
    assert time_dirs(case) == []
    assert sorted(os.listdir(os.path.join(case, "particles"))) == ["particles.vtp.series", "particles_000000.vtp"]
    assert os.path.isfile(os.path.join(case, "0", "dem", "restart.bin"))
