#!/usr/bin/env python3
"""What each setting costs and what it buys: one setting at a time from a reference run, and a
few in combination, on four scenes; for every run the error of the figures that matter for the
scene and the CPU seconds per simulated second.

Run through bench/tradeoff.sh (it sources build/env.sh):

    bash bench/tradeoff.sh [--quick] [--work DIR] [scene ...]

Scenes (all by default): settlingSphere, fixedBed, goldschmidt, damBreak. Each is a table of
rows below (SCENES): a label, whether --quick runs it, and the edits that make it from the
scene's base set-up. An edit is `"demProperties/<entry>": value` or `"controlDict/<entry>":
value` (a top-level entry of constant/demProperties or system/controlDict, replaced or added;
a dictionary value is written `{ ... }`), or one of the scene-level settings:

    "dx/dp"            the cell size over the particle diameter (the scene builds its mesh)
    "lambda/dp"        smoothing { type diffusion; length lambda; } with lambda in diameters
    "youngsModulus"    the Young's modulus of every material, Pa
    "interfaceMethod"  isoAdvector or MULES (system/fvSolution, two-phase scenes)
    "coarseGraining"   the bubbling bed's k, through bench/coarse_graining.py's own fill
    "seed"             the random fill's seed (the bubbling bed: the spread of its statistics)

so adding a setting to a sweep is one line in a scene's ROWS. The figures and their references:

  settlingSphere  a lone 2 mm glass sphere settling in water (single phase, two-way coupled, a
                  20 x 100 x 20 mm column): the mean speed over the last 0.05 s of 0.25 s against
                  the Dallavalle (= Di Felice at eps = 1) terminal velocity
                  (tools/reference_correlations.py)
  fixedBed        cases/fluidizedBed's simple-cubic lattice of 3,600 beads of 1 mm at 0.4 m/s
                  (as tests/test_fluidized_bed.py): the pressure drop over 0.1 - 0.2 s against
                  Ergun's with the lattice's voidfraction and height
  goldschmidt     the Goldschmidt bubbling bed from bench/coarse_graining.py's random fill, to
                  0.6 s, averages after 0.3 s: the mean and the standard deviation of the
                  pressure drop and the bed height (coarse_graining.figures) against the k = 1
                  run of real beads, the most accurate affordable here
  damBreak        cases/sunSakaiDamBreak to t = 0.1 s: the water front x* and the remaining
                  height z* at the written times 0.06 and 0.1 s (t* = 1.19, 1.98), the larger of
                  the two errors of each, against the 40 x 20 x 60 mesh with half its DEM step,
                  the finest mesh and DEM step affordable here

CPU s / sim s is the solver log's last ExecutionTime over the simulated time; every solver runs
alone, one after the other, on one thread (RAYON_NUM_THREADS=1). A run the solver stops (an
overlap, a blow-up) is listed with the solver's reason and left off the plot. Writes
bench/results/<date>-tradeoff-<scene>.md (the command, the commit, the machine, the table) and
.png (each error against the cost, the Pareto front drawn).
"""

import argparse
import datetime
import math
import os
import re
import shutil
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CASES = os.path.join(ROOT, "cases")
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "tools"))
sys.path.insert(0, os.path.join(ROOT, "tests"))
import coarse_graining  # noqa: E402  (the bubbling bed's fill and figures)
import interface_front  # noqa: E402
import vtp_particles  # noqa: E402
from foam_case import copy_case  # noqa: E402
from pareto import pareto_front  # noqa: E402
from reference_correlations import ergun_pressure_gradient, terminal_velocity  # noqa: E402


SOLVER = ["demIsoFoam"]  # the solver's path, for the report


def fail(message):
    sys.exit(f"bench/tradeoff: {message}")


# ---------------------------------------------------------------------------------------------
# Dictionary edits


def _entry_span(text, key):
    """(start, end) of the top-level entry `key` in an OpenFOAM dictionary text, or None."""
    depth, i = 0, 0
    pattern = re.compile(rf"(?<![\w.]){re.escape(key)}(?=[\s{{])")
    while i < len(text):
        c = text[i]
        if text.startswith("//", i):
            i = text.find("\n", i) if text.find("\n", i) >= 0 else len(text)
            continue
        if text.startswith("/*", i):
            i = text.find("*/", i) + 2
            continue
        if c == "{":
            depth += 1
        elif c == "}":
            depth -= 1
        elif depth == 0 and pattern.match(text, i) and (i == 0 or text[i - 1] in "\n\t "):
            j = i + len(key)
            while text[j] in " \t\n":
                j += 1
            if text[j] == "{":
                level = 0
                for k in range(j, len(text)):
                    level += {"{": 1, "}": -1}.get(text[k], 0)
                    if level == 0:
                        return i, k + 1
            return i, text.index(";", j) + 1
        i += 1
    return None


def set_dictionary_entry(path, key, value):
    """Replaces the top-level entry `key` of the dictionary file `path` by `key value;` (or
    `key { ... }` for a dictionary value), or appends it."""
    with open(path) as handle:
        text = handle.read()
    value = str(value)
    line = f"{key} {value}" if value.startswith("{") else f"{key} {value};"
    span = _entry_span(text, key)
    text = text[:span[0]] + line + text[span[1]:] if span else text + f"\n{line}\n"
    with open(path, "w") as handle:
        handle.write(text)


