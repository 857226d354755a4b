"""Start-up warnings about settings that cost without effect, and the cost table at the end.

Reference: the rules of docs/demProperties.md ("Warnings at start-up"): each warning appears
when its condition holds in the case and names the entry to change; it does not appear in the
committed case, where the condition does not hold. The cost table's stages and the rest add up
to the time loop's wall time.
Cases: cases/particleDamBreak (two-phase, particles), cases/porousBox (two-phase, no particles),
cases/fluidizedBed (single-phase), each for a few steps.
"""

import os
import re

from conftest import CASES
from foam_case import copy_case, replace_once, set_entry


def run(foam, tmp_path, name, end_time, edit=None, set_fields=True):
    case = copy_case(os.path.join(CASES, name), str(tmp_path / name))
    set_entry(os.path.join(case, "system", "controlDict"), "endTime", end_time)
    if edit:
        edit(case)
    foam.restore0(case)
    foam.run(case, "blockMesh")
    if set_fields:
        foam.run(case, "setFields")
    return foam.run(case, "demIsoFoam")


def warnings(log):
    return [block for block in log.split("--> FOAM Warning")[1:]]


def costs(log):
    block = log[log.index("Wall time by stage"):]
    rows = dict(re.findall(r"^    (\w+)\s+([0-9.]+)", block, re.MULTILINE)[:9])
    return {name: float(value) for name, value in rows.items()}


def test_committed_case_warns_of_nothing_and_prints_its_costs(foam, tmp_path):
    log = run(foam, tmp_path, "particleDamBreak", "0.005")
    assert warnings(log) == [], warnings(log)
    table = costs(log)
    stages = ["DEM", "mapping", "smoothing", "projection", "interface", "fluid", "output",
              "other"]
    assert set(stages + ["total"]) == set(table), table
    # Each row is rounded to 0.01 s.
    assert abs(sum(table[s] for s in stages) - table["total"]) <= 0.005 * len(stages)
    assert table["DEM"] > 0 and table["fluid"] > 0


def test_rolling_model_without_rolling_friction(foam, tmp_path):
    def edit(case):
        replace_once(os.path.join(case, "constant", "demProperties"), "voidFractionModel",
                "rollingModel epsd;\nvoidFractionModel")
    found = warnings(run(foam, tmp_path, "particleDamBreak", "0.001", edit))
    assert len(found) == 1 and "rollingModel epsd with rollingFriction 0" in found[0], found
    assert "constant/demProperties" in found[0]


def test_two_phase_without_an_interface(foam, tmp_path):
    # Without setFields the water column is not there: alpha.water is 0 everywhere.
    found = warnings(run(foam, tmp_path, "porousBox", "0.002", set_fields=False))
    assert len(found) == 1, found
    assert "alpha.water is 0 in every cell" in found[0] and "phases" in found[0], found


def test_interface_settings_in_a_single_phase_case(foam, tmp_path):
    def edit(case):
        replace_once(os.path.join(case, "system", "fvSolution"), "solvers\n{",
                'solvers\n{\n    "alpha.water.*" { interfaceMethod MULES; nAlphaCorr 2; }')
    log = run(foam, tmp_path, "fluidizedBed", "0.002", edit, set_fields=False)
    found = [w for w in warnings(log) if "alpha.water" in w]
    assert len(found) == 1 and "is not used" in found[0] and "single-phase" in found[0], found
