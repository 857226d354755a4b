#!/usr/bin/env python3
"""The stable region of demIsoFoam's settings on a small fluidized column.

Run through bench/stability-map.sh (it sets up the OpenFOAM environment). The column is
cases/fluidizedBed's set-up made smaller, with larger beads: 20 mm wide, 35 mm high, 5 mm
deep (2.5 diameters), 200 glass beads of 2 mm (2500 kg/m3, E 1e7 Pa, nu 0.25, e 0.9,
friction 0.3; frictionless walls) placed at random in the whole column (solid fraction 0.24),
air (1.2 kg/m3, nu 1.5e-5 m2/s) entering at 2.5 m/s superficial through the whole bottom
(about 2.4 u_mf by Wen & Yu), Gidaspow drag, `divided` void fraction, no smoothing. Each
run goes from rest to --end: the beads fall onto the distributor while the gas takes their
weight, the violent start of any fluidized bed.

Two sweeps, each run alone and one after the other:
  1. dx/dp (0.5, 0.75, 1, 1.5, 2, 3, 5) against demTimeStepFraction (0.05 ... 0.5), at
     maxCo 0.5;
  2. maxCo (0.1, 0.25, 0.5, 1, 2, 5) against dx/dp, at demTimeStepFraction 0.2 (the runs
     both sweeps share are run once).
dx is the cell size asked for (dp = 2 mm); the mesh has round(L / dx) cells along each side L
of the column, at least one, so the cells are dx where the column's 20 x 35 x 5 mm allow it
and otherwise the nearest fit (5 mm deep: one cell of 5 mm for dx >= 4 mm); the table gives
the cells of each run.

Every run is classified by tools/run_bounds.py: bounded to the end (voidfraction in
[voidFractionMin, 1] every step, nothing non-finite written), stopped with a FatalError (and
which cause it names), or unbounded (bounds broken or nan without a message). The kinetic
energy of the particles is also held against a physical bound: what the gas can have given
them, the inlet's pressure work plus its kinetic-energy flux (at the densest voidfraction,
voidFractionMin) over the run, plus the potential energy of the bed above the floor.

Writes bench/results/<date>-stability-map.md (the command, the commit, the machine, the
table) and <date>-stability-map.png (the two maps). Results of the runs are kept in
--work/results.json, so an interrupted invocation with the same --work continues.
"""

import argparse
import datetime
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "tools"))
sys.path.insert(0, os.path.join(ROOT, "tests"))
import run_bounds  # noqa: E402
from foam_case import copy_case, set_entry  # noqa: E402

CASE = os.path.join(ROOT, "cases", "fluidizedBed")
DP = 0.002
WIDTH, HEIGHT, DEPTH = 0.020, 0.035, 0.005
RHO_P, RHO_G, E = 2500.0, 1.2, 1.0e7
U_SUPERFICIAL = 2.5
G = 9.81
EPS_MIN = 0.3
RATIOS = [0.5, 0.75, 1, 1.5, 2, 3, 5]
FRACTIONS = [0.05, 0.1, 0.2, 0.3, 0.4, 0.5]
COURANTS = [0.1, 0.25, 0.5, 1, 2, 5]
DEFAULT_FRACTION = 0.2
DEFAULT_COURANT = 0.5
COUNT = 200
FILL_TOP = HEIGHT
FILL_BOX = f"(0 0 0) ({WIDTH} {FILL_TOP} {DEPTH})"

BLOCK_MESH = """FoamFile {{ version 2.0; format ascii; class dictionary; object blockMeshDict; }}
vertices
(
    (0 0 0) ({w} 0 0) ({w} {h} 0) (0 {h} 0)
    (0 0 {d}) ({w} 0 {d}) ({w} {h} {d}) (0 {h} {d})
);
blocks ( hex (0 1 2 3 4 5 6 7) ({nx} {ny} {nz}) simpleGrading (1 1 1) );
boundary
(
    inlet        {{ type patch; faces ((0 1 5 4)); }}
    outlet       {{ type patch; faces ((3 7 6 2)); }}
    walls        {{ type wall;  faces ((0 4 7 3) (1 2 6 5)); }}
    frontAndBack {{ type wall;  faces ((0 3 2 1) (4 5 6 7)); }}
);
"""