def set_youngs_modulus(case, value):
    path = os.path.join(case, "constant", "demProperties")
    with open(path) as handle:
        text = handle.read()
    text, count = re.subn(r"youngsModulus\s+[^;]+;", f"youngsModulus {value:g};", text)
    if count == 0:
        fail(f"{path}: no youngsModulus entry to set")
    with open(path, "w") as handle:
        handle.write(text)


def run_quietly(command, case, log_name, env=None):
    with open(os.path.join(case, log_name), "w") as log:
        return subprocess.call(command, cwd=case, stdout=log, stderr=subprocess.STDOUT, env=env)


def must_run(command, case, log_name):
    if run_quietly(command, case, log_name) != 0:
        fail(f"'{' '.join(command)}' failed in {case}; see {log_name} there")


# ---------------------------------------------------------------------------------------------
# Scenes: each makes its case from the committed one, applies the scene-level settings, and
# measures its figures. `reference` returns the figures the errors are taken against.


class Scene:
    name = ""
    diameter = 1.0
    end_time = 1.0
    quantity = {}        # figure -> (unit, what the error is taken against)
    rows = []

    def make_case(self, work, label, settings):
        raise NotImplementedError

    def case_path(self, work, label, settings):
        return os.path.join(work, label)

    def apply_mesh(self, case, dx_over_dp):
        raise NotImplementedError

    def figures(self, case):
        raise NotImplementedError

    def reference(self, results):
        raise NotImplementedError

    def setup(self, case, settings):
        """The scene-level settings; the demProperties/controlDict edits follow."""
        if "lambda/dp" in settings:
            length = settings["lambda/dp"] * self.diameter
            value = "{ type none; }" if length == 0 else f"{{ type diffusion; length {length:.6g}; }}"
            set_dictionary_entry(os.path.join(case, "constant", "demProperties"), "smoothing", value)
        if "youngsModulus" in settings:
            set_youngs_modulus(case, settings["youngsModulus"])
        if "interfaceMethod" in settings:
            path = os.path.join(case, "system", "interfaceMethod")
            with open(path, "w") as handle:
                handle.write(f"interfaceMethod {settings['interfaceMethod']};\n")
        for key, value in settings.items():
            if "/" in key and key.split("/")[0] in ("demProperties", "controlDict"):
                folder = "constant" if key.startswith("demProperties") else "system"
                set_dictionary_entry(os.path.join(case, folder, key.split("/")[0]), key.split("/", 1)[1], value)
        self.apply_mesh(case, settings.get("dx/dp"))


def demstats(case):
    path = os.path.join(case, "postProcessing", "dem", "0", "demStats.dat")
    with open(path) as handle:
        names = handle.readline().lstrip("#").split()
    table = np.loadtxt(path, comments="#", ndmin=2)
    return {name: table[:, k] for k, name in enumerate(names)}


def block_mesh_box(size, cells, patches):
    """A blockMeshDict text of one box from the origin: size (x, y, z) m, cells (nx, ny, nz),
    patches {name: (type, [face keys among xmin xmax ymin ymax zmin zmax])}."""
    x, y, z = size
    faces = {"xmin": "(0 4 7 3)", "xmax": "(1 2 6 5)", "ymin": "(0 1 5 4)", "ymax": "(3 7 6 2)",
             "zmin": "(0 3 2 1)", "zmax": "(4 5 6 7)"}
    boundary = "\n".join(f"    {name} {{ type {kind}; faces ({' '.join(faces[f] for f in keys)}); }}"
                         for name, (kind, keys) in patches.items())
    return ("FoamFile { version 2.0; format ascii; class dictionary; object blockMeshDict; }\n"
            f"vertices ( (0 0 0) ({x} 0 0) ({x} {y} 0) (0 {y} 0) (0 0 {z}) ({x} 0 {z}) ({x} {y} {z}) (0 {y} {z}) );\n"
            f"blocks ( hex (0 1 2 3 4 5 6 7) ({cells[0]} {cells[1]} {cells[2]}) simpleGrading (1 1 1) );\n"
            f"boundary\n(\n{boundary}\n);\n")


