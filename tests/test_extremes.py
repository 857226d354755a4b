"""Short runs at the edges of the settings: each must either stay bounded or stop
with a FatalError that names the cause and the entry to change.

Bounded (tools/run_bounds.py): the run ends normally; voidfraction in
[voidFractionMin, 1] every fluid step (epsMin, epsMax of demStats.dat);
alpha.water in [-1e-6, 1 + 1e-6] in every written time; no nan or inf in anything
written; and the particles' kinetic energy, every step, below the physical bound
each test's docstring gives (energy conservation: what was there at the start,
plus the potential energy the scene can release, plus what an inlet can put in).
Stopped: "FOAM FATAL ERROR" in the log naming the cause and the entry to change,
and the time directories written before it intact (finite fields, the restart
state).

The scenes are made from the committed cases (cases/particleDamBreak,
cases/fluidizedBed) and the settling-sphere set-up of
tests/test_coupling_settling_sphere.py. The map of the stable region over dx/dp,
demTimeStepFraction and maxCo is bench/stability-map.sh (docs/stability.md).
"""

import math
import os
import re
import sys

import numpy as np
import pytest

from conftest import CASES, ROOT
from foam_case import close_atmosphere, copy_case, read_internal_field, set_entry, time_dirs

sys.path.insert(0, os.path.join(ROOT, "tools"))
import run_bounds  # noqa: E402
import vtp_particles  # noqa: E402

G = 9.81
RHO_WATER = 1000.0
RHO_GLASS = 2500.0
RHO_AIR = 1.2  # cases/fluidizedBed
OVERLAP_STOPS = ["overlap: youngsModulus", "overlap: demTimeStepFraction"]


def sphere_mass(density, diameter):
    return density * math.pi * diameter**3 / 6


def rayleigh_time(youngs, poisson, density, diameter):
    """The Rayleigh time step of eq. 17 (s): pi R sqrt(rho / G) / (0.1631 nu + 0.8766)."""
    shear = youngs / (2 * (1 + poisson))
    return math.pi * diameter / 2 * math.sqrt(density / shear) / (0.1631 * poisson + 0.8766)


def di_felice_force(slip, diameter, eps, density=RHO_AIR, nu=1.5e-5):
    """Di Felice's (1994) drag on a sphere (N): 1/2 C_d rho (pi d^2 / 4) eps^2 u^2 eps^-chi,
    C_d Dallavalle's at Re = eps u d / nu, chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2);
    u the interstitial slip (air of cases/fluidizedBed by default)."""
    reynolds = eps * slip * diameter / nu
    drag = (0.63 + 4.8 / math.sqrt(reynolds)) ** 2
    chi = 3.7 - 0.65 * math.exp(-((1.5 - math.log10(reynolds)) ** 2) / 2)
    return 0.5 * drag * density * math.pi * diameter**2 / 4 * slip**2 * eps ** (2 - chi)


def write(case, name, text):
    with open(os.path.join(case, name), "w") as handle:
        handle.write(text)


def material(name="glass", density=RHO_GLASS, youngs=5e6, friction=0.3):
    return (f"    {name} {{ density {density:g}; youngsModulus {youngs:g}; poissonRatio 0.25; "
            f"restitution 0.9; friction {friction:g}; rollingFriction 0; }}\n")


def dem_properties(materials, particles, eps_min=0.3, smoothing="{ type none; }",
                   drag="DiFelice", extra=""):
    return (
        "FoamFile { version 2.0; format ascii; class dictionary; object demProperties; }\n"
        "coupling            twoWay;\n"
        "voidFractionModel   divided;\n"
        f"voidFractionMin     {eps_min:g};\n"
        f"smoothing           {smoothing}\n"
        "demTimeStepFraction 0.2;\n"
        f"dragModel           {drag};\n"
        "forces              (pressureGradient viscousStress);\n"
        f"materials\n{{\n{materials}}}\n"
        f"particles\n{{\n{particles}}}\n"
        + extra
    )


FACES = {"xmin": "(0 4 7 3)", "xmax": "(1 2 6 5)", "ymin": "(0 1 5 4)", "ymax": "(3 7 6 2)",
         "zmin": "(0 3 2 1)", "zmax": "(4 5 6 7)"}
