"""A gas-fluidized bed (cases/fluidizedBed): below minimum fluidization the
fixed-bed pressure drop follows Ergun within 10 %; above it the time-averaged
pressure drop equals the buoyant bed weight per area within 3 %.

The case: 2,250 glass beads of 1 mm (2,500 kg/m3) in a column 30 mm wide,
3 mm deep and 120 mm high (10 x 42 x 1 cells: 3 mm = 3 d_p, except three
rows of 1 mm at the distributor, see the case's blockMeshDict), air (1.2
kg/m3, nu 1.5e-5 m2/s) entering through the bottom at a prescribed
superficial velocity (interstitialInletVelocity: U_b = U_inlet / eps_b with
eps zeroGradient, so the inlet flux is U_inlet . S), p_rgh = 0 at the top. Single-phase: a gas-solid scene needs no
VoF phase (transportProperties without `phases`). Particle walls everywhere,
frictionless (wallMaterial smoothWall), so the side walls carry none of the
bed's weight; the gas slips along the side walls, so no gas-wall shear enters
the pressure drop either.

The pressure drop is the inlet minus the outlet area average of p_rgh, from
the case's surfaceFieldValue function objects (postProcessing/inletPressure,
outletPressure). In this single-phase case p and p_rgh are in Pa (rho is
read from transportProperties) and p_rgh = p - rho_f g.h, so the difference
of p_rgh is the difference of p minus the gas's hydrostatic rho_f g H: the
part of the pressure drop that carries the bed.

Drag model: Gidaspow (Ergun below eps = 0.8, Wen-Yu above). With it the
fixed-bed test (a) is NOT an independent check of the drag correlation (the
solver evaluates Ergun's formula per particle); it checks everything around
it: the volume mapping (the cell voidfraction the drag and the continuity
use), model A's split of the fluid force into -V_p grad p and beta (u - v),
the interstitial/superficial bookkeeping of U, phi and the inlet, and that
the pressure the fluid solves for is the one that balances the drag. The
reference is Ergun's equation (Ergun 1952, Chem. Eng. Prog. 48, 89)
evaluated here, independently, with the bed's mean voidfraction and height
and the superficial velocity:
    dp/L = 150 mu (1-eps)^2 U / (eps^3 d^2) + 1.75 rho (1-eps) U^2 / (eps^3 d).
Test (b) is independent of the drag model: a fluidized bed's weight is
carried by the gas, so the time-averaged pressure drop is the buoyant weight
N m_p g (1 - rho_f/rho_p) / A (Kunii & Levenspiel, Fluidization Engineering,
2nd ed., ch. 3), up to what the distributor and walls carry and the change
of the bed's momentum over the averaging window.

Figures (demIsoFoam CPU seconds), with pEqn.H's boundary gradient next to
particle cells (the adjacent cell's n.grad(p_rgh)) and the interstitial
inlet with eps zeroGradient:
  (a) dp 164.7 Pa, Ergun 176.0 Pa: 0.936 (12 s); eps U in the first cell
      row 0.4001 m/s of 0.4;
  (b) over 1 - 3 s: mean dp 316.3 Pa, buoyant weight 320.9 Pa: 0.986
      (0.25 s blocks 0.966 - 1.003); rms fluctuation 34 Pa; the gas leaves
      4.8 Pa (1.5 %), the walls carry 3.7 Pa (1.1 %, demStats wallForceY),
      the bed's momentum change 0.2 Pa (about 190 s for the 3 s, one run for
      b1 and b2).
What the gas does not carry is on the distributor: the random fill leaves a
packed layer there that carries 11 % of the weight over the first 0.1 s,
4 % over 0.3 - 0.8 s (dp 0.964 - 0.980 over that window), and
1.3 - 1.4 % after 1 s. Then 2 to 10 of the 2,250 beads touch the distributor
at any output (|v_y| ~ 0.01 m/s: resting, not impacts) and carry, through
their contacts, beads above them: 1.5 % of the weight from their Hertz
overlaps, 41 outputs over 1 - 3 s of a 3 s run written every 0.05 s.
Variants, over 0.3 - 0.8 s: bottom rows 0.5 mm instead of 1 mm: 0.972
(129 s); column 60 mm wide, 4,500 beads: 0.960; uniform 3 mm rows: 0.91
(the first row's missing drag, see cases/README.md). Di Felice instead of Gidaspow in (a): 137.7 Pa =
0.785 of Ergun (Di Felice's own model-A value for that bed, 149 Pa, is 15 %
below Ergun's).
"""