class SettlingSphere(Scene):
    """A lone glass sphere (2 mm, 2,500 kg/m3) in still water (1,000 kg/m3, mu 1e-3 Pa s), from
    rest near the top of a 20 x 100 x 20 mm column (single phase, closed at the bottom, open at
    the top, slip side walls; the sphere never reaches a wall). Made from cases/fluidizedBed
    (a single-phase case with the same patches) with the inlet closed."""

    name = "settlingSphere"
    diameter = 0.002
    rho_p, rho_f, mu = 2500.0, 1000.0, 1e-3
    width, height = 0.02, 0.1
    end_time, window = 0.25, 0.05
    base_dx = 3.0
    quantity = {"v_t": ("m/s", "Dallavalle terminal velocity")}

    def make_case(self, work, label, settings):
        case = copy_case(os.path.join(CASES, "fluidizedBed"), os.path.join(work, label))
        shutil.copytree(os.path.join(case, "0.orig"), os.path.join(case, "0"))
        path = os.path.join(case, "0", "U")
        with open(path) as handle:
            text = handle.read()
        with open(path, "w") as handle:
            handle.write(text.replace("(0 1.2 0)", "(0 0 0)"))
        transport = os.path.join(case, "constant", "transportProperties")
        set_dictionary_entry(transport, "nu", self.mu / self.rho_f)
        set_dictionary_entry(transport, "rho", self.rho_f)
        dem = os.path.join(case, "constant", "demProperties")
        # off the column's axis (a face for an even count of cells) by 0.3 mm
        centre = (0.5 * self.width + 3e-4, self.height - 0.012, 0.5 * self.width + 3e-4)
        half = 0.5 * self.diameter + 5e-4
        box = " ".join(f"({' '.join(f'{c + s * half:.6g}' for c in centre)})" for s in (-1, 1))
        set_dictionary_entry(dem, "particles",
                             f"{{ one {{ type lattice; box {box}; diameter {self.diameter}; count 1; material glass; }} }}")
        for key, value in (("coupling", "twoWay"), ("dragModel", "DiFelice"),
                           ("particleWriteInterval", self.end_time)):
            set_dictionary_entry(dem, key, value)
        control = os.path.join(case, "system", "controlDict")
        for key, value in (("endTime", self.end_time), ("writeInterval", self.end_time),
                           ("maxDeltaT", 5e-4), ("deltaT", 5e-4)):
            set_dictionary_entry(control, key, value)
        set_dictionary_entry(control, "functions", "{ }")
        return case

    def apply_mesh(self, case, dx_over_dp):
        dx = (dx_over_dp or self.base_dx) * self.diameter
        n = max(1, round(self.width / dx))
        ny = max(1, round(self.height / dx))
        patches = {"inlet": ("patch", ["ymin"]), "outlet": ("patch", ["ymax"]),
                   "walls": ("wall", ["xmin", "xmax"]), "frontAndBack": ("wall", ["zmin", "zmax"])}
        with open(os.path.join(case, "system", "blockMeshDict"), "w") as handle:
            handle.write(block_mesh_box((self.width, self.height, self.width), (n, ny, n), patches))

    def figures(self, case):
        stats = demstats(case)
        time, speed = stats["time"], np.abs(stats["meanVelocityY"])
        last = time > time[-1] - self.window
        # the spread of the speed over the window, relative: a sphere crossing cells in two-way
        # coupling (or not yet settled) shows here
        return {"v_t": float(speed[last].mean()), "v spread": float(np.ptp(speed[last]) / speed[last].mean())}

    def reference(self, results):
        return {"v_t": terminal_velocity(self.rho_p, self.rho_f, self.mu, self.diameter)}

    rows = [
        # label, in --quick, edits from the base (dx/dp 3, divided, no smoothing, Di Felice,
        # mappingWeights, demTimeStepFraction 0.2, two-way)
        ("base: dx/dp 3, divided", True, {}),
        ("base, run again (cost spread)", False, {}),
        ("dx/dp 0.5", False, {"dx/dp": 0.5}),
        ("dx/dp 1", True, {"dx/dp": 1}),
        ("dx/dp 1.5", True, {"dx/dp": 1.5}),
        ("dx/dp 2", False, {"dx/dp": 2}),
        ("dx/dp 5", True, {"dx/dp": 5}),
        ("centre", False, {"demProperties/voidFractionModel": "centre"}),
        ("dx/dp 1.5, centre", False, {"dx/dp": 1.5, "demProperties/voidFractionModel": "centre"}),
        ("dx/dp 1.5, lambda 1 dp", False, {"dx/dp": 1.5, "lambda/dp": 1}),
        ("dx/dp 1.5, lambda 2 dp", False, {"dx/dp": 1.5, "lambda/dp": 2}),
        ("dx/dp 1.5, lambda 3 dp", True, {"dx/dp": 1.5, "lambda/dp": 3}),
        ("dx/dp 1, lambda 3 dp", False, {"dx/dp": 1, "lambda/dp": 3}),
        ("lambda 3 dp", False, {"lambda/dp": 3}),
        ("oneWay", False, {"demProperties/coupling": "oneWay"}),
        ("dx/dp 1, oneWay", False, {"dx/dp": 1, "demProperties/coupling": "oneWay"}),
        ("interpolation cell", False, {"demProperties/interpolation": "cell"}),
        ("interpolation inverseDistance", False, {"demProperties/interpolation": "inverseDistance"}),
        ("interpolation cellPoint", True, {"demProperties/interpolation": "cellPoint"}),
        ("drag Gidaspow", False, {"demProperties/dragModel": "Gidaspow"}),
        ("drag Beetstra", False, {"demProperties/dragModel": "Beetstra"}),
        ("drag SchillerNaumann", False, {"demProperties/dragModel": "SchillerNaumann"}),
        ("demTimeStepFraction 0.05", False, {"demProperties/demTimeStepFraction": 0.05}),
        ("demTimeStepFraction 0.5", False, {"demProperties/demTimeStepFraction": 0.5}),
        ("dx/dp 1.5, dragAveragingRadius 3", False, {"dx/dp": 1.5, "demProperties/dragAveragingRadius": 3}),
        ("dx/dp 1, dragAveragingRadius 3", True, {"dx/dp": 1, "demProperties/dragAveragingRadius": 3}),
        ("dx/dp 0.5, dragAveragingRadius 3", False, {"dx/dp": 0.5, "demProperties/dragAveragingRadius": 3}),
        ("dx/dp 1, oneWay, dragAveragingRadius 3", False,
         {"dx/dp": 1, "demProperties/coupling": "oneWay", "demProperties/dragAveragingRadius": 3}),
        ("dx/dp 0.5, oneWay, dragAveragingRadius 3", False,
         {"dx/dp": 0.5, "demProperties/coupling": "oneWay", "demProperties/dragAveragingRadius": 3}),
        ("dx/dp 1, lambda 3 dp, dragAveragingRadius 3", False,
         {"dx/dp": 1, "lambda/dp": 3, "demProperties/dragAveragingRadius": 3}),
    ]


