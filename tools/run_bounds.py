#!/usr/bin/python3
"""Was a demIsoFoam run bounded, did it stop with a reason, or did it go unbounded?

    import sys; sys.path.insert(0, "tools")
    import run_bounds
    verdict = run_bounds.classify(case, log_text, exit_status, void_fraction_min=0.3)
    verdict.outcome        # "bounded", "stopped" or "unbounded"
    verdict.reason         # the stop's cause (see stop_reason) or what went unbounded

    /usr/bin/python3 tools/run_bounds.py CASE [--log log.demIsoFoam] [--eps-min 0.3]

A run is *bounded* when it ends normally and every step and written time holds:
- voidfraction in [voidFractionMin, 1]: the columns epsMin and epsMax of
  postProcessing/dem/<start>/demStats.dat, every fluid step (1e-9 of round-off allowed);
- alpha.water in [-1e-6, 1 + 1e-6] in every written time (two-phase cases);
- no `nan` or `inf` in any written text file (fields, tables; particle files and
  restart states are binary and left out), and a finite kinetic energy every step.
A physical bound on the particles' kinetic energy depends on the scene; the caller
checks it on `dem_stats(case)["kineticEnergy"]`. For a scene fed by an inlet,
`inlet_work_function` (a function object for system/controlDict) and `inlet_energy` give
the most the inlet can have put in: its pressure work plus its kinetic-energy flux.

A run *stopped* when the log holds "FOAM FATAL ERROR" and the time directories written
before it hold no nan or inf; `stop_reason` names the cause from the message (the
entry it tells the user to change). Anything else is *unbounded*: a run that ends
normally with a bound broken, or one that dies without a FatalError, or with nan in
what it wrote.
"""

import argparse
import os
import re
import sys
from dataclasses import dataclass

import numpy as np

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(_HERE), "tests"))
import foam_case  # noqa: E402

ALPHA_TOLERANCE = 1e-6
EPS_TOLERANCE = 1e-9
FATAL = "FOAM FATAL ERROR"

# (name, pattern in the FatalError's text): the first that matches is the cause. The
# names say which setting the message tells the user to change.
STOP_REASONS = [
    ("overlap: youngsModulus", r"too soft for its speed.*Raise the Young's modulus \(youngsModulus\)"),
    ("overlap: demTimeStepFraction", r"time step too large for the collision.*lower demTimeStepFraction"),
    ("DEM: not finite", r"DEM run stopped at step \d+.*is not finite"),
    ("fluid: time step (maxCo)", r"became unstable.*Likely cause: the time step is too large"),
    ("fluid: voidFractionMin (smoothing)", r"became unstable.*void fraction reaches voidFractionMin"),
    ("fluid: not finite at start", r"became unstable.*fields this step started from were not finite"),
    ("fluid: boundary conditions / mesh", r"became unstable.*check\s+the boundary conditions"),
    ("coupling: voidfraction outside (0, 1]", r"coupling returned a voidfraction outside"),
]


@dataclass
class Verdict:
    outcome: str          # "bounded", "stopped", "unbounded"
    reason: str           # stop cause or the broken bound; "" when bounded
    message: str = ""     # the FatalError's text, when there is one


def dem_stats(case):
    """The columns of postProcessing/dem/<first>/demStats.dat by name (numpy arrays);
    an empty dict when the table has no row."""
    root = os.path.join(case, "postProcessing", "dem")
    if not os.path.isdir(root):
        return {}
    start = sorted(os.listdir(root), key=float)[0]
    path = os.path.join(root, start, "demStats.dat")
    with open(path) as handle:
        header = handle.readline().lstrip("#").split()
    table = np.loadtxt(path, ndmin=2)
    if table.size == 0:
        return {}
    return {name: table[:, i] for i, name in enumerate(header)}


def non_finite_files(case):
    """Text files of the case (logs left out) holding a `nan` or `inf` word."""
    found = []
    for directory, _, names in os.walk(case):
        for name in names:
            if name.endswith((".vtp", ".bin", ".gz")) or name.startswith("log."):
                continue
            path = os.path.join(directory, name)
            with open(path, "rb") as handle:
                text = handle.read().decode("latin-1")
            if re.search(r"\b(nan|-?inf)\b", text, re.IGNORECASE):
                found.append(path)
    return found


def alpha_range(case, field="alpha.water"):
    """(min, max) of `field` over every written time, or None when no time holds it."""
    low, high = np.inf, -np.inf
    seen = False
    for name in foam_case.time_dirs(case):
        path = os.path.join(case, name, field)
        if not os.path.isfile(path):
            continue
        # a uniform field carries its one value; the count does not matter for min/max
        values = foam_case.read_internal_field(path, 1)
        low, high, seen = min(low, values.min()), max(high, values.max()), True
    return (low, high) if seen else None


