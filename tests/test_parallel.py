"""Parallel runs (decomposePar, mpirun -np 2 demIsoFoam -parallel).

Without particles demIsoFoam is OpenFOAM's fluid solver with a void fraction
and decomposes like any OpenFOAM application: the reference is OpenFOAM
v1912's own interIsoFoam run on the same decomposition of its damBreak
tutorial, side by side (as tests/test_openfoam_side_by_side.py in serial).
With particles a parallel run must stop with a message that says why and
what to do instead: the particles are not decomposed yet (each processor
would hold every particle).
"""

import os
import re
import shutil
import subprocess

import numpy as np
import pytest

from conftest import CASES
from foam_case import copy_case, read_internal_field
from test_openfoam_side_by_side import _prepare as prepare_side_by_side

DECOMPOSITION = """FoamFile
{
    version     2.0;
    format      ascii;
    class       dictionary;
    object      decomposeParDict;
}

numberOfSubdomains 2;

method          simple;

coeffs
{
    n           (2 1 1);
}
"""
PROCESSORS = 2


def _mpirun(foam, case, application, expect_failure=False):
    """mpirun -np 2 <application> -parallel in case; returns (exit status, log)."""
    mpirun = shutil.which("mpirun", path=foam.env.get("PATH"))
    if mpirun is None:
        pytest.fail("mpirun not found (Debian's openfoam depends on mpi-default-bin)")
    executable = foam.solver if application == "demIsoFoam" else foam.tool(application)
    command = [mpirun, "-np", str(PROCESSORS)]
    if os.geteuid() == 0:
        command.append("--allow-run-as-root")
    command += [executable, "-parallel", "-case", str(case)]
    result = subprocess.run(command, env=foam.env, capture_output=True, text=True)
    log = result.stdout + result.stderr
    with open(os.path.join(case, f"log.{application}.parallel"), "w") as handle:
        handle.write(log)
    if not expect_failure and result.returncode != 0:
        pytest.fail(f"parallel {application} in {case} failed ({result.returncode}):\n" + log[-3000:])
    return result.returncode, log


def _cells(case, processor):
    """Cell count of a processor's mesh (the note of its polyMesh/owner)."""
    with open(os.path.join(case, f"processor{processor}", "constant", "polyMesh", "owner")) as handle:
        match = re.search(r"nCells:\s*(\d+)", handle.read(2000))
    assert match, f"processor{processor}/constant/polyMesh/owner: no nCells note"
    return int(match.group(1))


def _field(case, processor, field):
    return read_internal_field(os.path.join(case, f"processor{processor}", "0.025", field), _cells(case, processor))


def _decompose(foam, case):
    with open(os.path.join(case, "system", "decomposeParDict"), "w") as handle:
        handle.write(DECOMPOSITION)
    foam.run(case, "decomposePar", "-force")


def _prepare_dam_break(foam, source, case):
    """The serial side-by-side test's 25 fixed steps of 1 ms, decomposed in two."""
    prepare_side_by_side(foam, source, case, "fixed")
    _decompose(foam, case)


def test_parallel_dam_break_matches_interIsoFoam(foam, tutorials, tmp_path):
    source = os.path.join(tutorials, "interIsoFoam", "damBreak")
    ours, theirs = str(tmp_path / "demIsoFoam"), str(tmp_path / "interIsoFoam")
    _prepare_dam_break(foam, source, ours)
    _prepare_dam_break(foam, source, theirs)
    _, log_ours = _mpirun(foam, ours, "demIsoFoam")
    _, log_theirs = _mpirun(foam, theirs, "interIsoFoam")
    assert log_ours.count("\nTime = ") == log_theirs.count("\nTime = ") == 25
    assert "Interface capturing: isoAdvector" in log_ours
    worst = {"alpha.water": 0.0, "U": 0.0}
    cells = 0
    for processor in range(PROCESSORS):
        for field in worst:
            a, b = _field(ours, processor, field), _field(theirs, processor, field)
            assert a.shape == b.shape
            worst[field] = max(worst[field], float(np.max(np.abs(a - b))))
        cells += _cells(ours, processor)
    print(f"2 processors, 25 steps: max |alpha diff| = {worst['alpha.water']:.3e}, "
          f"max |U diff| = {worst['U']:.3e} m/s over {cells} cells")
    # the whole mesh, split in two
    with open(os.path.join(ours, "constant", "polyMesh", "owner")) as handle:
        assert cells == int(re.search(r"nCells:\s*(\d+)", handle.read(2000)).group(1))
    assert min(_cells(ours, p) for p in range(PROCESSORS)) > 0.4 * cells
    # as in serial (tests/test_openfoam_side_by_side.py): eps = 1 leaves interIsoFoam's equations
    assert worst["alpha.water"] <= 1e-6
    assert worst["U"] <= 1e-6
    # not trivial: the column has started to fall on both processors' parts
    speeds = [np.max(np.linalg.norm(_field(ours, p, "U"), axis=1)) for p in range(PROCESSORS)]
    assert max(speeds) > 0.1


def test_parallel_run_with_particles_stops_with_a_clear_message(foam, tmp_path):
    case = copy_case(os.path.join(CASES, "particleDamBreak"), str(tmp_path / "case"))
    foam.restore0(case)
    foam.run(case, "blockMesh")
    foam.run(case, "setFields")
    _decompose(foam, case)
    status, log = _mpirun(foam, case, "demIsoFoam", expect_failure=True)
    assert status != 0
    assert "constant/demProperties: entry 'particles' in a parallel run" in log
    assert "Run this case serially" in log
    assert "RAYON_NUM_THREADS" in log
    # it stops before the first step: nothing written, no particles filled
    for processor in range(PROCESSORS):
        entries = os.listdir(os.path.join(case, f"processor{processor}"))
        assert sorted(entries) == ["0", "constant"], entries