class FixedBed(Scene):
    """tests/test_fluidized_bed.py's fixed bed: cases/fluidizedBed with a simple-cubic lattice
    of 30 x 3 x 40 beads of 0.999 mm resting on the distributor, air at 0.4 m/s (about
    0.5 u_mf), restitution 0.3, Gidaspow drag; the pressure drop inlet - outlet p_rgh averaged
    over 0.1 - 0.2 s against Ergun's at the lattice's voidfraction and height."""

    name = "fixedBed"
    diameter = 0.999e-3
    layers = 40
    width, depth, height = 0.03, 0.003, 0.12
    velocity, rho_f, nu = 0.4, 1.2, 1.5e-5
    end_time, start = 0.2, 0.1
    quantity = {"dp": ("Pa", "Ergun (1952)")}

    def make_case(self, work, label, settings):
        case = copy_case(os.path.join(CASES, "fluidizedBed"), os.path.join(work, label))
        shutil.copytree(os.path.join(case, "0.orig"), os.path.join(case, "0"))
        path = os.path.join(case, "0", "U")
        with open(path) as handle:
            text = handle.read()
        with open(path, "w") as handle:
            handle.write(text.replace("(0 1.2 0)", f"(0 {self.velocity} 0)"))
        dem = os.path.join(case, "constant", "demProperties")
        top = self.layers * 1.001 * self.diameter
        set_dictionary_entry(dem, "particles", f"{{ bed {{ type lattice; box (0 0 0) ({self.width} {top:.6g} "
                                               f"{self.depth}); diameter {self.diameter}; material glass; }} }}")
        with open(dem) as handle:
            text = handle.read()
        # a soft lattice compressed by its weight rings for seconds with e = 0.9
        with open(dem, "w") as handle:
            handle.write(re.sub(r"restitution\s+0\.9;", "restitution 0.3;", text))
        set_dictionary_entry(dem, "particleWriteInterval", 0.02)
        control = os.path.join(case, "system", "controlDict")
        for key, value in (("endTime", self.end_time), ("writeInterval", self.end_time)):
            set_dictionary_entry(control, key, value)
        return case

    def apply_mesh(self, case, dx_over_dp):
        if dx_over_dp is None:
            return  # the case's own mesh: 3 mm cells (3 dp), three 1 mm rows at the distributor
        # the same three 1 mm rows at the distributor (see the case's blockMeshDict), then cells
        # of dx in the plane; the 3 mm depth split into cells of about dx
        dx = dx_over_dp * self.diameter
        nx = max(1, round(self.width / dx))
        ny = max(1, round((self.height - 0.003) / dx))
        nz = max(1, round(self.depth / dx))
        path = os.path.join(case, "system", "blockMeshDict")
        with open(path) as handle:
            text = handle.read()
        text = text.replace("(10 3 1)", f"({nx} 3 {nz})").replace("(10 39 1)", f"({nx} {ny} {nz})")
        with open(path, "w") as handle:
            handle.write(text)

    def figures(self, case):
        def table(name):
            return np.loadtxt(os.path.join(case, "postProcessing", name, "0", "surfaceFieldValue.dat"), comments="#")

        inlet, outlet = table("inletPressure"), table("outletPressure")
        time, dp = inlet[:, 0], inlet[:, 1] - outlet[:, 1]
        steps = np.diff(np.concatenate([[0.0], time]))
        inside = time > self.start + 1e-12
        last = vtp_particles.series_files(os.path.join(case, "particles", "particles.vtp.series"))[-1][1]
        frame = vtp_particles.read_vtp(last)
        height = float(np.max(frame["Points"][:, 1])) + self.diameter / 2
        volume = len(frame["Points"]) * math.pi * self.diameter**3 / 6
        eps = 1 - volume / (self.width * self.depth * height)
        ergun = ergun_pressure_gradient(eps, self.velocity, self.diameter, self.rho_f * self.nu, self.rho_f) * height
        return {"dp": float(np.sum(dp[inside] * steps[inside]) / np.sum(steps[inside])), "ergun": ergun}

    def reference(self, results):
        # Ergun at each run's own lattice height (the soft lattice settles by its weight)
        return {"dp": "ergun"}

    rows = [
        # from the base: the case's mesh (3 mm = 3 dp), divided, no smoothing, Gidaspow,
        # mappingWeights, demTimeStepFraction 0.2, E 3 MPa
        ("base: dx/dp 3, divided", True, {}),
        ("base, run again (cost spread)", False, {}),
        ("dx/dp 1", False, {"dx/dp": 1}),
        ("dx/dp 1.5", True, {"dx/dp": 1.5}),
        ("dx/dp 2", False, {"dx/dp": 2}),
        ("dx/dp 5", True, {"dx/dp": 5}),
        ("centre", True, {"demProperties/voidFractionModel": "centre"}),
        ("dx/dp 1.5, centre", False, {"dx/dp": 1.5, "demProperties/voidFractionModel": "centre"}),
        ("dx/dp 1, lambda 1 dp", False, {"dx/dp": 1, "lambda/dp": 1}),
        ("dx/dp 1, lambda 2 dp", False, {"dx/dp": 1, "lambda/dp": 2}),
        ("dx/dp 1, lambda 3 dp", False, {"dx/dp": 1, "lambda/dp": 3}),
        ("lambda 3 dp", False, {"lambda/dp": 3}),
        ("interpolation cell", False, {"demProperties/interpolation": "cell"}),
        ("interpolation cellPoint", False, {"demProperties/interpolation": "cellPoint"}),
        ("drag DiFelice", False, {"demProperties/dragModel": "DiFelice"}),
        ("drag Beetstra", False, {"demProperties/dragModel": "Beetstra"}),
        ("E 1e5 Pa", False, {"youngsModulus": 1e5}),
        ("E 1e8 Pa", False, {"youngsModulus": 1e8}),
        ("demTimeStepFraction 0.05", False, {"demProperties/demTimeStepFraction": 0.05}),
        ("demTimeStepFraction 0.5", False, {"demProperties/demTimeStepFraction": 0.5}),
        ("maxCo 1, maxDeltaT 2e-3", False, {"controlDict/maxCo": 1, "controlDict/maxDeltaT": 2e-3}),
    ]


