#!/usr/bin/env python3
"""damBreak benchmark: demIsoFoam (voidfraction = 1) side by side with OpenFOAM's own solvers.

Run through bench/damBreak.sh (it sources build/env.sh). In one invocation, on copies of the
installed OpenFOAM v1912 tutorials, it runs

  case iso  = interIsoFoam/damBreak (isoAdvector tutorial, 9,072 cells):
              interIsoFoam, demIsoFoam isoAdvector, interFoam, demIsoFoam MULES
  case mules = interFoam/laminar/damBreak (MULES tutorial, 2,268 cells):
              interFoam, demIsoFoam MULES

with the same settings for both solvers of a pair (demIsoFoam reads `interfaceMethod` from the
alpha.water solver dictionary; OpenFOAM's solvers ignore that entry). Each run is repeated, the
order alternating, and the fastest of each is kept. It prints the wall and CPU times (user + system
of the solver process), the time-step counts and the ratios of CPU times: the solvers are serial,
and on a shared machine the wall time measures the other load more than the solver, while the CPU
time does not (much):

  demIsoFoam / interIsoFoam   cost of the void-fraction terms with isoAdvector (target <= 1.10)
  demIsoFoam / interFoam      the same with MULES
  MULES / isoAdvector         on the same case, for demIsoFoam and for OpenFOAM's pair
"""

import argparse
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time

TUTORIALS = "/usr/share/doc/openfoam-examples/examples/multiphase"
ISO_TUTORIAL = os.path.join(TUTORIALS, "interIsoFoam/damBreak")
MULES_TUTORIAL = os.path.join(TUTORIALS, "interFoam/laminar/damBreak/damBreak")

# interFoam's damBreak alpha.water solver settings (MULES), used to run MULES on the
# isoAdvector tutorial's case.
MULES_ALPHA = """"alpha.water.*"
    {
        interfaceMethod MULES;
        nAlphaCorr      2;
        nAlphaSubCycles 1;
        cAlpha          1;

        MULESCorr       yes;
        nLimiterIter    5;

        solver          smoothSolver;
        smoother        symGaussSeidel;
        tolerance       1e-8;
        relTol          0;
    }"""

ALPHA_BLOCK = re.compile(r'"alpha\.water\.\*"\s*\{[^}]*\}')


def fail(message):
    sys.exit(f"bench/damBreak: {message}")


def run_quietly(command, cwd, log_name):
    with open(os.path.join(cwd, log_name), "w") as log:
        status = subprocess.call(command, cwd=cwd, stdout=log, stderr=subprocess.STDOUT)
    if status != 0:
        fail(f"'{' '.join(command)}' failed in {cwd}; see {log_name} there")


def set_entry(case, dictionary, entry, value):
    run_quietly(
        ["foamDictionary", "-entry", entry, "-set", str(value), f"system/{dictionary}"],
        case,
        "log.foamDictionary",
    )


def prepare(source, case, end_time, alpha_block):
    """Copy a tutorial, mesh it, set the water column, and fix the run length."""
    shutil.copytree(source, case)
    for path, _dirs, files in os.walk(case):
        os.chmod(path, 0o755)
        for name in files:
            os.chmod(os.path.join(path, name), 0o644)
    orig = os.path.join(case, "0.orig")
    if os.path.isdir(orig):
        shutil.copytree(orig, os.path.join(case, "0"))
    else:
        shutil.copy(os.path.join(case, "0", "alpha.water.orig"), os.path.join(case, "0", "alpha.water"))
    fv_solution = os.path.join(case, "system", "fvSolution")
    with open(fv_solution) as file:
        text = file.read()
    text, count = ALPHA_BLOCK.subn(alpha_block, text, count=1)
    if count != 1:
        fail(f"no \"alpha.water.*\" solver dictionary in {fv_solution}")
    with open(fv_solution, "w") as file:
        file.write(text)
    set_entry(case, "controlDict", "endTime", end_time)
    set_entry(case, "controlDict", "writeInterval", end_time)  # one write, at the end
    run_quietly(["blockMesh"], case, "log.blockMesh")
    run_quietly(["setFields"], case, "log.setFields")


def add_interface_method(alpha_block_match, method):
    return alpha_block_match.replace("{", "{\n        interfaceMethod " + method + ";", 1)


def clear_results(case):
    for name in os.listdir(case):
        path = os.path.join(case, name)
        if name != "0" and os.path.isdir(path) and re.fullmatch(r"[0-9.e+-]+", name):
            shutil.rmtree(path)