DAM_BREAK_PATCHES = {"leftWall": ("wall", ["xmin"]), "rightWall": ("wall", ["xmax"]),
                     "lowerWall": ("wall", ["ymin"]), "atmosphere": ("patch", ["ymax"]),
                     "frontAndBack": ("wall", ["zmin", "zmax"])}
FLUIDIZED_BED_PATCHES = {"inlet": ("patch", ["ymin"]), "outlet": ("patch", ["ymax"]),
                         "walls": ("wall", ["xmin", "xmax"]), "frontAndBack": ("wall", ["zmin", "zmax"])}


def box_mesh(size, cells, patches):
    """A one-block blockMeshDict of `size` (m) and `cells`; `patches` maps a patch name to
    (type, [faces]), the faces named xmin, xmax, ymin, ymax, zmin, zmax."""
    x, y, z = size
    boundary = "\n".join(f"    {name} {{ type {kind}; faces ({' '.join(FACES[f] for f in which)}); }}"
                         for name, (kind, which) in patches.items())
    return (
        "FoamFile { version 2.0; format ascii; class dictionary; object blockMeshDict; }\n"
        f"vertices ( (0 0 0) ({x} 0 0) ({x} {y} 0) (0 {y} 0)\n"
        f"           (0 0 {z}) ({x} 0 {z}) ({x} {y} {z}) (0 {y} {z}) );\n"
        f"blocks ( hex (0 1 2 3 4 5 6 7) ({cells[0]} {cells[1]} {cells[2]}) simpleGrading (1 1 1) );\n"
        f"boundary\n(\n{boundary}\n);\n"
    )


def water_between(low, high):
    return ("FoamFile { version 2.0; format ascii; class dictionary; object setFieldsDict; }\n"
            "defaultFieldValues ( volScalarFieldValue alpha.water 0 );\n"
            f"regions ( boxToCell {{ box (-1 {low} -1) (1 {high} 1); "
            "fieldValues ( volScalarFieldValue alpha.water 1 ); } );\n")


def run(foam, case, *, set_fields=True, closed=False, expect_failure=False):
    """restore0Dir, blockMesh, setFields (two-phase cases), demIsoFoam; returns the log.
    `closed` makes the top of a particleDamBreak-like box a wall first."""
    foam.restore0(case)
    if closed:
        close_atmosphere(case)
    foam.run(case, "blockMesh")
    if set_fields:
        foam.run(case, "setFields")
    return foam.run(case, "demIsoFoam", expect_failure=expect_failure)


def assert_bounded(case, log, eps_min, energy_bound):
    """The run is bounded (module docstring); `energy_bound(times)` is the largest kinetic
    energy the particles may have at those times (J). Returns the demStats columns."""
    verdict = run_bounds.classify(case, log, 0, eps_min)
    assert verdict.outcome == "bounded", (verdict.outcome, verdict.reason, log[-3000:])
    stats = run_bounds.dem_stats(case)
    assert len(stats["time"]) > 0
    bound = np.broadcast_to(energy_bound(stats["time"]), stats["time"].shape)
    share = stats["kineticEnergy"] / bound
    worst = int(np.argmax(share))
    assert share[worst] <= 1, (
        f"kinetic energy {stats['kineticEnergy'][worst]:.4g} J at t = {stats['time'][worst]:.4g} s "
        f"above the bound {bound[worst]:.4g} J")
    return stats


def assert_stopped(case, log, reasons):
    """The run stopped with a FatalError whose cause is one of `reasons`
    (run_bounds.STOP_REASONS), with what it wrote before intact; returns the message."""
    verdict = run_bounds.classify(case, log, 1, 0.0)
    assert verdict.outcome == "stopped", (verdict.outcome, verdict.reason, log[-3000:])
    assert verdict.reason in reasons, (verdict.reason, verdict.message[:3000])
    for name in time_dirs(case):
        for field in ("U", "p_rgh", "voidfraction"):
            values = read_internal_field(os.path.join(case, name, field), 1)
            assert np.all(np.isfinite(values)), (name, field)
        assert os.path.isfile(os.path.join(case, name, "dem", "restart.bin")), name
    return verdict.message