import json
import math
import os
import re
import sys

import numpy as np
import pytest

from conftest import CASES, ROOT
from foam_case import copy_case, read_internal_field, set_entry

sys.path.insert(0, os.path.join(ROOT, "tools"))
import vtp_particles  # noqa: E402
from reference_correlations import ergun_pressure_gradient  # noqa: E402

CASE = os.path.join(CASES, "fluidizedBed")

# The case's values (cases/fluidizedBed/constant, system/blockMeshDict)
D, RHO_P, RHO_F, NU, G = 1.0e-3, 2500.0, 1.2, 1.5e-5, 9.81
MU = RHO_F * NU
N_PARTICLES = 2250
WIDTH, DEPTH, HEIGHT = 0.03, 0.003, 0.12
# cell rows: three of 1 mm at the inlet, then 39 of 3 mm (blockMesh numbers
# the cells x fastest, block by block, so a field reshapes to (row, column))
NX, CELL = 10, 0.003
ROW_EDGES = np.concatenate([[0.0, 0.001, 0.002], np.linspace(0.003, HEIGHT, 40)])
NY = len(ROW_EDGES) - 1
AREA = WIDTH * DEPTH
V_P = math.pi * D**3 / 6
M_P = RHO_P * V_P
# Particle-wall Hertz contact (both materials E = 3 MPa, nu = 0.25;
# 1/E* = (1 - nu^2)/E + (1 - nu^2)/E_w, R* = the particle radius)
E_STAR_WALL = 1.0 / (2 * (1 - 0.25**2) / 3.0e6)

BUOYANT_WEIGHT_PER_AREA = N_PARTICLES * M_P * G * (1 - RHO_F / RHO_P) / AREA


def ergun_pressure_drop_per_length(eps, superficial_velocity, diameter=D):
    """Ergun (1952), Pa/m."""
    return ergun_pressure_gradient(eps, superficial_velocity, diameter, MU, RHO_F)


def ergun_minimum_fluidization_velocity(eps, diameter=D):
    """u_mf where Ergun's dp/L equals the buoyant weight (1-eps)(rho_p-rho_f)g."""
    a = 1.75 * RHO_F * (1 - eps) / (eps**3 * diameter)
    b = 150 * MU * (1 - eps) ** 2 / (eps**3 * diameter**2)
    c = -(1 - eps) * (RHO_P - RHO_F) * G
    return (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)


def wen_yu_minimum_fluidization_velocity():
    """Wen & Yu (1966): Re_mf = sqrt(33.7^2 + 0.0408 Ar) - 33.7."""
    archimedes = RHO_F * (RHO_P - RHO_F) * G * D**3 / MU**2
    reynolds = math.sqrt(33.7**2 + 0.0408 * archimedes) - 33.7
    return reynolds * MU / (RHO_F * D)


def particle_frame(case, time):
    """The arrays of the particle output written at `time` (the entry of
    particles/particles.vtp.series nearest to it, within 1e-9 s)."""
    directory = os.path.join(case, "particles")
    with open(os.path.join(directory, "particles.vtp.series")) as handle:
        series = json.load(handle)
    entry = min(series["files"], key=lambda e: abs(e["time"] - time))
    assert abs(entry["time"] - time) < 1e-9, f"no particle output at t = {time}"
    return vtp_particles.read_vtp(os.path.join(directory, entry["name"]))


def pressure_drop(case):
    """(time, inlet - outlet p_rgh, inlet - outlet p) per time step, Pa."""
    def table(name):
        return np.loadtxt(os.path.join(case, "postProcessing", name, "0", "surfaceFieldValue.dat"), comments="#")

    inlet, outlet = table("inletPressure"), table("outletPressure")
    assert np.array_equal(inlet[:, 0], outlet[:, 0])
    return inlet[:, 0], inlet[:, 1] - outlet[:, 1], inlet[:, 2] - outlet[:, 2]


def time_average(time, values, start, end):
    """Average over (start, end] of a per-step series, each value weighted by
    its step (the value written at t_i holds over (t_{i-1}, t_i])."""
    steps = np.diff(np.concatenate([[0.0], time]))
    inside = (time > start + 1e-12) & (time <= end + 1e-12)
    return float(np.sum(values[inside] * steps[inside]) / np.sum(steps[inside]))