def inlet_work_function(patch, name="inletWork"):
    """A controlDict `functions` entry writing sum(p phi) over `patch` every step (W in a
    single-phase case, whose p is in Pa), for `inlet_energy`."""
    return f"""
    {name}
    {{
        type            surfaceFieldValue;
        libs            ("libfieldFunctionObjects.so");
        writeControl    timeStep;
        writeInterval   1;
        log             false;
        writeFields     false;
        regionType      patch;
        name            {patch};
        operation       weightedSum;
        weightField     phi;
        fields          (p);
    }}
"""


def inlet_energy(case, density, superficial_velocity, area, void_fraction_min, name="inletWork"):
    """(times, energy): the most the inlet has put into the domain by each step (J): the
    pressure work sum(p phi) dt of `inlet_work_function` (where it feeds the domain) plus
    the kinetic-energy flux 1/2 rho (U / eps)^2 U A dt, the interstitial speed U / eps at
    its largest, eps = voidFractionMin."""
    path = os.path.join(case, "postProcessing", name, "0", "surfaceFieldValue.dat")
    table = np.loadtxt(path, ndmin=2)
    times, power = table[:, 0], -table[:, 1]          # phi < 0 into the domain
    steps = np.diff(np.concatenate(([0.0], times)))
    pressure_work = np.cumsum(np.maximum(power, 0) * steps)
    kinetic_power = (0.5 * density * (superficial_velocity / void_fraction_min) ** 2
                     * superficial_velocity * area)
    return times, pressure_work + kinetic_power * times


def fatal_message(log_text):
    """The text from "FOAM FATAL ERROR" on, or None."""
    if FATAL not in log_text:
        return None
    return log_text[log_text.index(FATAL):]


def stop_reason(message):
    """The cause a FatalError names (a STOP_REASONS name), or "other: <first line>"."""
    flat = " ".join(message.split())
    for name, pattern in STOP_REASONS:
        if re.search(pattern, flat):
            return name
    lines = [line.strip() for line in message.splitlines()[1:] if line.strip()]
    return "other: " + (lines[0] if lines else "")


def bounds_broken(case, void_fraction_min):
    """What is out of bounds in the written results, or "" when nothing is."""
    stats = dem_stats(case)
    if stats:
        if not np.all(np.isfinite(stats["kineticEnergy"])):
            return "kinetic energy not finite"
        eps_min, eps_max = stats["epsMin"], stats["epsMax"]
        if not np.all(np.isfinite(eps_min) & np.isfinite(eps_max)):
            return "voidfraction not finite"
        if eps_min.min() < void_fraction_min - EPS_TOLERANCE:
            return f"voidfraction {eps_min.min():.6g} below voidFractionMin {void_fraction_min}"
        if eps_max.max() > 1 + EPS_TOLERANCE:
            return f"voidfraction {eps_max.max():.9g} above 1"
    alpha = alpha_range(case)
    if alpha is not None:
        if alpha[0] < -ALPHA_TOLERANCE or alpha[1] > 1 + ALPHA_TOLERANCE:
            return f"alpha.water in [{alpha[0]:.6g}, {alpha[1]:.6g}]"
    bad = non_finite_files(case)
    if bad:
        return "nan/inf in " + os.path.relpath(bad[0], case)
    return ""


def classify(case, log_text, exit_status, void_fraction_min):
    """The Verdict of a finished run (see the module's description)."""
    message = fatal_message(log_text)
    if message is not None:
        bad = non_finite_files(case)
        if bad:
            return Verdict("unbounded", "stopped, but nan/inf written in "
                           + os.path.relpath(bad[0], case), message)
        return Verdict("stopped", stop_reason(message), message)
    if exit_status != 0:
        tail = [line for line in log_text.splitlines() if line.strip()][-1:]
        return Verdict("unbounded", f"exit status {exit_status} without a FatalError: "
                       + (tail[0] if tail else ""))
    broken = bounds_broken(case, void_fraction_min)
    if broken:
        return Verdict("unbounded", broken)
    return Verdict("bounded", "")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("case")
    parser.add_argument("--log", default="log.demIsoFoam", help="the solver's log in CASE")
    parser.add_argument("--eps-min", type=float, default=0.3, help="voidFractionMin of the case")
    parser.add_argument("--exit-status", type=int, default=0)
    args = parser.parse_args()
    with open(os.path.join(args.case, args.log)) as handle:
        log_text = handle.read()
    verdict = classify(args.case, log_text, args.exit_status, args.eps_min)
    print(verdict.outcome + (f": {verdict.reason}" if verdict.reason else ""))


if __name__ == "__main__":
    main()