def assert_sub_steps(stats, youngs, diameter, fraction):
    """Every fluid step's DEM sub-steps are ceil(deltaT / (fraction x the Rayleigh time))
    (eq. 17), deltaT from the time column; one either way for the round-off of the times."""
    steps = np.diff(np.concatenate(([0.0], stats["time"])))
    expected = np.ceil(steps / (fraction * rayleigh_time(youngs, 0.25, RHO_GLASS, diameter)))
    assert np.all(np.abs(stats["subSteps"] - expected) <= 1), (stats["subSteps"][:5], expected[:5])


def lattice_count(low, high, diameter):
    """The beads of a `lattice` fill (docs/demProperties.md: spacing 1.001 d, the first
    centre a radius inside the box): prod(floor((L - d) / (1.001 d)) + 1)."""
    return int(np.prod([math.floor((b - a - diameter) / (1.001 * diameter) + 1e-9) + 1
                        for a, b in zip(low, high)]))


def last_particles(case):
    frames = list(vtp_particles.read_series(os.path.join(case, "particles", "particles.vtp.series")))
    return frames[0][1], frames[-1][1]


def particle_dam_break(tmp_path):
    return copy_case(os.path.join(CASES, "particleDamBreak"), str(tmp_path / "particleDamBreak"))


def fluidized_bed(tmp_path):
    return copy_case(os.path.join(CASES, "fluidizedBed"), str(tmp_path / "fluidizedBed"))


def dam_break_potential_energy():
    """The potential energy above the floor of cases/particleDamBreak at rest (J): its water
    column (0.06 x 0.12 m, 12 mm deep; the beads' volume counted as water: an upper
    bound) and its 2,030 beads of 2 mm, all below y = 0.0295 m."""
    water = RHO_WATER * 0.06 * 0.12 * 0.012 * G * 0.06
    beads = 2030 * sphere_mass(RHO_GLASS, 0.002) * G * 0.0295
    return water + beads


def set_functions(case, entries):
    """Replaces the `functions` dictionary of system/controlDict (or adds one)."""
    path = os.path.join(case, "system", "controlDict")
    with open(path) as handle:
        text = handle.read()
    if "\nfunctions" in text:
        text = text[:text.index("\nfunctions") + 1]
    write(case, "system/controlDict", text + "functions\n{" + entries + "}\n")


# dx/dp = 0.5 --------------------------------------------------------------------

SPHERES = [(0.003, 0.025, 0.003), (0.007, 0.025, 0.003), (0.003, 0.025, 0.007), (0.007, 0.025, 0.007)]


@pytest.mark.parametrize("smoothing", ["none", "diffusion"])
def test_cells_half_a_diameter(foam, tmp_path, smoothing):
    """Four glass spheres of 2 mm settling side by side in still water in 1 mm cells
    (dx/dp = 0.5; the settling-sphere set-up of test_coupling_settling_sphere.py, its
    box closed, but two-way and 10 x 30 x 10 mm), without smoothing and with
    lambda = 3 dp: bounded in both. Without smoothing the cells at a sphere's centre
    are filled to voidFractionMin (a sphere covers about 4 cells). Bound: the spheres
    start at rest in still water in a closed box, so their kinetic energy is at most
    the potential energy they release, their buoyant weight (rho_p - rho_w) V g times
    their height above the floor."""
    case = particle_dam_break(tmp_path)
    write(case, "system/blockMeshDict", box_mesh((0.01, 0.03, 0.01), (10, 30, 10), DAM_BREAK_PATCHES))
    write(case, "system/setFieldsDict", water_between(-1, 0.028))
    write(case, "constant/spheres", "".join(f"{x} {y} {z} 0.002\n" for x, y, z in SPHERES))
    entry = "{ type none; }" if smoothing == "none" else "{ type diffusion; length 0.006; }"
    write(case, "constant/demProperties", dem_properties(
        material(), "    four { type file; file \"constant/spheres\"; material glass; }\n",
        smoothing=entry))
    control = os.path.join(case, "system", "controlDict")
    set_entry(control, "endTime", "0.1")
    set_entry(control, "writeInterval", "0.05")
    log = run(foam, case, closed=True)

    buoyant = (1 - RHO_WATER / RHO_GLASS) * sphere_mass(RHO_GLASS, 0.002) * G
    bound = sum(buoyant * (y - 0.001) for _, y, _ in SPHERES)
    stats = assert_bounded(case, log, 0.3, lambda t: bound)
    assert np.all(stats["particles"] == 4)
    if smoothing == "none":
        # the edge is reached: a sphere of 4.2 mm3 fills its centre's cell of 1 mm3
        assert np.min(stats["epsMin"]) < 0.3 + 1e-9
    # the spheres did settle (a bound met by spheres that never moved proves nothing)
    assert stats["meanVelocityY"][-1] < -0.02, stats["meanVelocityY"][-1]