def timed_run(solver, case, label):
    clear_results(case)
    log = f"log.{label}"
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    run_quietly([solver], case, log)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    with open(os.path.join(case, log)) as file:
        steps = sum(1 for line in file if line.startswith("Time = "))
    return cpu, wall, steps


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--end-time", type=float, default=0.2,
                        help="simulated time per run in s (default 0.2; the tutorials run to 1)")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each solver (default 3)")
    parser.add_argument("--keep", action="store_true", help="keep the run directories")
    args = parser.parse_args()

    for solver in ("demIsoFoam", "interIsoFoam", "interFoam", "blockMesh", "setFields"):
        if shutil.which(solver) is None:
            fail(f"{solver} not on PATH: run ./Allrun --build-only, then bench/damBreak.sh")

    with open(os.path.join(ISO_TUTORIAL, "system", "fvSolution")) as file:
        iso_alpha = ALPHA_BLOCK.search(file.read())
    if iso_alpha is None:
        fail(f"no alpha.water.* dictionary in {ISO_TUTORIAL}/system/fvSolution")
    with open(os.path.join(MULES_TUTORIAL, "system", "fvSolution")) as file:
        mules_alpha = ALPHA_BLOCK.search(file.read())
    if mules_alpha is None:
        fail(f"no alpha.water.* dictionary in {MULES_TUTORIAL}/system/fvSolution")

    work = tempfile.mkdtemp(prefix="damBreak-bench.")
    # Run a private copy: one binary for every run, even if the tree is rebuilt meanwhile.
    solver_copy = os.path.join(work, "demIsoFoam")
    shutil.copy2(shutil.which("demIsoFoam"), solver_copy)
    executables = {"demIsoFoam": solver_copy, "interIsoFoam": "interIsoFoam", "interFoam": "interFoam"}
    cases = {
        "iso": os.path.join(work, "iso"),
        "isoMULES": os.path.join(work, "isoMULES"),
        "mules": os.path.join(work, "mules"),
    }
    prepare(ISO_TUTORIAL, cases["iso"], args.end_time, add_interface_method(iso_alpha.group(0), "isoAdvector"))
    prepare(ISO_TUTORIAL, cases["isoMULES"], args.end_time, MULES_ALPHA)
    prepare(MULES_TUTORIAL, cases["mules"], args.end_time, add_interface_method(mules_alpha.group(0), "MULES"))

    runs = [
        ("iso", "interIsoFoam"),
        ("iso", "demIsoFoam"),
        ("isoMULES", "interFoam"),
        ("isoMULES", "demIsoFoam"),
        ("mules", "interFoam"),
        ("mules", "demIsoFoam"),
    ]
    best = {}
    for repeat in range(args.repeat):
        order = runs if repeat % 2 == 0 else list(reversed(runs))
        for case, solver in order:
            cpu, wall, steps = timed_run(executables[solver], cases[case], solver)
            print(f"  run {repeat + 1}: {case:9s} {solver:13s} {steps:5d} steps "
                  f"cpu {cpu:7.2f} s  wall {wall:7.2f} s", flush=True)
            previous = best.get((case, solver))
            if previous is None:
                best[(case, solver)] = (cpu, wall, steps)
            else:
                best[(case, solver)] = (min(cpu, previous[0]), min(wall, previous[1]), steps)

    descriptions = {
        "iso": "interIsoFoam/damBreak, isoAdvector",
        "isoMULES": "interIsoFoam/damBreak mesh, MULES",
        "mules": "interFoam/laminar/damBreak, MULES",
    }
    print(f"\ndamBreak benchmark, end time {args.end_time} s, fastest of {args.repeat} runs each:")
    print(f"  {'case':38s} {'solver':13s} {'steps':>6s} {'cpu [s]':>8s} {'wall [s]':>9s}")
    for case, solver in runs:
        cpu, wall, steps = best[(case, solver)]
        print(f"  {descriptions[case]:38s} {solver:13s} {steps:6d} {cpu:8.2f} {wall:9.2f}")

    def ratio(first, second):
        return best[first][0] / best[second][0]

    print(f"\nratios (CPU time; load average now {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores):")
    print(f"  demIsoFoam / interIsoFoam, isoAdvector, eps = 1:   "
          f"{ratio(('iso', 'demIsoFoam'), ('iso', 'interIsoFoam')):.3f}  (target <= 1.10)")
    print(f"  demIsoFoam / interFoam, MULES (interFoam tutorial): "
          f"{ratio(('mules', 'demIsoFoam'), ('mules', 'interFoam')):.3f}")
    print(f"  demIsoFoam / interFoam, MULES (isoAdvector mesh):   "
          f"{ratio(('isoMULES', 'demIsoFoam'), ('isoMULES', 'interFoam')):.3f}")
    print(f"  MULES / isoAdvector, demIsoFoam, same case:         "
          f"{ratio(('isoMULES', 'demIsoFoam'), ('iso', 'demIsoFoam')):.3f}")
    print(f"  MULES / isoAdvector, interFoam / interIsoFoam:      "
          f"{ratio(('isoMULES', 'interFoam'), ('iso', 'interIsoFoam')):.3f}")

    if args.keep:
        print(f"\nrun directories kept in {work}")
    else:
        shutil.rmtree(work)


if __name__ == "__main__":
    main()
