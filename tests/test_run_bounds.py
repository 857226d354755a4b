"""tools/run_bounds.py on small hand-made cases: a bounded run, each bound broken,
a stop and its cause, a crash without a message. No solver runs.

Reference: the definitions in tools/run_bounds.py's docstring; the stop messages
are the texts demIsoFoam and rust-dem write (stabilityCheck.H,
rust-dem/src/simulation/engine.rs), shortened to the words the patterns need.
"""

import os
import sys

import numpy as np
import pytest

from conftest import ROOT

sys.path.insert(0, os.path.join(ROOT, "tools"))
import run_bounds  # noqa: E402

HEADER = ("# time particles kineticEnergy maxOverlapByD subSteps demSeconds mappingSeconds "
          "smoothingSeconds interfaceSeconds fluidSeconds momentumMismatch epsMin epsMax\n")

FIELD = """FoamFile {{ version 2.0; format ascii; class volScalarField; object {name}; }}
dimensions [0 0 0 0 0 0 0];
internalField nonuniform List<scalar> 3 ( {values} );
boundaryField {{ }}
"""


def make_case(root, eps=((0.4, 1.0), (0.35, 0.99)), alpha=(0.0, 0.5, 1.0), energy=(1e-6, 2e-6)):
    case = str(root / "case")
    os.makedirs(os.path.join(case, "postProcessing", "dem", "0"))
    with open(os.path.join(case, "postProcessing", "dem", "0", "demStats.dat"), "w") as handle:
        handle.write(HEADER)
        for step, ((low, high), ke) in enumerate(zip(eps, energy)):
            handle.write(f"{0.001 * (step + 1)} 10 {ke} 0.01 20 0 0 0 0 0 0 {low} {high}\n")
    os.makedirs(os.path.join(case, "0.002"))
    with open(os.path.join(case, "0.002", "alpha.water"), "w") as handle:
        handle.write(FIELD.format(name="alpha.water", values=" ".join(str(a) for a in alpha)))
    return case


def test_bounded_run(tmp_path):
    case = make_case(tmp_path)
    verdict = run_bounds.classify(case, "End\n", 0, 0.3)
    assert (verdict.outcome, verdict.reason) == ("bounded", "")
    stats = run_bounds.dem_stats(case)
    assert np.allclose(stats["epsMin"], [0.4, 0.35]) and np.allclose(stats["time"], [0.001, 0.002])
    assert run_bounds.alpha_range(case) == (0.0, 1.0)


@pytest.mark.parametrize("change, broken", [
    ({"eps": ((0.4, 1.0), (0.29, 1.0))}, "voidfraction 0.29 below voidFractionMin 0.3"),
    ({"eps": ((0.4, 1.0 + 1e-6), (0.4, 1.0))}, "voidfraction 1.000001 above 1"),
    ({"alpha": (0.0, 0.5, 1.00001)}, "alpha.water in [0, 1.00001]"),
    ({"alpha": (-2e-6, 0.5, 1.0)}, "alpha.water in [-2e-06, 1]"),
    ({"energy": (1e-6, float("nan"))}, "kinetic energy not finite"),
])
def test_each_bound_broken(tmp_path, change, broken):
    case = make_case(tmp_path, **change)
    verdict = run_bounds.classify(case, "End\n", 0, 0.3)
    assert verdict.outcome == "unbounded"
    assert verdict.reason.startswith(broken.split(" above")[0].split(" below")[0]), verdict.reason
    if "voidfraction" in broken:
        assert verdict.reason == broken


def test_alpha_within_the_tolerance_is_bounded(tmp_path):
    case = make_case(tmp_path, alpha=(-0.9e-6, 0.5, 1 + 0.9e-6))
    assert run_bounds.classify(case, "End\n", 0, 0.3).outcome == "bounded"


def test_nan_in_a_field(tmp_path):
    case = make_case(tmp_path)
    with open(os.path.join(case, "0.002", "U"), "w") as handle:
        handle.write(FIELD.format(name="U", values="1 nan 2"))
    verdict = run_bounds.classify(case, "End\n", 0, 0.3)
    assert verdict.outcome == "unbounded" and verdict.reason == "nan/inf in 0.002/U"
    # the same nan behind a FatalError is still unbounded: a stop must not write nan
    verdict = run_bounds.classify(case, "--> FOAM FATAL ERROR: x\n", 1, 0.3)
    assert verdict.outcome == "unbounded"


@pytest.mark.parametrize("message, reason", [
    ("DEM run stopped at step 3 (t = 1e-3 s), particle 7: overlap with particle 8 is 0.2 of the "
     "diameter, above the limit 0.1; likely cause: the contact is too soft for its speed: ... Raise "
     "the Young's modulus (youngsModulus) of the materials in contact 9.1 times, to 2.7e7 Pa",
     "overlap: youngsModulus"),
    ("DEM run stopped at step 3, particle 7: overlap ...; likely cause: time step too large for the "
     "collision: an impact at ... lower demTimeStepFraction to 0.05 or less", "overlap: demTimeStepFraction"),
    ("The fluid solution became unstable at time 0.04 (step 2, deltaT 0.02 s):\n    ...\n"
     "    Likely cause: the time step is too large for the velocity", "fluid: time step (maxCo)"),
    ("The fluid solution became unstable at time 0.04:\n    Likely cause: not the time step "
     "(Courant number 0.3): the void fraction reaches voidFractionMin 0.3", "fluid: voidFractionMin (smoothing)"),
    ("Something else went wrong\n    in the mesh\n", "other: Something else went wrong"),
], ids=["youngsModulus", "demTimeStepFraction", "maxCo", "voidFractionMin", "other"])
def test_stop_and_its_cause(tmp_path, message, reason):
    case = make_case(tmp_path)
    log = "Time = 0.001\n\n--> FOAM FATAL ERROR: (openfoam-1912)\n" + message + "\n\nFOAM exiting\n"
    verdict = run_bounds.classify(case, log, 1, 0.3)
    assert (verdict.outcome, verdict.reason) == ("stopped", reason), verdict


def test_crash_without_a_message_is_unbounded(tmp_path):
    case = make_case(tmp_path)
    verdict = run_bounds.classify(case, "Time = 0.001\nFloating point exception\n", 136, 0.3)
    assert verdict.outcome == "unbounded"
    assert verdict.reason == "exit status 136 without a FatalError: Floating point exception"


def test_inlet_energy(tmp_path):
    """sum(p phi) = -2 W into the domain over 0.01 s in steps of 1 ms: 0.02 J of pressure
    work; plus 1/2 rho (U/eps)^2 U A t = 0.5 x 1.2 x (2/0.5)^2 x 2 x 1e-4 x 0.01 J."""
    path = tmp_path / "postProcessing" / "inletWork" / "0"
    os.makedirs(path)
    times = np.arange(1, 11) * 1e-3
    np.savetxt(path / "surfaceFieldValue.dat", np.column_stack([times, -2.0 * np.ones(10)]),
               header="Time weightedSum(p)")
    t, energy = run_bounds.inlet_energy(str(tmp_path), 1.2, 2.0, 1e-4, 0.5)
    assert np.allclose(t, times)
    assert energy[-1] == pytest.approx(0.02 + 0.5 * 1.2 * 16 * 2 * 1e-4 * 0.01, rel=1e-12)