DEM_PROPERTIES = """FoamFile {{ version 2.0; format ascii; class dictionary; object demProperties; }}
coupling            twoWay;
voidFractionModel   divided;
voidFractionMin     {eps_min};
smoothing           {smoothing}
demTimeStepFraction {fraction};
dragModel           Gidaspow;
forces              (pressureGradient viscousStress);
materials
{{
    glass      {{ density {rho_p}; youngsModulus {e}; poissonRatio 0.25; restitution 0.9;
                 friction 0.3; rollingFriction 0; }}
    smoothWall {{ density {rho_p}; youngsModulus {e}; poissonRatio 0.25; restitution 0.9;
                 friction 0; rollingFriction 0; }}
}}
wallMaterial        smoothWall;
particles
{{
    bed {{ type random; box {box}; count {count}; seed 1; diameter {dp}; material glass; }}
}}
particleWalls       (inlet outlet walls frontAndBack);
"""

def cells(ratio):
    """(nx, ny, nz) of the column for dx = ratio dp."""
    dx = ratio * DP
    return (max(1, round(WIDTH / dx)), max(1, round(HEIGHT / dx)), max(1, round(DEPTH / dx)))


def prepare(work, ratio, fraction, courant, end, smoothing):
    name = f"r{ratio:g}_chi{fraction:g}_co{courant:g}"
    case = os.path.join(work, name)
    if os.path.isdir(case):
        shutil.rmtree(case)
    copy_case(CASE, case)
    nx, ny, nz = cells(ratio)
    with open(os.path.join(case, "system", "blockMeshDict"), "w") as handle:
        handle.write(BLOCK_MESH.format(w=WIDTH, h=HEIGHT, d=DEPTH, nx=nx, ny=ny, nz=nz))
    with open(os.path.join(case, "constant", "demProperties"), "w") as handle:
        entry = f"{{ type diffusion; length {smoothing:g}; }}" if smoothing else "{ type none; }"
        handle.write(DEM_PROPERTIES.format(eps_min=EPS_MIN, fraction=fraction, rho_p=RHO_P, e=E, smoothing=entry,
                                           box=FILL_BOX, count=COUNT, dp=DP))
    control = os.path.join(case, "system", "controlDict")
    with open(control) as handle:
        text = handle.read()
    with open(control, "w") as handle:
        handle.write(text[:text.index("\nfunctions") + 1] + "functions\n{"
                     + run_bounds.inlet_work_function("inlet") + "}\n")
    for key, value in (("endTime", end), ("writeInterval", end), ("deltaT", 1e-5),
                       ("maxCo", courant), ("maxDeltaT", 0.01)):
        set_entry(control, key, str(value))
    shutil.copytree(os.path.join(case, "0.orig"), os.path.join(case, "0"))
    velocity = os.path.join(case, "0", "U")
    with open(velocity) as handle:
        text = handle.read()
    with open(velocity, "w") as handle:
        handle.write(text.replace("uniform (0 1.2 0)", f"uniform (0 {U_SUPERFICIAL} 0)"))
    with open(os.path.join(case, "log.blockMesh"), "w") as log:
        subprocess.run(["blockMesh", "-case", case], stdout=log, stderr=subprocess.STDOUT, check=True)
    return case


def energy_bound(case):
    """The largest kinetic energy the particles can have by each step (J): the bed's potential
    energy above the floor, plus what the inlet has put in (tools/run_bounds.py)."""
    potential = COUNT * RHO_P * math.pi * DP**3 / 6 * G * FILL_TOP
    times, energy = run_bounds.inlet_energy(case, RHO_G, U_SUPERFICIAL, WIDTH * DEPTH, EPS_MIN)
    return times, potential + energy


