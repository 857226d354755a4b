"""Fixtures of the case tests: the OpenFOAM environment, the built demIsoFoam
and OpenFOAM's own solvers, and a runner that keeps each log in its case.

Nothing is skipped: without the built solver or the OpenFOAM tools every test
fails with a message saying what to do.
"""

import os
import shutil
import subprocess
import sys

import pytest

TESTS = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(TESTS)
CASES = os.path.join(ROOT, "cases")
sys.path.insert(0, TESTS)

TUTORIALS = "/usr/share/doc/openfoam-examples/examples/multiphase"


def _openfoam_environment():
    """os.environ with OpenFOAM's variables; sources build/env.sh when the
    caller has not set OpenFOAM up."""
    if os.environ.get("WM_PROJECT_DIR"):
        return dict(os.environ)
    env_script = os.path.join(ROOT, "build", "env.sh")
    if not os.path.isfile(env_script):
        pytest.fail(
            "No OpenFOAM environment: WM_PROJECT_DIR is not set and "
            f"{env_script} does not exist. Run ./Allrun --build-only first "
            "(it writes build/env.sh), or `source build/env.sh`."
        )
    dump = subprocess.run(
        ["bash", "-c", f". '{env_script}' >/dev/null 2>&1 && env -0"],
        capture_output=True,
        check=True,
    ).stdout.decode()
    return dict(item.split("=", 1) for item in dump.split("\0") if "=" in item)


class Foam:
    """Runs OpenFOAM applications in case directories."""

    def __init__(self, env):
        self.env = env
        self.solver = self._find_solver()

    def _find_solver(self):
        candidates = []
        if self.env.get("FOAM_USER_APPBIN"):
            candidates.append(os.path.join(self.env["FOAM_USER_APPBIN"], "demIsoFoam"))
        candidates.append(os.path.join(ROOT, "build", "bin", "demIsoFoam"))
        for path in candidates:
            if os.path.isfile(path) and os.access(path, os.X_OK):
                return path
        pytest.fail(
            "demIsoFoam is not built (looked for " + ", ".join(candidates) + "). "
            "Build it with ./Allrun --build-only (or source build/env.sh && "
            "foam-solver/Allwmake)."
        )

    def tool(self, name):
        """Path of an OpenFOAM application (blockMesh, interFoam, ...)."""
        path = shutil.which(name, path=self.env.get("PATH"))
        if path is None:
            pytest.fail(f"OpenFOAM application {name} not found on PATH")
        return path

    def run(self, case, application, *args, expect_failure=False):
        """Run an application in case, log to case/log.<application>; returns
        the log text. Fails the test on an unexpected exit status: expect_failure
        True wants a non-zero one, False zero, None takes either."""
        executable = self.solver if application == "demIsoFoam" else self.tool(application)
        result = subprocess.run(
            [executable, "-case", str(case), *args],
            env=self.env,
            capture_output=True,
            text=True,
        )
        log = result.stdout + result.stderr
        with open(os.path.join(case, f"log.{application}"), "w") as handle:
            handle.write(log)
        if expect_failure is None:
            pass
        elif expect_failure:
            if result.returncode == 0:
                pytest.fail(f"{application} in {case} succeeded, expected a FatalError")
        elif result.returncode != 0:
            pytest.fail(
                f"{application} in {case} failed with exit status "
                f"{result.returncode}:\n" + log[-3000:]
            )
        return log

    def restore0(self, case):
        """Copy 0.orig to 0, as restore0Dir does."""
        zero = os.path.join(case, "0")
        if os.path.isdir(zero):
            shutil.rmtree(zero)
        shutil.copytree(os.path.join(case, "0.orig"), zero)


@pytest.fixture(scope="session")
def foam():
    return Foam(_openfoam_environment())


@pytest.fixture(scope="session")
def tutorials():
    if not os.path.isdir(TUTORIALS):
        pytest.fail(
            f"{TUTORIALS} not found: install Debian's openfoam-examples "
            "(./Allrun installs it)"
        )
    return TUTORIALS