class Goldschmidt(Scene):
    """cases/goldschmidt from bench/coarse_graining.py's random fill (the same solid volume as
    24,750 beads of 2.5 mm; k^3 times fewer parcels at coarseGraining k), to 0.6 s, averages
    over 0.3 - 0.6 s: the bed has formed by 0.2 s and the window holds its first bubbles, so the
    mean pressure drop is not yet the bed weight per area (2,230 Pa). The base is k = 2; the
    k = 1 run of real beads over the same window is the reference of every figure."""

    name = "goldschmidt"
    diameter = 0.0025
    end_time, start = 0.6, 0.3
    base_k = 2
    quantity = {"dp mean": ("Pa", "k = 1"), "dp std": ("Pa", "k = 1"), "bed height": ("m", "k = 1")}

    def make_case(self, work, label, settings):
        k = settings.get("coarseGraining", self.base_k)
        case, _ = coarse_graining.prepare(os.path.join(work, label), k, self.end_time)
        return case

    def case_path(self, work, label, settings):
        return os.path.join(work, label, f"k{settings.get('coarseGraining', self.base_k)}")

    def setup(self, case, settings):
        if "seed" in settings:
            set_dictionary_entry(os.path.join(case, "constant", "demProperties"), "particles",
                                 self._fill(case).replace("seed 1;", f"seed {settings['seed']};"))
        Scene.setup(self, case, settings)

    @staticmethod
    def _fill(case):
        with open(os.path.join(case, "constant", "demProperties")) as handle:
            text = handle.read()
        span = _entry_span(text, "particles")
        return text[span[0] + len("particles"):span[1]].strip()

    def apply_mesh(self, case, dx_over_dp):
        if dx_over_dp is not None:
            fail("goldschmidt: the mesh is the tutorial's; dx/dp is swept on the other scenes")

    def figures(self, case):
        found = coarse_graining.figures(case, self.start, self.end_time, 0.0)
        return {"dp mean": found["dp mean"], "dp std": found["dp std"], "bed height": found["bed height"]}

    def reference(self, results):
        real = results.get("k = 1 (real beads)")
        if real is None or "figures" not in real:
            return {name: None for name in self.quantity}
        return {name: real["figures"][name] for name in self.quantity}

    rows = [
        # from the base: k = 2, divided, no smoothing, Gidaspow, mappingWeights,
        # demTimeStepFraction 0.2, E 1e8 Pa, maxCo 0.5
        ("k = 1 (real beads)", True, {"coarseGraining": 1}),
        ("base: k = 2", True, {}),
        ("k = 3", False, {"coarseGraining": 3}),
        ("k = 2, fill seed 2", False, {"seed": 2}),
        ("centre", False, {"demProperties/voidFractionModel": "centre"}),
        ("lambda 3 dp", False, {"lambda/dp": 3}),
        ("demTimeStepFraction 0.4", False, {"demProperties/demTimeStepFraction": 0.4}),
        ("E 1e7 Pa", False, {"youngsModulus": 1e7}),
        ("maxCo 0.25", False, {"controlDict/maxCo": 0.25}),
        ("drag DiFelice", False, {"demProperties/dragModel": "DiFelice"}),
        ("interpolation cellPoint", False, {"demProperties/interpolation": "cellPoint"}),
        ("centre, cellPoint", False, {"demProperties/voidFractionModel": "centre",
                                      "demProperties/interpolation": "cellPoint"}),
    ]


