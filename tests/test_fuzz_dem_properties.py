"""Hostile demProperties: seeded mutations of cases/particleDamBreak's file
(values replaced by negative, zero, huge, tiny, NaN or non-numeric ones,
keywords misspelt, separators dropped, counts made huge) each either run or
stop with OpenFOAM's FatalError naming constant/demProperties - never a
crash (a signal), a hang (60 s), a NaN in the particle log, or a misspelt
entry taken silently (every unknown keyword is refused).

Reference: the contract of docs/demProperties.md (bad input stops with the
file, the entry and what is valid). Each run is one fluid step of 0.5 ms.
Cost: about 1 min (120 runs of about 0.4 s).
"""

import os
import random
import re
import subprocess

import pytest

from conftest import CASES
from foam_case import copy_case, set_entry

MUTATIONS = 120
REPLACEMENTS = ["-1", "0", "1e300", "1e-300", "nan", "inf", "abc", "99999999999", "(1 2 3)", "\"x\""]


def _mutate(text, rng):
    """One mutation of the demProperties text and what it did."""
    body_start = text.index("}", text.index("FoamFile")) + 1
    head, body = text[:body_start], text[body_start:]
    kind = rng.randrange(5)
    values = list(re.finditer(r"(?m)^(\s*)(\w+)(\s+)([^;{}\n]+);", body))
    if kind <= 1 and values:
        match = rng.choice(values)
        new = rng.choice(REPLACEMENTS) if kind == 0 else match.group(4) + " " + rng.choice(REPLACEMENTS)
        body = body[:match.start(4)] + new + body[match.end(4):]
        return head + body, f"{match.group(2)} -> {new}"
    if kind == 2 and values:
        match = rng.choice(values)
        key = match.group(2)
        i = rng.randrange(len(key))
        typo = key[:i] + key[i + 1:] if len(key) > 1 else key + "x"
        body = body[:match.start(2)] + typo + body[match.end(2):]
        return head + body, f"keyword {key} -> {typo}", typo
    if kind == 3:
        separators = [m.start() for m in re.finditer(r"[;{}]", body)]
        at = rng.choice(separators)
        return head + body[:at] + body[at + 1:], f"separator {body[at]!r} at {at} dropped"
    at = body.index("material    glass;")
    count = rng.choice(["1e12", "-5", "0", "2.5", "4294967297"])
    return head + body[:at] + f"count {count};\n        " + body[at:], f"count {count}"


def test_mutated_dem_properties_run_or_stop_by_name(foam, tmp_path):
    case = copy_case(os.path.join(CASES, "particleDamBreak"), str(tmp_path / "case"))
    control = os.path.join(case, "system", "controlDict")
    for key, value in (("adjustTimeStep", "no"), ("deltaT", "0.0005"), ("endTime", "0.0005"),
                       ("writeInterval", "1000")):
        set_entry(control, key, value)
    foam.restore0(case)
    foam.run(case, "blockMesh")
    foam.run(case, "setFields")
    path = os.path.join(case, "constant", "demProperties")
    with open(path) as handle:
        original = handle.read()
    rng = random.Random(20261220)
    outcomes = {"ran": 0, "stopped": 0}
    for n in range(MUTATIONS):
        mutated, what, *typo = _mutate(original, rng)
        with open(path, "w") as handle:
            handle.write(mutated)
        try:
            result = subprocess.run([foam.solver, "-case", case], env=foam.env, capture_output=True,
                                    text=True, timeout=60)
        except subprocess.TimeoutExpired:
            pytest.fail(f"mutation {n} ({what}): no answer within 60 s")
        log = result.stdout + result.stderr
        where = f"mutation {n} ({what}):\n{log[-1500:]}"
        assert result.returncode in (0, 1), f"{where}\nexit status {result.returncode} (a crash)"
        if result.returncode == 1:
            assert "FOAM FATAL" in log, where
            assert "demProperties" in log, where
            outcomes["stopped"] += 1
        else:
            assert not typo, f"{where}\nthe misspelt entry was taken silently"
            dem_lines = [line for line in log.splitlines() if line.startswith("DEM: particles")]
            assert dem_lines and not any("nan" in line.lower() for line in dem_lines), where
            outcomes["ran"] += 1
    print(outcomes)
    assert outcomes["stopped"] > MUTATIONS // 2


def test_an_entry_lost_to_a_missing_semicolon_stops_the_run(foam, tmp_path):
    """OpenFOAM's parser drops what follows a missing ';' with a warning only; here the particles
    would be lost and the case run as a fluid alone."""
    case = copy_case(os.path.join(CASES, "particleDamBreak"), str(tmp_path / "case"))
    path = os.path.join(case, "constant", "demProperties")
    with open(path) as handle:
        text = handle.read()
    assert text.count("rollingFriction 0;") == 1
    with open(path, "w") as handle:
        handle.write(text.replace("rollingFriction 0;", "rollingFriction 0"))
    foam.restore0(case)
    foam.run(case, "blockMesh")
    log = foam.run(case, "demIsoFoam", expect_failure=True)
    line = text[:text.index("\nparticles")].count("\n") + 2
    assert (f"constant/demProperties: entry 'particles' (line {line}) was not read: a ';' or a brace "
            "before it is likely missing") in log


@pytest.mark.parametrize("lines, message", [
    ("0.01 0.01 0.005 nan", "beds.txt', line 1: 'nan' is not a finite number (diameter (m))"),
    ("0.01 0.01 0.005 -0.002", "beds.txt', line 1: diameter -0.002 m is not valid: it must be > 0"),
    ("0.01 0.01 abc 0.002", "beds.txt', line 1: 'abc' is not a finite number (z (m))"),
    ("0.5 0.01 0.005 0.002", "1 particle(s) of the initial fills lie outside the mesh; the first, particle 0, "
                             "at (0.5 0.01 0.005) m"),
    ("0.01 0.01 0.005 0.002\n0.01 0.01 0.005 0.002",
     "initial overlap between particles 0 and 1 is 2.000e-3 m (1.000e0 of the smaller diameter), above the "
     "tolerance 1.000e-3; place particles further apart, or raise initialOverlapTolerance in "
     "constant/demProperties"),
], ids=["nan", "negative-diameter", "text", "outside-the-mesh", "coincident"])
def test_a_bad_particle_file_stops_by_file_and_line(foam, tmp_path, lines, message):
    """A particle file (`type file`) with a NaN, a negative diameter, text for a number, a
    particle outside the 0.2 x 0.1 m box, or two particles in one place."""
    case = copy_case(os.path.join(CASES, "particleDamBreak"), str(tmp_path / "case"))
    path = os.path.join(case, "constant", "demProperties")
    with open(path) as handle:
        text = handle.read()
    text, count = re.subn(r"bed\s*\{[^}]*\}", 'bed { type file; file "beds.txt"; material glass; }', text)
    assert count == 1
    with open(path, "w") as handle:
        handle.write(text)
    with open(os.path.join(case, "beds.txt"), "w") as handle:
        handle.write(lines + "\n")
    foam.restore0(case)
    foam.run(case, "blockMesh")
    log = foam.run(case, "demIsoFoam", expect_failure=True)
    assert "FOAM FATAL" in log and message in log, log[-2000:]
