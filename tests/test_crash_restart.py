"""A run killed with SIGKILL at any moment, writes included, restarts with
`startFrom latestTime` from its last complete write and ends exactly as the
uninterrupted run.

Reference: determinism, as tests/test_coupling_restart.py: the uninterrupted
run's last time directory (every field, uniform/time and the particle restart
state dem/restart.bin) and its particle series must be the same bytes after a
kill and a restart. A time directory the kill caught mid-write lacks
dem/restart.bin (written last, write then rename): the restart moves it aside
to <time>.incomplete with a message (skipIncompleteTime.H) and starts from the
write before, so at most one write interval is lost.

Case: cases/particleDamBreak (2,030 beads, 20 x 20 cells), 20 fixed steps of
0.5 ms, binary, written every 2 steps; 20 kills at seeded random moments of
the run (uniform over its wall time), each followed by a restart to the end.
A fixed variant makes the mid-write state by hand (the latest restart state
removed, U truncated), as a kill between the fluid's fields and the particle
state leaves it. Cost: about 1-2 min (21 runs and their restarts of about 1 s).
"""

import filecmp
import os
import random
import shutil
import signal
import subprocess
import time

import pytest

from conftest import CASES
from foam_case import copy_case, set_entry

END = "0.01"
KILLS = 20


def _prepared(foam, path):
    case = copy_case(os.path.join(CASES, "particleDamBreak"), path)
    control = os.path.join(case, "system", "controlDict")
    for key, value in (("adjustTimeStep", "no"), ("deltaT", "0.0005"), ("writeControl", "timeStep"),
                       ("writeInterval", "2"), ("writeFormat", "binary"), ("endTime", END)):
        set_entry(control, key, value)
    foam.restore0(case)
    foam.run(case, "blockMesh")
    foam.run(case, "setFields")
    return case


def _same_end(reference, case):
    """The files of the last time directory and of the particle series that differ."""
    differing = []
    for folder in (END, "particles"):
        for directory, _, names in os.walk(os.path.join(reference, folder)):
            for name in names:
                expected = os.path.join(directory, name)
                got = os.path.join(case, os.path.relpath(expected, reference))
                if not os.path.isfile(got) or not filecmp.cmp(expected, got, shallow=False):
                    differing.append(os.path.relpath(expected, reference))
    return differing


@pytest.fixture(scope="module")
def reference(foam, tmp_path_factory):
    base = tmp_path_factory.mktemp("crash")
    prepared = _prepared(foam, str(base / "prepared"))
    whole = str(base / "whole")
    shutil.copytree(prepared, whole)
    start = time.monotonic()
    foam.run(whole, "demIsoFoam")
    return prepared, whole, time.monotonic() - start


def test_killed_runs_restart_to_the_uninterrupted_end(foam, tmp_path, reference):
    prepared, whole, seconds = reference
    moments = random.Random(20261220)
    moved = 0
    for kill in range(KILLS):
        case = str(tmp_path / f"kill{kill}")
        shutil.copytree(prepared, case)
        delay = moments.uniform(0.05, 1.0) * seconds
        with open(os.path.join(case, "log.killed"), "w") as log:
            process = subprocess.Popen([foam.solver, "-case", case], env=foam.env, stdout=log,
                                       stderr=subprocess.STDOUT)
            time.sleep(delay)
            process.send_signal(signal.SIGKILL)
            process.wait()
        restart = foam.run(case, "demIsoFoam")
        moved += "its write was interrupted" in restart
        differing = _same_end(whole, case)
        assert not differing, f"kill {kill} after {delay:.2f} s: {differing[:5]}"
    print(f"{KILLS} kills, {moved} of them in a write")


def test_an_interrupted_write_is_moved_aside_and_the_run_continues(foam, tmp_path, reference):
    prepared, whole, _ = reference
    case = str(tmp_path / "halves")
    shutil.copytree(prepared, case)
    control = os.path.join(case, "system", "controlDict")
    set_entry(control, "endTime", "0.005")
    foam.run(case, "demIsoFoam")
    # the state a kill between the fluid's fields and the particle state leaves
    os.remove(os.path.join(case, "0.005", "dem", "restart.bin"))
    with open(os.path.join(case, "0.005", "U"), "r+b") as handle:
        handle.truncate(100)
    set_entry(control, "endTime", END)
    log = foam.run(case, "demIsoFoam")
    assert ("Time directory 0.005 has no particle restart state (0.005/dem/restart.bin): its write was "
            "interrupted. Moved to 0.005.incomplete; starting from 0.004") in log
    assert os.path.isfile(os.path.join(case, "0.005.incomplete", "U")), "nothing is deleted"
    assert not _same_end(whole, case)


def test_a_start_time_naming_an_interrupted_write_stops(foam, tmp_path, reference):
    prepared, _, _ = reference
    case = str(tmp_path / "startTime")
    shutil.copytree(prepared, case)
    control = os.path.join(case, "system", "controlDict")
    set_entry(control, "endTime", "0.002")
    foam.run(case, "demIsoFoam")
    os.remove(os.path.join(case, "0.002", "dem", "restart.bin"))
    set_entry(control, "startFrom", "startTime")
    set_entry(control, "startTime", "0.002")
    set_entry(control, "endTime", END)
    log = foam.run(case, "demIsoFoam", expect_failure=True)
    assert "startTime 0.002 names the time directory 0.002, which has no particle restart state" in log
    assert os.path.isdir(os.path.join(case, "0.002")), "nothing is moved or deleted"


def test_time_directories_of_a_run_without_particles_are_left_alone(foam, tmp_path, reference):
    """The fluid run first, the particles added after: its time directories never had a particle
    state and are not interrupted writes (the particles are filled at the latest time)."""
    prepared, _, _ = reference
    case = str(tmp_path / "fluidFirst")
    shutil.copytree(prepared, case)
    properties = os.path.join(case, "constant", "demProperties")
    shutil.move(properties, properties + ".later")
    control = os.path.join(case, "system", "controlDict")
    set_entry(control, "endTime", "0.002")
    foam.run(case, "demIsoFoam")
    shutil.move(properties + ".later", properties)
    set_entry(control, "endTime", "0.003")
    log = foam.run(case, "demIsoFoam")
    assert "its write was interrupted" not in log
    assert os.path.isdir(os.path.join(case, "0.002")) and not os.path.exists(os.path.join(case, "0.002.incomplete"))
    assert os.path.isfile(os.path.join(case, "0.003", "dem", "restart.bin"))