# demTimeStepFraction 0.5 ----------------------------------------------------------

def test_largest_dem_time_step_fraction(foam, tmp_path):
    """cases/particleDamBreak at demTimeStepFraction 0.5, the largest the solver accepts
    (tests/test_bad_input.py refuses more), over the whole collapse (0.4 s): it
    runs bounded, or stops with the overlap message naming youngsModulus or
    demTimeStepFraction. Bound: the column starts at rest and nothing feeds the box
    (the open top is at total pressure 0), so the particles' kinetic energy is at most
    the potential energy of the water and the beads above the floor. The DEM step is
    half the Rayleigh time of eq. 17 (glass, E 5e6 Pa, nu 0.25, 2 mm)."""
    case = particle_dam_break(tmp_path)
    set_entry(os.path.join(case, "constant", "demProperties"), "demTimeStepFraction", "0.5")
    log = run(foam, case, expect_failure=None)
    if "FOAM FATAL ERROR" in log:
        assert_stopped(case, log, OVERLAP_STOPS)
        return
    stats = assert_bounded(case, log, 0.3, lambda t: dam_break_potential_energy())
    assert_sub_steps(stats, 5e6, 0.002, 0.5)


# a 60 m/s jet into a bed of 1.5 mm beads --------------------------------------------

JET_WIDTH, JET_DEPTH, JET_SPEED = 0.006, 0.003, 60.0
JET_BEADS, JET_FILL_TOP = 300, 0.04

JET_MESH = """FoamFile { version 2.0; format ascii; class dictionary; object blockMeshDict; }
// cases/fluidizedBed's column, 30 mm wide, 60 mm high, 3 mm deep, in 3 mm cells; the
// bottom is a wall but for the jet, its middle 6 mm (patch inlet)
vertices
(
    (0 0 0) (0.012 0 0) (0.018 0 0) (0.03 0 0)
    (0 0.06 0) (0.012 0.06 0) (0.018 0.06 0) (0.03 0.06 0)
    (0 0 0.003) (0.012 0 0.003) (0.018 0 0.003) (0.03 0 0.003)
    (0 0.06 0.003) (0.012 0.06 0.003) (0.018 0.06 0.003) (0.03 0.06 0.003)
);
blocks
(
    hex (0 1 5 4 8 9 13 12) (4 20 1) simpleGrading (1 1 1)
    hex (1 2 6 5 9 10 14 13) (2 20 1) simpleGrading (1 1 1)
    hex (2 3 7 6 10 11 15 14) (4 20 1) simpleGrading (1 1 1)
);
boundary
(
    inlet        { type patch; faces ((1 2 10 9)); }
    outlet       { type patch; faces ((4 12 13 5) (5 13 14 6) (6 14 15 7)); }
    walls        { type wall;  faces ((0 1 9 8) (2 3 11 10) (0 8 12 4) (3 7 15 11)); }
    frontAndBack { type wall;  faces ((0 4 5 1) (1 5 6 2) (2 6 7 3) (8 9 13 12) (9 10 14 13) (10 11 15 14)); }
);
"""


def jet_case(foam, tmp_path, youngs):
    case = fluidized_bed(tmp_path)
    write(case, "system/blockMeshDict", JET_MESH)
    write(case, "constant/demProperties", dem_properties(
        material(youngs=youngs) + material("smoothWall", youngs=youngs, friction=0),
        f"    bed {{ type random; box (0 0 0) (0.03 {JET_FILL_TOP} 0.003); count {JET_BEADS};\n"
        "          diameter 0.0015; seed 1; material glass; }\n",
        drag="Gidaspow",
        extra="wallMaterial smoothWall;\nparticleWalls (inlet outlet walls frontAndBack);\n"))
    control = os.path.join(case, "system", "controlDict")
    for key, value in (("endTime", "0.03"), ("writeInterval", "0.005"), ("deltaT", "1e-6"),
                       ("maxDeltaT", "1e-4")):
        set_entry(control, key, value)
    set_functions(case, run_bounds.inlet_work_function("inlet"))
    foam.restore0(case)
    path = os.path.join(case, "0", "U")
    with open(path) as handle:
        text = handle.read()
    write(case, "0/U", text.replace("uniform (0 1.2 0)", f"uniform (0 {JET_SPEED:g} 0)"))
    return case


