#!/usr/bin/env python3
"""Coarse graining on a bubbling bed: what k = 1, 2, 3 cost and what they change.

Run through bench/coarse-graining.sh (it sources build/env.sh). The bed is cases/goldschmidt
(15 x 150 x 450 mm, air at 1.875 m/s superficial, Gidaspow drag) with its 24,750 beads of
2.5 mm placed at random in the whole column (solid fraction 0.18) instead of the tutorial's
lattice, so that every k starts from the same kind of state: for coarseGraining k the fill has
24,750 / k^3 parcels of k x 2.5 mm (the same solid volume). Each run goes from t = 0 to --end
(the beads fall and the bed forms in the first 0.2 s); the figures are taken after --start:

  dp mean, dp std  the gas pressure drop over the bed, area-averaged p on the bottom minus the
                   top patch (Pa), every fluid step: its mean and standard deviation
  bubble freq      the frequency of the largest peak of dp's spectrum between 0.5 and 20 Hz
  bed height       the mean over the particle files of the height below which 95 % of the
                   solid volume lies (m)
  CPU s / sim s    the solver's CPU time (user + system of the process) per simulated second

Each figure is also given as its relative difference from k = 1, the reference. Writes
bench/results/<date>-coarse-graining.md (the table, the command, the commit, the machine) and
bench/results/<date>-coarse-graining.png (difference from k = 1 against cost).
"""

import argparse
import datetime
import os
import platform
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "tools"))
import goldschmidt  # noqa: E402
import vtp_particles  # noqa: E402
from goldschmidt import fail, mesh_case, pressure_drop, private_solver, set_entry, timed  # noqa: E402

ROOT = os.path.dirname(HERE)
BEADS = 24750
DIAMETER = 0.0025
# The fill's region: the whole column (solid fraction 0.18; parcels of 7.5 mm in the 15 mm
# depth jam at 0.22)
REGION = "(-0.0075 -0.075 0) (0.0075 0.075 0.45)"


def prepare(work, k, end):
    case = os.path.join(work, f"k{k}")
    goldschmidt.copy_case(goldschmidt.CASE, case)
    subprocess.run(["cp", "-r", os.path.join(case, "0.orig"), os.path.join(case, "0")], check=True)
    os.remove(os.path.join(case, "constant", "kinematicCloudPositions.gz"))
    path = os.path.join(case, "constant", "demProperties")
    with open(path) as handle:
        text = handle.read()
    start = text.index("particles\n{")
    end_of_fill = text.index("}\n}", start) + 3
    count = round(BEADS / k**3)
    fill = (
        f"coarseGraining {k};\n"
        "particles\n{\n    bed\n    {\n        type random;\n"
        f"        box {REGION};\n        count {count};\n        diameter {DIAMETER};\n"
        "        seed 1;\n        material glass;\n    }\n}\n"
        "particleWriteInterval 0.02;\n"
    )
    with open(path, "w") as handle:
        handle.write(text[:start] + fill + text[end_of_fill:])
    mesh_case(case)
    set_entry(case, "controlDict", "endTime", str(end))
    set_entry(case, "controlDict", "writeInterval", str(end))
    return case, count


def bubble_frequency(times, values):
    """The frequency (Hz) of the largest spectral peak of the detrended series in 0.5-20 Hz."""
    uniform = np.linspace(times[0], times[-1], len(times))
    signal = np.interp(uniform, times, values)
    signal = signal - signal.mean()
    spectrum = np.abs(np.fft.rfft(signal * np.hanning(len(signal))))
    frequency = np.fft.rfftfreq(len(signal), uniform[1] - uniform[0])
    band = (frequency >= 0.5) & (frequency <= 20.0)
    if not band.any():
        return float("nan")  # too short a window to resolve 20 Hz
    return float(frequency[band][np.argmax(spectrum[band])])


def bed_height(case, start):
    heights = []
    for time, path in vtp_particles.series_files(os.path.join(case, "particles", "particles.vtp.series")):
        if time < start:
            continue
        data = vtp_particles.read_vtp(path)
        z = data["Points"][:, 2]
        volume = data["diameter"] ** 3
        order = np.argsort(z)
        cumulative = np.cumsum(volume[order]) / volume.sum()
        heights.append(float(z[order][np.searchsorted(cumulative, 0.95)]))
    if not heights:
        fail(f"{case}: no particle files after {start} s")
    return float(np.mean(heights))