class DamBreak(Scene):
    """cases/sunSakaiDamBreak (3,883 beads of 2.7 mm) to 0.1 s; its quick mesh 20 x 10 x 30
    (dx = 3.7 dp) is the base, its 40 x 20 x 60 mesh (dx/dp 1.85) with half the DEM step the
    reference."""

    name = "damBreak"
    diameter = 0.0027
    a, length = 0.05, 0.2
    end_time = 0.1
    samples = (0.06, 0.1)  # written times (writeInterval 0.02 s)
    # dx/dp -> cells (the tank is 0.2 x 0.1 x 0.3 m)
    meshes = {5.0: (15, 7, 22), 3.7: (20, 10, 30), 2.8: (27, 13, 40), 1.85: (40, 20, 60)}
    quantity = {"x*": ("-", "40x20x60, half DEM step"), "z*": ("-", "40x20x60, half DEM step")}

    def make_case(self, work, label, settings):
        case = copy_case(os.path.join(CASES, "sunSakaiDamBreak"), os.path.join(work, label))
        shutil.copytree(os.path.join(case, "0.orig"), os.path.join(case, "0"))
        must_run(["sh", "-c", "gunzip -c constant/particlePositions.gz > constant/particlePositions"], case,
                 "log.gunzip")
        with open(os.path.join(case, "system", "runTime"), "w") as handle:
            handle.write(f"endTime {self.end_time};\n")
        return case

    def apply_mesh(self, case, dx_over_dp):
        dx_over_dp = dx_over_dp or 3.7
        if dx_over_dp not in self.meshes:
            fail(f"damBreak: dx/dp {dx_over_dp} has no mesh; one of {sorted(self.meshes)}")
        with open(os.path.join(case, "system", "meshResolution"), "w") as handle:
            handle.write("nx {};\nny {};\nnz {};\n".format(*self.meshes[dx_over_dp]))

    def prepare_mesh(self, case):
        must_run(["setFields"], case, "log.setFields")

    def figures(self, case):
        series = interface_front.case_series(case, wall=self.length)
        found = {}
        for t in self.samples:
            i = int(np.argmin(np.abs(series["time"] - t)))
            if abs(series["time"][i] - t) > 1e-6:
                fail(f"{case}: no fields written at {t} s")
            found[f"x* {t:g} s"] = float(series["front"][i] / self.a)
            found[f"z* {t:g} s"] = float(series["height"][i] / self.a)
        return found

    def reference(self, results):
        ref = results.get("reference: dx/dp 1.85, DEM step / 2")
        return ref["figures"] if ref and "figures" in ref else {}

    def errors(self, figures, reference):
        out = {}
        for name in ("x*", "z*"):
            pairs = [(figures[k], reference[k]) for k in figures if k.startswith(name) and k in reference]
            out[name] = max(abs(v / r - 1) for v, r in pairs) if pairs else None
        return out

    rows = [
        # from the base: the quick mesh (dx/dp 3.7), divided, no smoothing, Di Felice,
        # mappingWeights, demTimeStepFraction 0.0589 (a DEM step of 1e-5 s), E 5 MPa,
        # maxCo 0.5 with maxDeltaT 5e-4 s, isoAdvector
        ("reference: dx/dp 1.85, DEM step / 2", True, {"dx/dp": 1.85, "demProperties/demTimeStepFraction": 0.02945}),
        ("dx/dp 1.85", False, {"dx/dp": 1.85}),
        ("dx/dp 2.8", False, {"dx/dp": 2.8}),
        ("base: dx/dp 3.7", True, {}),
        ("base, run again (cost spread)", False, {}),
        ("dx/dp 5", True, {"dx/dp": 5.0}),
        ("centre", True, {"demProperties/voidFractionModel": "centre"}),
        ("lambda 3 dp", False, {"lambda/dp": 3}),
        ("demTimeStepFraction 0.2", True, {"demProperties/demTimeStepFraction": 0.2}),
        ("demTimeStepFraction 0.5", False, {"demProperties/demTimeStepFraction": 0.5}),
        ("E 1e5 Pa", False, {"youngsModulus": 1e5}),
        ("E 5e7 Pa", False, {"youngsModulus": 5e7}),
        ("E 6e10 Pa (glass)", False, {"youngsModulus": 6e10}),
        ("maxCo 0.1", False, {"controlDict/maxCo": 0.1}),
        ("maxCo 1, maxDeltaT 2e-3", False, {"controlDict/maxCo": 1, "controlDict/maxDeltaT": 2e-3}),
        ("MULES", True, {"interfaceMethod": "MULES"}),
        ("drag Gidaspow", False, {"demProperties/dragModel": "Gidaspow"}),
        ("drag SchillerNaumann", False, {"demProperties/dragModel": "SchillerNaumann"}),
        ("interpolation cellPoint", False, {"demProperties/interpolation": "cellPoint"}),
        ("dx/dp 2.8, MULES, demTimeStepFraction 0.2", False,
         {"dx/dp": 2.8, "interfaceMethod": "MULES", "demProperties/demTimeStepFraction": 0.2}),
        ("dx/dp 1.85, lambda 3 dp", False, {"dx/dp": 1.85, "lambda/dp": 3}),
    ]


SCENES = {scene.name: scene for scene in (SettlingSphere(), FixedBed(), Goldschmidt(), DamBreak())}


# ---------------------------------------------------------------------------------------------
# Running and reporting


def slug(label):
    return re.sub(r"[^A-Za-z0-9.]+", "_", label).strip("_")


