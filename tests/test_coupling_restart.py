"""Restart: 0 -> T in one run equals 0 -> T/2, stop, `startFrom latestTime`,
-> T, bit for bit, for the particles and the fluid.

Reference: determinism. The uninterrupted run is the reference; every file
the two runs write at T must be the same bytes: the fields (U, p_rgh, p,
alpha.water, phi, voidfraction, Ksl, Us), uniform/time, the particle restart
state <T>/dem/restart.bin (which holds the drag coefficients the fluid's
last Ksl was built from), and the particle series (VTP files and the
.series index). Case: cases/particleDamBreak (2,030 beads, 20 x 20 cells),
T = 0.02 s = 40 steps of 0.5 ms, or about 20 adjustable steps.

What a restart of the fluid must get right, and what each costs when it is
missed (figures on this case, 10 steps after a restart at 0.005 s,
writePrecision 17):
  - the phi read at the restart time is kept, not projected again by the
    initial CorrectPhi (initCorrectPhi.H): projecting it again (pcorr to
    1e-10 against p_rgh's 1e-7) changes phi by up to 3.8e-10 of 4.8e-5 m3/s,
    which grows to max |dU| = 4.8e-6 m/s, max |dp_rgh| = 1.4e-3 Pa,
    max |dalpha| = 8.6e-7. OpenFOAM's interIsoFoam projects it again (same
    figures) and is kept as the side-by-side reference below;
  - phi.oldTime() is held from the start (demIsoFoam.C), so ddtCorr never
    sees the flux projected onto d(eps)/dt by exchangeFields.H as the old
    one (with particles that costs max |dU| = 5.5e-2 m/s after 10 steps);
  - the time value continues from uniform/time (restoreTimeValue.H), not
    from the directory name (0.005 instead of the 0.00500000000000000097 the
    run reached: an ulp off in every later time value and VTP file);
  - the continuity error of the read phi is added to cumulativeContErr once.
Old-time fields need not be written: with Euler every old-time field at the
start of a step is the field at the end of the previous one, which is what
a restart reads (voidfraction.oldTime() is the mapping of the restarted
particles, the same function of the same positions). Not covered here and
not exact: CrankNicolson ddt (its ddt0 fields are not written), MULES with
alphaApplyPrevCorr yes (the previous correction flux is not written; as
interFoam), runs with turbulence models (not used by these cases).
ascii with writePrecision 17 restarts exactly (17 significant digits
identify a double); writeFormat binary does too (third variant). A case
written with fewer digits does not. The fourth variant writes the particle
series every 5 steps (particleWriteInterval) and the restart state only
with the fluid's fields, and still restarts exactly. The fifth uses
interpolation cellPoint, whose lagged velocity correction is restart state.
The sixth smooths the exchange fields (eq. 14, lambda = 3 dp): the smoothing
carries nothing from one step to the next, so it needs no restart state.
"""

import filecmp
import json
import os
import shutil

import numpy as np
import pytest

from conftest import CASES
from foam_case import copy_case, read_internal_field, replace_once, set_entry

N_CELLS = 400  # cases/particleDamBreak: 20 x 20 x 1
END = "0.02"
HALF = "0.01"
PARTICLE_INTERVAL = "0.0025"
FIELDS = ("U", "p_rgh", "p", "alpha.water", "phi", "voidfraction", "Ksl", "Us")


def _prepare(foam, case, variant, particles=True):
    control = os.path.join(case, "system", "controlDict")
    if variant == "adjustableStep":
        # the case's own controls: maxCo 0.5, maxDeltaT 1 ms, writes hit T/2
        set_entry(control, "writeControl", "adjustable")
        set_entry(control, "writeInterval", HALF)
    else:
        set_entry(control, "adjustTimeStep", "no")
        set_entry(control, "deltaT", "0.0005")
        set_entry(control, "writeControl", "timeStep")
        set_entry(control, "writeInterval", "20")
    if variant == "binary":
        set_entry(control, "writeFormat", "binary")
    if variant == "particleWriteInterval":
        # particle VTP every 5 steps, restart state only with the fluid (every 20)
        set_entry(os.path.join(case, "constant", "demProperties"), "particleWriteInterval",
                  PARTICLE_INTERVAL)
    if variant == "cellPoint":
        # the drag's lagged cellPoint correction is part of the restart state
        set_entry(os.path.join(case, "constant", "demProperties"), "interpolation", "cellPoint")
    if variant == "smoothing":
        # eq. 14 on, lambda = 3 dp of the 2 mm beads: the smoothing keeps no state between steps
        replace_once(os.path.join(case, "constant", "demProperties"), "type            none;",
                     "type            diffusion;\n    length          0.006;")
    if not particles:
        os.remove(os.path.join(case, "constant", "demProperties"))
    foam.restore0(case)
    foam.run(case, "blockMesh")
    foam.run(case, "setFields")


