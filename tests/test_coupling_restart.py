"""Restart of the particles: 0 -> T/2, stop, `startFrom latestTime`, one more
fluid step, equals the uninterrupted run at that step, bit for bit.

Reference: determinism (issue 4). The particle restart state written in
<time>/dem (restart.bin: the complete DEM state; beta.bin: the drag
coefficients the fluid's last Ksl was built from) and the fields written
with 17 digits let the restarted run take its first step exactly as the
uninterrupted run: the DEM state (restart files compared byte by byte) and
the mapped fields voidfraction, Ksl, Us (compared exactly).

NOT covered (issue 4 asks for it, it does not hold yet): 0 -> T vs
0 -> T/2 -> T for the whole run. The fluid part does not restart exactly
even without particles, and neither does OpenFOAM's own interIsoFoam:
measured while writing this test on this case without its particles
section, max |dU| = 6.644553e-6 m/s (of 0.21 m/s) one step after a restart,
the same figure for demIsoFoam and interIsoFoam; the particles feel that
difference from the second step on.
"""

import os

import numpy as np

from conftest import CASES
from foam_case import copy_case, read_internal_field, set_entry

N_CELLS = 400  # cases/particleDamBreak: 20 x 20 x 1


def _prepare(foam, case, end_time):
    control = os.path.join(case, "system", "controlDict")
    set_entry(control, "endTime", end_time)
    # a fixed step: the step sequence must not depend on where the run stopped
    set_entry(control, "adjustTimeStep", "no")
    set_entry(control, "deltaT", "0.0005")
    set_entry(control, "writeControl", "timeStep")
    set_entry(control, "writeInterval", "1")
    foam.restore0(case)
    foam.run(case, "blockMesh")
    foam.run(case, "setFields")


def test_particle_restart_continues_bit_for_bit(foam, tmp_path):
    source = os.path.join(CASES, "particleDamBreak")
    whole = copy_case(source, str(tmp_path / "whole"))
    halves = copy_case(source, str(tmp_path / "halves"))

    _prepare(foam, whole, "0.0105")
    foam.run(whole, "demIsoFoam")

    _prepare(foam, halves, "0.01")
    foam.run(halves, "demIsoFoam")
    set_entry(os.path.join(halves, "system", "controlDict"), "endTime", "0.0105")
    log = foam.run(halves, "demIsoFoam")
    assert "restart file" in log, "the second run must start from the particle restart"

    for name in ("restart.bin", "beta.bin"):
        with open(os.path.join(whole, "0.0105", "dem", name), "rb") as a, \
                open(os.path.join(halves, "0.0105", "dem", name), "rb") as b:
            assert a.read() == b.read(), f"0.0105/dem/{name} differs"

    for field in ("voidfraction", "Ksl", "Us"):
        a = read_internal_field(os.path.join(whole, "0.0105", field), N_CELLS)
        b = read_internal_field(os.path.join(halves, "0.0105", field), N_CELLS)
        assert np.max(np.abs(a - b)) == 0.0, field
        assert np.all(np.isfinite(a))
    # the bed is mapped: the check above is not on a field of ones and zeros
    eps = read_internal_field(os.path.join(whole, "0.0105", "voidfraction"), N_CELLS)
    assert eps.min() < 0.7