def test_jet_into_soft_beads_stops_naming_the_youngs_modulus(foam, tmp_path):
    """A 60 m/s air jet (6 x 3 mm) into 300 glass beads of 1.5 mm (placed at random in the lower 40 mm) at the
    E = 3e6 Pa of cases/fluidizedBed. The jet throws beads at several m/s into the bed
    and the outlet screen; an elastic Hertz impact reaches the overlap limit 0.1 d at
    about 1.7 m/s at this modulus (delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)),
    so the run must stop, naming the Young's modulus (youngsModulus) and a value above
    the 3e6 it has, with the time directories written before it intact."""
    case = jet_case(foam, tmp_path, 3e6)
    foam.run(case, "blockMesh")
    log = foam.run(case, "demIsoFoam", expect_failure=True)
    message = assert_stopped(case, log, ["overlap: youngsModulus"])
    assert time_dirs(case), "the jet reaches the screen after the first write (every 5 ms)"
    flat = " ".join(message.split())
    value = re.search(r"Raise the Young's modulus \(youngsModulus\) of the materials in contact "
                      r"[0-9.]+ times, to ([0-9.e+]+) Pa", flat)
    assert value, flat[:2000]
    assert float(value.group(1)) > 3e6, value.group(0)


def test_jet_into_stiff_beads_stays_bounded(foam, tmp_path):
    """The same jet and bed at E = 1e8 Pa, where the overlap limit 0.1 d needs an impact
    of about 10 m/s (the Hertz estimate above): over 0.03 s, bounded. Bound: the beads
    start at rest, so their kinetic energy is at most their potential energy above the
    floor plus what the jet has put in by then (tools/run_bounds.py inlet_energy: the
    pressure work sum(p phi) dt at the inlet, and the kinetic-energy flux
    1/2 rho (U / eps_min)^2 U A dt)."""
    case = jet_case(foam, tmp_path, 1e8)
    foam.run(case, "blockMesh")
    log = foam.run(case, "demIsoFoam")
    potential = JET_BEADS * sphere_mass(RHO_GLASS, 0.0015) * G * JET_FILL_TOP
    times, energy = run_bounds.inlet_energy(case, RHO_AIR, JET_SPEED, JET_WIDTH * JET_DEPTH, 0.3)
    stats = assert_bounded(case, log, 0.3, lambda t: potential + np.interp(t, times, energy))
    # the jet moved the bed: beads at 1 m/s and more (the bound is not met by a bed at rest)
    speeds = np.linalg.norm(last_particles(case)[1]["velocity"], axis=1)
    assert np.max(speeds) > 1.0, np.max(speeds)
    assert_sub_steps(stats, 1e8, 0.0015, 0.2)


# water over air, particles crossing the interface ----------------------------------