def run_row(scene, work, solver, label, settings):
    """Runs one row; returns {"figures", "cpu", "simulated"} or {"stopped": reason, ...}. A run
    finished in `work` by an earlier invocation with the same --work is measured, not run again."""
    case = scene.case_path(work, slug(label), settings)
    log_path = os.path.join(case, "log.demIsoFoam")
    finished = os.path.isfile(log_path) and open(log_path).read().rstrip().endswith("End")
    if not finished:
        if os.path.isdir(os.path.join(work, slug(label))):
            shutil.rmtree(os.path.join(work, slug(label)))
        case = scene.make_case(work, slug(label), settings)
        scene.setup(case, settings)
        must_run(["blockMesh"], case, "log.blockMesh")
        if hasattr(scene, "prepare_mesh"):
            scene.prepare_mesh(case)
        env = dict(os.environ, RAYON_NUM_THREADS="1")
        status = run_quietly([solver], case, "log.demIsoFoam", env=env)
    else:
        status = 0
    with open(log_path) as handle:
        log = handle.read()
    executions = re.findall(r"ExecutionTime = ([0-9.eE+-]+) s", log)
    times = re.findall(r"^Time = ([0-9.eE+-]+)$", log, re.MULTILINE)
    result = {"case": case, "cpu": float(executions[-1]) if executions else float("nan"),
              "simulated": float(times[-1]) if times else 0.0, "steps": len(times)}
    if status != 0:
        reason = re.search(r"--> FOAM FATAL[^\n]*\n+([^\n]+(?:\n[^\n]+)?)", log)
        result["stopped"] = (" ".join(reason.group(1).split()) if reason else f"exit status {status}")[:160]
        return result
    result["figures"] = scene.figures(case)
    return result


def errors_of(scene, figures, reference):
    if hasattr(scene, "errors"):
        return scene.errors(figures, reference)
    out = {}
    for name in scene.quantity:
        ref = reference.get(name)
        if ref == "ergun":
            ref = figures["ergun"]
        out[name] = None if ref is None else abs(figures[name] / ref - 1)
    return out


def machine():
    try:
        text = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return "lscpu not available"
    keep = ("Architecture", "CPU(s)", "Model name", "Thread(s) per core", "Core(s) per socket",
            "L3 cache", "Hypervisor vendor")
    lines = [line.strip() for line in text.splitlines() if line.split(":")[0].strip() in keep]
    return "; ".join(" ".join(line.split()) for line in lines)


commit = coarse_graining.commit


def fmt(value, spec=".4g"):
    return "-" if value is None or (isinstance(value, float) and math.isnan(value)) else format(value, spec)


def edit_text(key, value):
    """`entry value` of one edit, as a user writes it."""
    if key.startswith(("demProperties/", "controlDict/")):
        key = key.split("/", 1)[1]
    return f"{key} {value:g}" if isinstance(value, float) else f"{key} {value}"


def report(scene, results, reference, args, built_from, out):
    date = datetime.date.today().isoformat()
    base = next((r for label, r in results.items() if label.startswith("base") and "figures" in r), None)
    base_cost = base["cpu"] / base["simulated"] if base else None
    figure_names = sorted({name for r in results.values() if "figures" in r for name in r["figures"]
                           })
    error_names = list(scene.quantity)
    header = (["setting", "edits"] + [f"{n}" for n in figure_names] + [f"{n} error" for n in error_names]
              + ["fluid steps", "CPU s", "sim s", "CPU s / sim s", "cost vs base"])
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for label, r in results.items():
        edits = ", ".join(f"`{edit_text(k, v)}`" for k, v in r["settings"].items()) or "-"
        cost = r["cpu"] / r["simulated"] if r["simulated"] else float("nan")
        if "figures" in r:
            cells = [fmt(r["figures"][n]) for n in figure_names]
            cells += [fmt(None if r["errors"][n] is None else 100 * r["errors"][n], ".1f") + (
                " %" if r["errors"][n] is not None else "") for n in error_names]
        else:
            cells = [f"stopped at {r['simulated']:g} s: {r['stopped']}"] + ["-"] * (len(figure_names) + len(error_names) - 1)
        cells += [str(r["steps"]), fmt(r["cpu"], ".1f"), fmt(r["simulated"], "g"), fmt(cost, ".1f"),
                  fmt(cost / base_cost if base_cost else None, ".2f")]
        lines.append(f"| {label} | {edits} | " + " | ".join(cells) + " |")
    table = "\n".join(lines)
    ref_text = ", ".join(f"{n}: {scene.quantity[n][1]}" for n in error_names)
    ref_values = ", ".join(f"{n} = {fmt(v)}" for n, v in reference.items() if isinstance(v, float))
    command = "bash bench/tradeoff.sh " + " ".join(sys.argv[1:])
    total = sum(r["cpu"] for r in results.values() if not math.isnan(r["cpu"]))
    doc = (scene.__doc__ or "").strip()
    with open(os.path.join(out, f"{date}-tradeoff-{scene.name}.md"), "w") as handle:
        handle.write(
            f"# Speed against accuracy: {scene.name} ({date})\n\n"
            f"Command: `{command}`  \nCommit: {built_from} (of this checkout; the solver: {SOLVER[0]}, copied "
            "at the start)  \n"
            f"Machine: {machine()}; shared with other jobs, so costs are CPU seconds  \n"
            f"Scene: {' '.join(doc.split())}  \n"
            f"Errors against: {ref_text}{' (' + ref_values + ')' if ref_values else ''}; "
            "what each figure is: bench/tradeoff.py.  \n"
            f"CPU of the whole sweep: {total:.0f} s (solver ExecutionTime, one thread each).\n\n"
            + table + "\n\n"
            f"![error against cost]({date}-tradeoff-{scene.name}.png)\n")
    plot(scene, results, error_names, os.path.join(out, f"{date}-tradeoff-{scene.name}.png"))
    print(table, flush=True)