def figures(case, start, end, cpu):
    series = np.array([row for row in pressure_drop(case, 1.0) if row[0] >= start])
    times, dp = series[:, 0], series[:, 1]
    return {
        "dp mean": float(dp.mean()),
        "dp std": float(dp.std()),
        "bubble freq": bubble_frequency(times, dp),
        "bed height": bed_height(case, start),
        "CPU s / sim s": cpu / end,
    }


def commit():
    try:
        return subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--end", type=float, default=1.5, help="simulated seconds (default 1.5)")
    parser.add_argument("--start", type=float, default=0.4, help="start of the averages (default 0.4 s)")
    parser.add_argument("--k", type=int, nargs="+", default=[1, 2, 3], help="coarse-graining factors")
    parser.add_argument("--work", default=None, help="scratch directory (default: a new one under /tmp)")
    parser.add_argument("--out", default=os.path.join(HERE, "results"), help="where the table and plot go")
    args = parser.parse_args()
    if 1 not in args.k:
        fail("--k must include 1, the reference")
    work = args.work or subprocess.run(["mktemp", "-d", "/tmp/coarse-graining.XXXXXX"], capture_output=True,
                                       text=True, check=True).stdout.strip()
    os.makedirs(work, exist_ok=True)
    solver = private_solver(work)
    built_from = commit()  # the tree the copied solver was built from, before anything changes
    print(f"work: {work}; {args.end:g} s each, averages after {args.start:g} s", flush=True)
    results = {}
    for k in sorted(args.k):
        case, count = prepare(work, k, args.end)
        wall, cpu = timed([solver], case, "log.demIsoFoam")
        results[k] = figures(case, args.start, args.end, cpu)
        results[k]["parcels"] = count
        print(f"k = {k}: {count} parcels, CPU {cpu:.0f} s, wall {wall:.0f} s: "
              + ", ".join(f"{name} {value:.4g}" for name, value in results[k].items()), flush=True)

    names = ["dp mean", "dp std", "bubble freq", "bed height", "CPU s / sim s"]
    reference = results[1]
    lines = [
        "| k | parcels | " + " | ".join(names) + " | " + " | ".join(f"{n} vs k = 1" for n in names[:4])
        + " | cost vs k = 1 |",
        "|---|---:|" + "---:|" * (2 * len(names)),
    ]
    for k, row in sorted(results.items()):
        change = [f"{100 * (row[n] / reference[n] - 1):+.1f} %" for n in names[:4]]
        lines.append(f"| {k} | {row['parcels']} | " + " | ".join(f"{row[n]:.4g}" for n in names) + " | "
                     + " | ".join(change) + f" | {row['CPU s / sim s'] / reference['CPU s / sim s']:.3f} |")
    table = "\n".join(lines)
    print()
    print(table)

    date = datetime.date.today().isoformat()
    command = "bash bench/coarse-graining.sh " + " ".join(sys.argv[1:])
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, f"{date}-coarse-graining.md"), "w") as handle:
        handle.write(
            f"# Coarse graining on the Goldschmidt bubbling bed ({date})\n\n"
            f"Command: `{command}`  \nCommit: {built_from}  \nMachine: {platform.node()}, "
            f"{os.cpu_count()} cores, {platform.processor() or platform.machine()}  \n"
            f"Runs: 0 to {args.end:g} s from a random fill, averages after {args.start:g} s; one process "
            "each, one after the other. What the figures are: bench/coarse_graining.py.\n\n"
            + table + "\n"
        )
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for name, marker in zip(names[:4], "osD^"):
        ks = sorted(results)
        cost = [results[k]["CPU s / sim s"] for k in ks]
        error = [abs(results[k][name] / reference[name] - 1) * 100 for k in ks]
        ax.plot(cost, error, marker=marker, label=name)
        for k, x, y in zip(ks, cost, error):
            ax.annotate(f"k={k}", (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.set_xscale("log")
    ax.set_xlabel("CPU s per simulated s")
    ax.set_ylabel("|difference from k = 1| (%)")
    ax.set_title("Coarse graining, Goldschmidt bed: difference against cost")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, f"{date}-coarse-graining.png"), dpi=120)
    print(f"\nwritten: {args.out}/{date}-coarse-graining.md and .png")


if __name__ == "__main__":
    main()