def distributor_load(frame):
    """Elastic (Hertz) force of the inlet wall on the particles touching it,
    N: sum of 4/3 E* sqrt(r) delta^1.5 over delta = r - y > 0. The damping
    part is left out (zero in a resting bed, small over impacts of
    restitution 0.9); the wall is frictionless."""
    radius = frame["diameter"] / 2
    overlap = radius - frame["Points"][:, 1]
    touching = overlap > 0
    return float(np.sum(4.0 / 3.0 * E_STAR_WALL * np.sqrt(radius[touching]) * overlap[touching] ** 1.5))


def run_bed(foam, case, superficial_velocity, end_time, write_interval):
    """Run the copied case with the inlet velocity and times set; returns case."""
    foam.restore0(case)
    path = os.path.join(case, "0", "U")
    with open(path) as handle:
        text = handle.read()
    text, count = re.subn(
        r"(inlet\s*\{[^}]*value\s+uniform\s+)\([^)]*\)", rf"\g<1>(0 {superficial_velocity} 0)", text
    )
    assert count == 1, "0/U: inlet value not found"
    with open(path, "w") as handle:
        handle.write(text)
    control = os.path.join(case, "system", "controlDict")
    set_entry(control, "endTime", str(end_time))
    set_entry(control, "writeInterval", str(write_interval))
    foam.run(case, "blockMesh")
    log = foam.run(case, "demIsoFoam")
    seconds = re.findall(r"ExecutionTime = ([0-9.eE+-]+) s", log)
    print(f"demIsoFoam CPU time: {float(seconds[-1]):.1f} s")
    return case


def replace_particles(case, fills):
    """Replace the `particles { ... }` dictionary of constant/demProperties."""
    path = os.path.join(case, "constant", "demProperties")
    with open(path) as handle:
        text = handle.read()
    start = re.search(r"^particles\s*\{", text, re.MULTILINE)
    assert start, f"{path}: no particles dictionary"
    depth, end = 0, start.end() - 1
    for end in range(start.end() - 1, len(text)):
        depth += {"{": 1, "}": -1}.get(text[end], 0)
        if depth == 0:
            break
    with open(path, "w") as handle:
        handle.write(text[:start.start()] + "particles\n{\n" + fills + "\n}" + text[end + 1:])


# Test (a): a simple-cubic bed of 30 x 3 x 40 = 3,600 beads. rust-dem's
# lattice fill spaces the centres 1.001 d, so beads of 0.999 mm put 30 x 3
# across the 30 x 3 mm column (spacing 1.000 mm minus 1 nm).
LATTICE_D = 0.999e-3
LATTICE_LAYERS = 40
LATTICE_COUNT = 30 * 3 * LATTICE_LAYERS