def plot(scene, results, error_names, path):
    """One panel per error: every finished run a numbered point (the key on the right names its
    setting), the base and the reference in red, the Pareto front as a staircase."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    numbers = {label: n + 1 for n, label in enumerate(results)}
    panels = len(error_names)
    fig = plt.figure(figsize=(4.6 * panels + 3.4, 4.6))
    grid = fig.add_gridspec(1, panels + 1, width_ratios=[1] * panels + [0.75])
    for column, name in enumerate(error_names):
        ax = fig.add_subplot(grid[0, column])
        finished = [(label, r) for label, r in results.items()
                    if "figures" in r and r["errors"].get(name) is not None]
        # the reference run itself (error 0) as a line at its cost
        for label, r in finished:
            if r["errors"][name] == 0:
                ax.axvline(r["cpu"] / r["simulated"], color="tab:red", ls="--", lw=1,
                           label=f"{numbers[label]}: the reference's cost")
        points = [(r["cpu"] / r["simulated"], 100 * r["errors"][name], label) for label, r in finished
                  if r["errors"][name] > 0]
        if not points:
            ax.text(0.5, 0.5, f"no reference for {name}", ha="center", transform=ax.transAxes)
            continue
        front = pareto_front(points)
        # the staircase runs on to the dearest run: nothing right of a front point beats it
        right = max(p[0] for p in points)
        ax.step([p[0] for p in front] + [right], [p[1] for p in front] + [front[-1][1]], where="post",
                color="0.3", lw=1, zorder=1)
        ax.plot([p[0] for p in front], [p[1] for p in front], "o", ms=9, mfc="none", mec="k", mew=0.8,
                label="Pareto front", zorder=3)
        for cost, error, label in points:
            special = label.startswith(("base", "reference"))
            ax.plot(cost, error, "o", ms=4, color="tab:red" if special else "tab:blue", zorder=2)
            ax.annotate(str(numbers[label]), (cost, error), textcoords="offset points", xytext=(3, 2),
                        fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("CPU s per simulated s")
        ax.set_ylabel(f"|error| of {name} (%)")
        ax.set_title(f"{name} against {scene.quantity[name][1]}", fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    key = fig.add_subplot(grid[0, panels])
    key.axis("off")
    lines = [f"{numbers[label]:>2}  {label}" + ("" if "figures" in r else "  (stopped)")
             for label, r in results.items()]
    key.text(0, 1, "\n".join(lines), va="top", ha="left", fontsize=6.5, family="monospace",
             transform=key.transAxes)
    fig.suptitle(f"{scene.name}: error against cost, one setting at a time from the base (red)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("scenes", nargs="*", default=list(SCENES), help="scenes (default: all)")
    parser.add_argument("--quick", action="store_true", help="the rows marked quick only")
    parser.add_argument("--work", default=None, help="scratch directory (default: a new one under /tmp)")
    parser.add_argument("--out", default=os.path.join(HERE, "results"), help="where the tables and plots go")
    args = parser.parse_args()
    unknown = [s for s in args.scenes if s not in SCENES]
    if unknown:
        fail(f"unknown scene {', '.join(unknown)}; valid: {', '.join(SCENES)}")
    work = args.work or subprocess.run(["mktemp", "-d", "/tmp/tradeoff.XXXXXX"], capture_output=True,
                                       text=True, check=True).stdout.strip()
    os.makedirs(work, exist_ok=True)
    os.makedirs(args.out, exist_ok=True)
    source = shutil.which("demIsoFoam")
    if source is None:
        fail("demIsoFoam not found on PATH; run ./Allrun --build-only")
    SOLVER[0] = source
    solver = os.path.join(work, "demIsoFoam")
    shutil.copy2(source, solver)  # a rebuild of the tree meanwhile does not change the binary
    built_from = commit()
    print(f"work: {work}", flush=True)
    for name in args.scenes:
        scene = SCENES[name]
        scene_work = os.path.join(work, name)
        os.makedirs(scene_work, exist_ok=True)
        results = {}
        for label, quick, settings in scene.rows:
            if args.quick and not quick:
                continue
            result = run_row(scene, scene_work, solver, label, settings)
            result["settings"] = settings
            results[label] = result
            print(f"{name}: {label}: CPU {result['cpu']:.1f} s for {result['simulated']:g} s: "
                  + (str(result.get("figures")) if "figures" in result else "stopped: " + result["stopped"]),
                  flush=True)
        reference = scene.reference(results)
        for r in results.values():
            if "figures" in r:
                r["errors"] = errors_of(scene, r["figures"], reference)
        report(scene, results, reference, args, built_from, args.out)


if __name__ == "__main__":
    main()