def run(case, solver, end):
    before = os.times()
    start = time.monotonic()
    with open(os.path.join(case, "log.demIsoFoam"), "w") as log:
        status = subprocess.call([solver, "-case", case], stdout=log, stderr=subprocess.STDOUT)
    wall = time.monotonic() - start
    after = os.times()
    cpu = after.children_user - before.children_user + after.children_system - before.children_system
    with open(os.path.join(case, "log.demIsoFoam")) as handle:
        log_text = handle.read()
    verdict = run_bounds.classify(case, log_text, status, EPS_MIN)
    stats = run_bounds.dem_stats(case)
    reached = float(stats["time"][-1]) if stats else 0.0
    result = {"outcome": verdict.outcome, "reason": verdict.reason, "cpu": cpu, "wall": wall,
              "reached": reached, "steps": int(len(stats.get("time", [])))}
    if verdict.outcome == "bounded":
        times, bound = energy_bound(case)
        energy = np.interp(times, stats["time"], stats["kineticEnergy"])
        result["energy_share"] = float(np.max(energy / bound))
        if result["energy_share"] > 1:
            result["outcome"], result["reason"] = "unbounded", "kinetic energy above the bound"
    if verdict.outcome == "stopped":
        first = verdict.message.split("\n")
        result["message"] = " ".join(" ".join(first[:12]).split())[:600]
    return result


def short(result):
    if result["outcome"] == "bounded":
        return "bounded"
    if result["outcome"] == "stopped":
        return f"stop at {result['reached']:.3g} s: {result['reason']}"
    return f"UNBOUNDED: {result['reason']}"


def plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"bounded": "#4daf4a", "stopped": "#ff7f00", "unbounded": "#e41a1c"}
    figure, axes = plt.subplots(1, 2, figsize=(10, 4.2), dpi=110)
    for axis, (rows, label, key) in zip(axes, ((FRACTIONS, "demTimeStepFraction", "chi"),
                                               (COURANTS, "maxCo", "co"))):
        for j, value in enumerate(rows):
            for i, ratio in enumerate(RATIOS):
                chi = value if key == "chi" else DEFAULT_FRACTION
                co = value if key == "co" else DEFAULT_COURANT
                result = results.get(f"r{ratio:g}_chi{chi:g}_co{co:g}")
                if result is None:
                    axis.text(i, j, "not run", ha="center", va="center", fontsize=6)
                    continue
                axis.add_patch(plt.Rectangle((i - 0.45, j - 0.45), 0.9, 0.9,
                                             color=colours[result["outcome"]]))
                text = {"bounded": "", "stopped": result["reason"].split(":")[-1].strip(),
                        "unbounded": "no message"}[result["outcome"]]
                axis.text(i, j, text.replace(" (", "\n("), ha="center", va="center", fontsize=5.5)
        axis.set_xticks(range(len(RATIOS)), [f"{r:g}" for r in RATIOS])
        axis.set_yticks(range(len(rows)), [f"{v:g}" for v in rows])
        axis.set_xlim(-0.5, len(RATIOS) - 0.5)
        axis.set_ylim(-0.5, len(rows) - 0.5)
        axis.set_xlabel("dx / dp")
        axis.set_ylabel(label)
        fixed = f"maxCo {DEFAULT_COURANT:g}" if key == "chi" else f"demTimeStepFraction {DEFAULT_FRACTION:g}"
        axis.set_title(f"{label} against dx/dp ({fixed})", fontsize=9)
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in colours.values()]
    figure.legend(handles, ["bounded to the end", "stopped with a FatalError (its cause)",
                            "unbounded or nan without a message"],
                  loc="lower center", ncol=3, fontsize=8, frameon=False)
    figure.tight_layout(rect=(0, 0.07, 1, 1))
    figure.savefig(path)


def git(*args):
    return subprocess.run(["git", "-C", ROOT, *args], capture_output=True, text=True).stdout.strip()


def machine():
    for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines():
        if line.startswith("Model name:"):
            return line.split(":", 1)[1].strip() + f", {os.cpu_count()} cores, {platform.machine()}"
    return platform.processor()