def test_water_over_air_with_beads_crossing(foam, tmp_path):
    """cases/particleDamBreak's slab with a layer of water (density ratio 1000 to the
    air) from y = 0.08 to 0.16 m over air, and a lattice of 475 glass beads of 2 mm
    released in the air just above it (y 0.165 - 0.175 m): they fall into the water,
    and the water falls into the air below. Bounded over 0.25 s, with most beads in the
    water by then (they reach it at about 0.05 s). Bound: everything starts at rest and the open top
    is at total pressure 0, so the beads' kinetic energy is at most the potential
    energy of the water layer and the beads above the floor."""
    case = particle_dam_break(tmp_path)
    write(case, "system/setFieldsDict", water_between(0.08, 0.16))
    write(case, "constant/demProperties", dem_properties(
        material(), "    drop { type lattice; box (0.08 0.165 0.0005) (0.12 0.1755 0.0115); "
        "diameter 0.002; material glass; }\n"))
    set_entry(os.path.join(case, "system", "controlDict"), "endTime", "0.25")
    log = run(foam, case)

    first, last = last_particles(case)
    count = len(first["diameter"])
    assert count == lattice_count((0.08, 0.165, 0.0005), (0.12, 0.1755, 0.0115), 0.002)
    water = RHO_WATER * 0.2 * 0.08 * 0.012 * G * 0.12
    beads = count * sphere_mass(RHO_GLASS, 0.002) * G * 0.1755
    assert_bounded(case, log, 0.3, lambda t: water + beads)
    # the beads crossed the interface: all start in air cells (1 cm, alpha 0) and most end
    # in cells with alpha >= 0.5
    def cells(points):
        return (np.floor(points[:, 0] / 0.01) + 20 * np.floor(points[:, 1] / 0.01)).astype(int)
    start = read_internal_field(os.path.join(case, "0", "alpha.water"), 400)
    assert np.all(start[cells(first["Points"])] == 0)
    alpha = read_internal_field(os.path.join(case, time_dirs(case)[-1], "alpha.water"), 400)
    in_water = np.mean(alpha[cells(last["Points"])] >= 0.5)
    assert in_water > 0.5, in_water


# E = 1e9 Pa ------------------------------------------------------------------------

def test_very_stiff_beads(foam, tmp_path):
    """cases/particleDamBreak with E = 1e9 Pa (a DEM step of 1.7 us, some 580 sub-steps
    per fluid step of 1 ms; eq. 17), over the first 50 ms: bounded, with the sub-steps the
    Rayleigh time gives. Bound: the potential energy of the column at rest (as in
    test_largest_dem_time_step_fraction)."""
    case = particle_dam_break(tmp_path)
    path = os.path.join(case, "constant", "demProperties")
    with open(path) as handle:
        text = handle.read()
    write(case, "constant/demProperties", re.sub(r"youngsModulus\s+5e6;", "youngsModulus 1e9;", text))
    set_entry(os.path.join(case, "system", "controlDict"), "endTime", "0.05")
    log = run(foam, case)
    stats = assert_bounded(case, log, 0.3, lambda t: dam_break_potential_energy())
    assert_sub_steps(stats, 1e9, 0.002, 0.2)


# a pack at voidFractionMin -----------------------------------------------------------

def test_pack_at_void_fraction_min(foam, tmp_path):
    """500 glass beads of 2 mm on a simple-cubic lattice (10 x 10 x 5, spacing 1.001 d,
    solid fraction 0.52) resting on the floor of a closed box of water in cells of
    2.2 mm (1.1 d), with voidFractionMin 0.45: the mapped void fraction of the densest
    cells is held at the bound. Over 0.1 s, bounded, with the bound reached. Bound on
    the kinetic energy: the beads start at rest in still water, so at most the
    potential energy they can release, their buoyant weight times their height above
    the floor."""
    case = particle_dam_break(tmp_path)
    write(case, "system/blockMeshDict", box_mesh((0.022, 0.044, 0.011), (10, 20, 5), DAM_BREAK_PATCHES))
    write(case, "system/setFieldsDict", water_between(-1, 0.04))
    write(case, "constant/demProperties", dem_properties(
        material(), "    pack { type lattice; box (0.0002 0.0002 0.0002) (0.0218 0.0218 0.0108); "
        "diameter 0.002; material glass; }\n", eps_min=0.45))
    control = os.path.join(case, "system", "controlDict")
    set_entry(control, "endTime", "0.1")
    log = run(foam, case, closed=True)

    first, _ = last_particles(case)
    assert len(first["diameter"]) == lattice_count((0.0002,) * 3, (0.0218, 0.0218, 0.0108), 0.002) == 500
    buoyant = (1 - RHO_WATER / RHO_GLASS) * sphere_mass(RHO_GLASS, 0.002) * G
    bound = buoyant * np.sum(first["Points"][:, 1] - 0.001)
    stats = assert_bounded(case, log, 0.45, lambda t: bound)
    assert np.all(np.abs(stats["epsMin"] - 0.45) < 1e-9), "the pack must hold cells at voidFractionMin"


# beads floating on a free surface ---------------------------------------------------