def _whole_and_halves(foam, tmp_path, variant, solver="demIsoFoam", particles=True):
    source = os.path.join(CASES, "particleDamBreak")
    whole = copy_case(source, str(tmp_path / "whole"))
    halves = copy_case(source, str(tmp_path / "halves"))
    for case in (whole, halves):
        _prepare(foam, case, variant, particles)

    set_entry(os.path.join(whole, "system", "controlDict"), "endTime", END)
    foam.run(whole, solver)

    control = os.path.join(halves, "system", "controlDict")
    set_entry(control, "endTime", HALF)
    foam.run(halves, solver)
    assert os.path.isdir(os.path.join(halves, HALF)), "the first half must write T/2"
    set_entry(control, "endTime", END)
    log = foam.run(halves, solver)
    return whole, halves, log


def _differing_files(a, b):
    """Relative paths of files under a and b whose bytes differ (or exist in one only)."""
    differing = []
    compared = 0
    for directory, _, names in os.walk(a):
        for name in names:
            path_a = os.path.join(directory, name)
            relative = os.path.relpath(path_a, a)
            path_b = os.path.join(b, relative)
            compared += 1
            if not os.path.isfile(path_b) or not filecmp.cmp(path_a, path_b, shallow=False):
                differing.append(relative)
    for directory, _, names in os.walk(b):
        for name in names:
            relative = os.path.relpath(os.path.join(directory, name), b)
            if not os.path.isfile(os.path.join(a, relative)):
                differing.append(relative)
    return differing, compared


@pytest.mark.parametrize("variant", ["fixedStep", "adjustableStep", "binary", "particleWriteInterval", "cellPoint",
                                     "smoothing"])
def test_restart_equals_the_uninterrupted_run(foam, tmp_path, variant):
    whole, halves, log = _whole_and_halves(foam, tmp_path, variant)
    assert "restart file" in log, "the second half must start from the particle restart"
    assert "kept as the interrupted run left it" in log

    differing, compared = _differing_files(os.path.join(whole, END), os.path.join(halves, END))
    assert compared >= len(FIELDS) + 2, f"only {compared} files written at {END}"
    assert os.listdir(os.path.join(whole, END, "dem")) == ["restart.bin"], "one restart file"
    for name in FIELDS + (os.path.join("dem", "restart.bin"), os.path.join("uniform", "time")):
        assert os.path.isfile(os.path.join(whole, END, name)), f"{END}/{name} not written"
    assert not differing, f"{END}: these files differ between 0 -> T and 0 -> T/2 -> T: {differing}"

    differing, compared = _differing_files(
        os.path.join(whole, "particles"), os.path.join(halves, "particles")
    )
    assert not differing, f"particles/: {differing} differ"
    with open(os.path.join(whole, "particles", "particles.vtp.series")) as handle:
        times = [entry["time"] for entry in json.load(handle)["files"]]
    if variant == "particleWriteInterval":
        # every multiple of the interval, independent of the fluid's writes
        expected = [k * float(PARTICLE_INTERVAL) for k in range(9)]
    else:
        expected = [0.0, float(HALF), float(END)]
    assert compared == len(expected) + 1, f"particles/: {compared} files for the times {times}"
    assert np.allclose(times, expected, rtol=0, atol=1e-12), times
    # the restart state only at the fluid's write times
    dem_dirs = sorted(os.path.relpath(d, whole) for d, _, names in os.walk(whole)
                      if "restart.bin" in names)
    assert sorted(dem_dirs, key=lambda d: float(d.split("/")[0])) == \
        ["0/dem", f"{HALF}/dem", f"{END}/dem"], dem_dirs

    if variant != "binary":
        # the comparison is not one of trivial fields: the water moves, the bed is mapped
        u = read_internal_field(os.path.join(whole, END, "U"), N_CELLS)
        eps = read_internal_field(os.path.join(whole, END, "voidfraction"), N_CELLS)
        assert np.max(np.linalg.norm(u, axis=1)) > 0.1
        assert eps.min() < 0.7
        assert np.all(np.isfinite(u))