def test_fixed_bed_pressure_drop_follows_ergun(foam, tmp_path):
    """(a) U = 0.4 m/s, about 0.5 u_mf: the pressure drop over 0.1 - 0.2 s
    equals Ergun's within 10 %.

    The bed is a simple-cubic lattice resting on the distributor (40 layers,
    40 mm: 13 cell rows; its top lies a third into a 3 mm row, so the
    partially filled surface cell is part of the test). A lattice gives the
    reference exactly: bed height = top of the highest layer, voidfraction =
    1 - N V_p / (A L) (0.478). A random bed settled in the column would do
    as well for the solver, but its rough top leaves the bed height, and so
    Ergun's eps, uncertain by about a diameter (5 % in dp: measured on
    this case, dp/Ergun is 0.90 with the bulk eps and 0.96 - 1.00
    with the eps of the column tops for a random bed of 2,250 beads).
    """
    velocity = 0.4
    case = copy_case(CASE, str(tmp_path / "case"))
    replace_particles(case, f"""    bed
    {{
        type        lattice;
        box         (0 0 0) ({WIDTH} {LATTICE_LAYERS * 1.001 * LATTICE_D} {DEPTH});
        diameter    {LATTICE_D};
        material    glass;
    }}""")
    # Restitution 0.3 instead of 0.9: the soft lattice, compressed by its
    # weight at the start, would ring for seconds with little damping (a
    # fixed bed does not depend on it otherwise)
    path = os.path.join(case, "constant", "demProperties")
    with open(path) as handle:
        text = handle.read()
    text, count = re.subn(r"restitution\s+0\.9;", "restitution     0.3;", text)
    assert count == 2, "constant/demProperties: two materials with restitution 0.9 expected"
    with open(path, "w") as handle:
        handle.write(text)
    case = run_bed(foam, case, velocity, end_time=0.2, write_interval=0.02)
    time, dp_rgh, dp_p = pressure_drop(case)
    measured = time_average(time, dp_rgh, 0.1, 0.2)
    window = (time > 0.1) & (time <= 0.2)
    # a fixed bed: steady over the window (the soft lattice still breathes
    # by about +-1.5 % after its start: E = 3 MPa, little damping)
    assert np.std(dp_rgh[window]) < 0.01 * measured, np.std(dp_rgh[window])
    # p and p_rgh differ by the gas's hydrostatic part rho_f g H only
    assert abs(time_average(time, dp_p, 0.1, 0.2) - measured - RHO_F * G * HEIGHT) < 1e-6 * measured

    frame = particle_frame(case, 0.2)
    positions = frame["Points"]
    assert len(positions) == LATTICE_COUNT
    volume = LATTICE_COUNT * math.pi * LATTICE_D**3 / 6
    height = float(np.max(positions[:, 1])) + LATTICE_D / 2
    eps_bed = 1 - volume / (AREA * height)
    reference = ergun_pressure_drop_per_length(eps_bed, velocity, LATTICE_D) * height
    u_mf = ergun_minimum_fluidization_velocity(eps_bed, LATTICE_D)
    # the solver's mapped voidfraction in the cell rows wholly inside the bed
    full_rows = int(np.sum(ROW_EDGES[1:] <= height - LATTICE_D))
    eps = read_internal_field(os.path.join(case, "0.2", "voidfraction"), NX * NY).reshape(NY, NX)
    eps_cells = float(eps[:full_rows].mean())
    weight = LATTICE_COUNT * RHO_P * math.pi * LATTICE_D**3 / 6 * G * (1 - RHO_F / RHO_P) / AREA
    # averaged over the particle output in the window (0.12 - 0.2 s)
    wall_load = np.mean([distributor_load(particle_frame(case, t)) for t in (0.12, 0.14, 0.16, 0.18, 0.2)]) / AREA
    print(
        f"fixed bed: U = {velocity} m/s = {velocity / u_mf:.2f} u_mf (Ergun: u_mf = {u_mf:.3f} m/s); "
        f"bed height {height * 1e3:.3f} mm, eps {eps_bed:.4f} (cells: {eps_cells:.4f}); "
        f"dp = {measured:.2f} Pa, Ergun {reference:.2f} Pa, ratio {measured / reference:.4f}; "
        f"distributor carries {wall_load:.2f} Pa (Hertz), weight - dp = {weight - measured:.2f} Pa "
        f"of {weight:.2f} Pa"
    )
    assert velocity < 0.6 * u_mf
    # the mapping: the cells inside the bed hold the lattice's solid fraction
    assert abs(eps_cells - eps_bed) < 0.01
    # Ergun (1952), evaluated above: within 10 %
    assert abs(measured / reference - 1) <= 0.10, (measured, reference)
    # Momentum balance of the resting bed (gas pressure drop + distributor
    # contact force = buoyant weight), DEM contact forces against the fluid's
    # pressure: within 3 % of the weight
    assert abs(measured + wall_load - weight) <= 0.03 * weight, (measured + wall_load, weight)


# Test (b): U = 1.2 m/s, about 2 u_mf, the case as it is (2,250 beads
# placed at random, settling while the gas flows). The average is taken over
# 1 - 3 s: the start-up (the first lift and collapse of the bed, and the
# packed layer the random fill leaves on the distributor, which carries 11 %
# of the weight over the first 0.1 s and 4 % over 0.3 - 0.8 s) is over by
# 1 s, and the window holds some ten slug cycles. Measured on one 3 s
# run: the mean of 0.25 s blocks over 1 - 3 s is 0.987
# of the weight with a standard error of 0.004 (block means 0.971 - 1.003);
# over 0.3 - 0.8 s it is 0.964, over 0.3 - 3 s 0.982.
FLUIDIZED_VELOCITY, FLUIDIZED_START, FLUIDIZED_END = 1.2, 1.0, 3.0
BLOCK = 0.25


def dem_stats(case):
    """postProcessing/dem/0/demStats.dat as {column name: array}."""
    path = os.path.join(case, "postProcessing", "dem", "0", "demStats.dat")
    with open(path) as handle:
        names = handle.readline().lstrip("#").split()
    table = np.loadtxt(path, comments="#")
    return {name: table[:, k] for k, name in enumerate(names)}