def test_beads_floating_on_the_free_surface(foam, tmp_path):
    """495 beads of 2 mm and 500 kg/m3 in one layer just above a pool of water at rest
    (y < 0.1 m) in cases/particleDamBreak's slab (1 cm cells). Archimedes: a sphere of
    half the density of water floats with its centre at the surface; the interface is
    resolved to a cell, so over 0.2 s every bead must stay within a cell of the level
    (0.09 < y < 0.11 m), and the run bounded. Bound: everything starts at rest and the
    open top is at total pressure 0, so the beads' kinetic energy is at most the
    potential energy of the beads and the pool above the floor."""
    case = particle_dam_break(tmp_path)
    write(case, "system/setFieldsDict", water_between(-1, 0.1))
    write(case, "constant/demProperties", dem_properties(
        material("cork", density=500),
        "    layer { type lattice; box (0.0005 0.1005 0.0005) (0.1995 0.1026 0.0115); "
        "diameter 0.002; material cork; }\n"))
    set_entry(os.path.join(case, "system", "controlDict"), "endTime", "0.2")
    log = run(foam, case)

    first, last = last_particles(case)
    count = len(first["diameter"])
    pool = RHO_WATER * 0.2 * 0.1 * 0.012 * G * 0.05
    beads = count * sphere_mass(500, 0.002) * G * 0.1026
    assert_bounded(case, log, 0.3, lambda t: pool + beads)
    heights = last["Points"][:, 1]
    assert np.all((heights > 0.09) & (heights < 0.11)), (heights.min(), heights.max())


# a particle faster than one cell per fluid step ---------------------------------------

def test_particle_crossing_ten_cells_per_step(foam, tmp_path):
    """Three glass beads of 1 mm thrown at 20 m/s along a channel of still air
    (cases/fluidizedBed's air; 0.2 x 0.02 x 0.02 m, 2 mm cells) at a fixed deltaT of
    1 ms: each crosses 10 cells per fluid step. Over 8 ms, bounded, and the beads fly
    as a bead in still air does: the distance is at most the drag-free v0 t and at
    least v0 t - a t^2 / 2, a the largest deceleration the drag model can give, Di
    Felice's (1994) at the full slip of 20 m/s (the slip only falls) and at the
    smallest void fraction of the run (its force grows as eps falls): some 90 m/s^2.
    Bound on the kinetic energy: the initial one plus the potential energy released by
    the fall (still air in a channel whose open end is at p 0 gives them none)."""
    case = fluidized_bed(tmp_path)
    write(case, "system/blockMeshDict", box_mesh((0.2, 0.02, 0.02), (100, 10, 10), FLUIDIZED_BED_PATCHES))
    beads = [(0.01, 0.01, z) for z in (0.005, 0.01, 0.015)]
    write(case, "constant/beads", "".join(f"{x} {y} {z} 0.001 20 0 0\n" for x, y, z in beads))
    write(case, "constant/demProperties", dem_properties(
        material(), "    thrown { type file; file \"constant/beads\"; material glass; }\n",
        extra="particleWalls (inlet outlet walls frontAndBack);\n"))
    control = os.path.join(case, "system", "controlDict")
    for key, value in (("endTime", "0.008"), ("deltaT", "0.001"), ("adjustTimeStep", "no"),
                       ("writeInterval", "0.004")):
        set_entry(control, key, value)
    set_functions(case, "")
    foam.restore0(case)
    path = os.path.join(case, "0", "U")
    with open(path) as handle:
        text = handle.read()
    write(case, "0/U", text.replace("uniform (0 1.2 0)", "uniform (0 0 0)"))
    foam.run(case, "blockMesh")
    log = foam.run(case, "demIsoFoam")

    mass = sphere_mass(RHO_GLASS, 0.001)
    stats = assert_bounded(case, log, 0.3, lambda t: 3 * mass * (0.5 * 20**2 + G * 0.0095))
    assert np.all(stats["particles"] == 3)
    first, last = last_particles(case)
    t = float(stats["time"][-1])
    deceleration = di_felice_force(20.0, 0.001, np.min(stats["epsMin"])) / mass
    distance = last["Points"][:, 0] - first["Points"][:, 0]
    assert np.all(distance <= 20 * t * (1 + 1e-9)), distance
    assert np.all(distance >= 20 * t - 0.5 * deceleration * t**2), (distance, 20 * t - 0.5 * deceleration * t**2)