def _max_differences(whole, halves):
    return {
        field: float(np.max(np.abs(
            read_internal_field(os.path.join(whole, END, field), N_CELLS)
            - read_internal_field(os.path.join(halves, END, field), N_CELLS)
        )))
        for field in ("U", "p_rgh", "alpha.water")
    }


def test_fluid_restart_side_by_side_with_interIsoFoam(foam, tmp_path):
    """The same comparison for the fluid alone (no demProperties), demIsoFoam
    and OpenFOAM's interIsoFoam on the same case and steps. interIsoFoam
    re-projects the phi it reads at the restart (its initCorrectPhi.H), so
    its restart differs: measured max |dU| = 4.6e-6 m/s, |dp_rgh| = 1.7e-3
    Pa, |dalpha| = 1.5e-6 at T (20 steps after the restart); demIsoFoam's
    must be zero. The interIsoFoam
    figure shows the comparison is sensitive to a one-step change of 4e-10
    in phi."""
    dem_whole, dem_halves, _ = _whole_and_halves(
        foam, tmp_path / "demIsoFoam", "fixedStep", particles=False
    )
    iso_whole, iso_halves, _ = _whole_and_halves(
        foam, tmp_path / "interIsoFoam", "fixedStep", solver="interIsoFoam", particles=False
    )
    dem = _max_differences(dem_whole, dem_halves)
    iso = _max_differences(iso_whole, iso_halves)
    print(f"restart max differences at T = {END} s: demIsoFoam {dem}, interIsoFoam {iso}")
    assert dem == {"U": 0.0, "p_rgh": 0.0, "alpha.water": 0.0}, dem
    assert iso["U"] > 1e-8 and iso["p_rgh"] > 1e-6, iso
    # both ran the same flow: the uninterrupted runs agree to 1e-6
    # (tests/test_openfoam_side_by_side.py)
    u_dem = read_internal_field(os.path.join(dem_whole, END, "U"), N_CELLS)
    u_iso = read_internal_field(os.path.join(iso_whole, END, "U"), N_CELLS)
    assert np.max(np.abs(u_dem - u_iso)) <= 1e-6


def test_restart_reports_changed_settings_and_rejects_a_damaged_state(foam, tmp_path):
    """A restart whose demProperties differ from the restart state says what
    changed and which value is used (the drag model of demProperties; the
    density the particles were created with stays the state's), and a
    restart file cut short stops the run with a message naming it.
    Reference: the restart file format (foam-solver/dem-bridge/API.md) and
    rust-dem's tests/cfd_dem_step.rs, which checks the same on the Rust side."""
    case = copy_case(os.path.join(CASES, "particleDamBreak"), str(tmp_path / "case"))
    control = os.path.join(case, "system", "controlDict")
    properties = os.path.join(case, "constant", "demProperties")
    set_entry(control, "adjustTimeStep", "no")
    set_entry(control, "deltaT", "0.0005")
    set_entry(control, "writeControl", "timeStep")
    set_entry(control, "writeInterval", "2")
    set_entry(control, "endTime", "0.001")
    foam.restore0(case)
    foam.run(case, "blockMesh")
    foam.run(case, "setFields")
    foam.run(case, "demIsoFoam")

    set_entry(control, "endTime", "0.0015")
    set_entry(properties, "dragModel", "Gidaspow")
    with open(properties) as handle:
        text = handle.read()
    with open(properties, "w") as handle:
        handle.write(text.replace("density         2500;", "density         2600;"))
    restart = os.path.join(case, "0.001", "dem", "restart.bin")
    with open(restart, "rb") as handle:
        state = handle.read()
    log = foam.run(case, "demIsoFoam")
    assert "constant/demProperties differs from the restart state:" in log
    assert "dragModel: Gidaspow (restart state: DiFelice); demProperties is used" in log
    assert "materials.glass.density: 2600 (restart state: 2500); the restart state is used" in log

    shutil.rmtree(os.path.join(case, "0.0015"), ignore_errors=True)
    with open(restart, "wb") as handle:
        handle.write(state[:-10])
    log = foam.run(case, "demIsoFoam", expect_failure=True)
    assert "FOAM FATAL" in log
    assert "0.001/dem/restart.bin" in log and "truncated" in log, log[-2000:]