@pytest.fixture(scope="module")
def fluidized(foam, tmp_path_factory):
    """The fluidized run (shared by the two tests below) and its figures."""
    case = copy_case(CASE, str(tmp_path_factory.mktemp("fluidized") / "case"))
    run_bed(foam, case, FLUIDIZED_VELOCITY, end_time=FLUIDIZED_END, write_interval=0.5)
    time, dp_rgh, _ = pressure_drop(case)
    start, end = FLUIDIZED_START, FLUIDIZED_END
    window = (time > start) & (time <= end)
    blocks = [time_average(time, dp_rgh, a, a + BLOCK) for a in np.arange(start, end - 1e-9, BLOCK)]
    figures = {
        "mean": time_average(time, dp_rgh, start, end),
        "rms": float(np.std(dp_rgh[window])),
        "blocks": np.array(blocks) / BUOYANT_WEIGHT_PER_AREA,
    }
    # Momentum balance of particles + gas over the window:
    #   mean(dp) A + (distributor + walls) = buoyant weight + (P(end) - P(start)) / T,
    # P the particles' vertical momentum (the gas's is about 1e-3 of it).
    momentum = {t: float(np.sum(M_P * particle_frame(case, t)["velocity"][:, 1])) for t in (start, end)}
    figures["momentum_term"] = (momentum[end] - momentum[start]) / ((end - start) * AREA)
    figures["not_carried_by_gas"] = BUOYANT_WEIGHT_PER_AREA - (figures["mean"] - figures["momentum_term"])
    # What the particle walls carry: the walls' force on the particles, every
    # DEM-coupled step (demStats wallForceY, the sum of the wall contact
    # forces); the side walls are frictionless, so it is the distributor's
    stats = dem_stats(case)
    figures["walls"] = time_average(stats["time"], stats["wallForceY"], start, end) / AREA
    print(
        f"fluidized bed: U = {FLUIDIZED_VELOCITY} m/s = "
        f"{FLUIDIZED_VELOCITY / wen_yu_minimum_fluidization_velocity():.2f} u_mf (Wen-Yu); "
        f"mean dp over {start}-{end} s = {figures['mean']:.2f} Pa (rms fluctuation {figures['rms']:.1f} Pa), "
        f"buoyant weight {BUOYANT_WEIGHT_PER_AREA:.2f} Pa, ratio {figures['mean'] / BUOYANT_WEIGHT_PER_AREA:.4f}; "
        f"{BLOCK} s blocks {np.round(figures['blocks'], 4).tolist()}; "
        f"bed momentum change {figures['momentum_term']:.2f} Pa; not carried by the gas "
        f"{figures['not_carried_by_gas']:.2f} Pa ({figures['not_carried_by_gas'] / BUOYANT_WEIGHT_PER_AREA * 100:.2f} %), "
        f"walls (demStats) {figures['walls']:.2f} Pa ({figures['walls'] / BUOYANT_WEIGHT_PER_AREA * 100:.2f} %)"
    )
    return figures


def test_fluidized_bed_weight_not_carried_by_the_gas_is_on_the_walls(fluidized):
    """(b1) The momentum balance closes: the part of the weight the gas
    does not carry (weight - mean dp + momentum change) is what the particle
    walls carry (demStats wallForceY), within 1 % of the weight."""
    u_mf_wen_yu = wen_yu_minimum_fluidization_velocity()
    # Ergun's u_mf at a loose packing (eps 0.45; a denser one gives less)
    assert FLUIDIZED_VELOCITY >= 2 * u_mf_wen_yu
    assert FLUIDIZED_VELOCITY >= 1.6 * ergun_minimum_fluidization_velocity(0.45)
    # the bed is fluidized: the pressure drop fluctuates (bubbles, slugs)
    assert fluidized["rms"] > 0.05 * BUOYANT_WEIGHT_PER_AREA
    assert abs(fluidized["not_carried_by_gas"] - fluidized["walls"]) <= 0.01 * BUOYANT_WEIGHT_PER_AREA


def test_fluidized_bed_pressure_drop_equals_bed_weight(fluidized):
    """(b2) The pressure drop averaged over 1 - 3 s equals the buoyant bed
    weight per area within 3 % (Kunii & Levenspiel)."""
    ratio = fluidized["mean"] / BUOYANT_WEIGHT_PER_AREA
    assert abs(ratio - 1) <= 0.03, (fluidized["mean"], BUOYANT_WEIGHT_PER_AREA)