def write_report(results, args, path_md, path_png):
    total_cpu = sum(r["cpu"] for r in results.values())
    lines = [
        f"# Stability map of demIsoFoam's settings ({args.date})",
        "",
        "Command: `bash bench/stability-map.sh --end {:g}{}{}`  ".format(
            args.end, f" --smoothing {args.smoothing:g}" if args.smoothing else "",
            f" --only {args.only}" if args.only else ""),
        f"Commit: {git('rev-parse', '--short', 'HEAD')} (the solver: `{shutil.which('demIsoFoam')}`)  ",
        f"Machine: {machine()}, Debian 12, shared with other runs (CPU times, not wall times)  ",
        f"Runs: {len(results)}, each from rest to {args.end:g} s, one after the other; "
        f"{total_cpu:.0f} s CPU in all. The set-up and the classification: bench/stability_map.py.",
        "Smoothing: " + (f"diffusion, lambda = {args.smoothing:g} m" if args.smoothing else "none") + "  ",
        "",
        f"![the two maps]({os.path.basename(path_png)})",
        "",
        "| dx/dp | cells | demTimeStepFraction | maxCo | outcome | reached (s) | fluid steps | "
        "KE / bound | CPU s |",
        "|---:|---|---:|---:|---|---:|---:|---:|---:|",
    ]
    for key in sorted(results, key=lambda k: tuple(float(p[len(n):]) for p, n in
                                                    zip(k.split("_"), ("r", "chi", "co")))):
        r = results[key]
        ratio, chi, co = (float(p[len(n):]) for p, n in zip(key.split("_"), ("r", "chi", "co")))
        nx, ny, nz = cells(ratio)
        share = f"{r['energy_share']:.2g}" if "energy_share" in r else "-"
        lines.append(f"| {ratio:g} | {nx} x {ny} x {nz} | {chi:g} | {co:g} | {short(r)} | "
                     f"{r['reached']:.4g} | {r['steps']} | {share} | {r['cpu']:.1f} |")
    stops = {}
    for key, r in results.items():
        if r["outcome"] == "stopped":
            stops.setdefault(r["reason"], (key, r.get("message", "")))
    if stops:
        lines += ["", "One message of each cause, as the log gives it (shortened):", ""]
        for reason, (key, message) in sorted(stops.items()):
            lines += [f"- {reason} ({key}): `{message}`"]
    with open(path_md, "w") as handle:
        handle.write("\n".join(lines) + "\n")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--end", type=float, default=0.1, help="simulated seconds of each run (default 0.1)")
    parser.add_argument("--work", help="scratch directory (default a new one under /tmp); "
                        "an existing one continues where it stopped")
    parser.add_argument("--only", help="run only the cases whose name contains this (e.g. r0.5_)")
    parser.add_argument("--smoothing", type=float, default=0.0,
                        help="smoothing length lambda (m) of every run (default none); the "
                        "results are then named <date>-stability-map-smoothing.md/png")
    parser.add_argument("--date", default=datetime.date.today().isoformat())
    args = parser.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="stability-map-")
    os.makedirs(work, exist_ok=True)
    solver = shutil.which("demIsoFoam")
    if solver is None:
        sys.exit("bench/stability-map: demIsoFoam not found on PATH; run ./Allrun --build-only")
    store = os.path.join(work, "results.json")
    results = json.load(open(store)) if os.path.isfile(store) else {}
    runs = [(r, chi, DEFAULT_COURANT) for chi in FRACTIONS for r in RATIOS]
    runs += [(r, DEFAULT_FRACTION, co) for co in COURANTS for r in RATIOS if co != DEFAULT_COURANT]
    print(f"bench/stability-map: {len(runs)} runs in {work}", flush=True)
    for ratio, chi, co in runs:
        name = f"r{ratio:g}_chi{chi:g}_co{co:g}"
        if name in results or (args.only and args.only not in name):
            continue
        case = prepare(work, ratio, chi, co, args.end, args.smoothing)
        results[name] = run(case, solver, args.end)
        print(f"{name}: {short(results[name])} ({results[name]['cpu']:.1f} s CPU)", flush=True)
        with open(store, "w") as handle:
            json.dump(results, handle, indent=1)
    out = os.path.join(HERE, "results")
    name = f"{args.date}-stability-map" + ("-smoothing" if args.smoothing else "")
    path_md = os.path.join(out, name + ".md")
    path_png = os.path.join(out, name + ".png")
    plot(results, path_png)
    write_report(results, args, path_md, path_png)
    print(f"wrote {path_md} and {path_png}")


if __name__ == "__main__":
    main()
