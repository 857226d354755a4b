"""Bad input stops demIsoFoam with a FatalError that names the file, the
entry and what is valid; good input prints every setting in
effect, defaults included.

Reference: the valid ranges and choices stated in the solver
(createVoidfraction.H, createInterface.H, demProperties/demProperties.H).
Case: cases/porousBox, meshed once; each test changes one thing.
"""

import os
import re
import shutil

import pytest

from conftest import CASES
from foam_case import copy_case, replace_once

DEM_PROPERTIES_HEADER = """FoamFile
{
    version     2.0;
    format      ascii;
    class       dictionary;
    object      demProperties;
}
"""


@pytest.fixture(scope="module")
def meshed_case(foam, tmp_path_factory):
    case = copy_case(os.path.join(CASES, "porousBox"),
                     str(tmp_path_factory.mktemp("bad_input") / "porousBox"))
    foam.restore0(case)
    foam.run(case, "blockMesh")
    foam.run(case, "setFields")
    return case


@pytest.fixture
def case(meshed_case, tmp_path):
    destination = str(tmp_path / "case")
    shutil.copytree(meshed_case, destination)
    return destination


def write_dem_properties(case, body):
    with open(os.path.join(case, "constant", "demProperties"), "w") as handle:
        handle.write(DEM_PROPERTIES_HEADER + body)


def fatal_message(log):
    assert "FOAM FATAL" in log, log[-2000:]
    return log[log.index("FOAM FATAL"):]


@pytest.mark.parametrize("bad_value", ["0", "-0.2", "1.5"])
def test_voidfraction_out_of_range(foam, case, bad_value):
    path = os.path.join(case, "0", "voidfraction")
    with open(path) as handle:
        text = handle.read()
    # setFields wrote a nonuniform list with 0.45 in the block: spoil one value
    assert re.search(r"^0\.45$", text, re.MULTILINE)
    text = re.sub(r"^0\.45$", bad_value, text, count=1, flags=re.MULTILINE)
    with open(path, "w") as handle:
        handle.write(text)

    message = fatal_message(foam.run(case, "demIsoFoam", expect_failure=True))
    assert "0/voidfraction" in message
    assert "entry internalField: cell" in message
    assert f"has voidfraction {float(bad_value):g}" in message
    assert "valid range (0, 1]" in message


def test_unknown_interface_method(foam, case):
    replace_once(os.path.join(case, "system", "fvSolution"),
         "interfaceMethod isoAdvector;", "interfaceMethod isoAdvection;")
    message = fatal_message(foam.run(case, "demIsoFoam", expect_failure=True))
    assert "system/fvSolution" in message
    assert "entry 'interfaceMethod'" in message
    assert "'isoAdvection'" in message
    assert "Valid choices: isoAdvector, MULES" in message


def test_missing_coupling_entry(foam, case):
    write_dem_properties(case, "voidFractionModel centre;\n")
    message = fatal_message(foam.run(case, "demIsoFoam", expect_failure=True))
    assert "constant/demProperties: missing entry 'coupling'" in message
    assert "Valid choices: off, oneWay, twoWay" in message


def test_misspelt_entry(foam, case):
    write_dem_properties(case, "coupling off;\nvoidFractionModle divided;\n")
    message = fatal_message(foam.run(case, "demIsoFoam", expect_failure=True))
    assert "constant/demProperties: unknown entry 'voidFractionModle'" in message
    assert ("Valid entries: coupling, voidFractionModel, voidFractionMin, "
            "smoothing, demTimeStepFraction, interpolation, particles") in message


@pytest.mark.parametrize(
    "body, entry, valid",
    [
        ("coupling twoway;\n", "'coupling' is 'twoway'", "Valid choices: off, oneWay, twoWay"),
        ("coupling off;\nvoidFractionModel satellite;\n", "'voidFractionModel' is 'satellite'",
         "Valid choices: centre, divided"),
        ("coupling off;\ninterpolation cellpoint;\n", "'interpolation' is 'cellpoint'",
         "Valid choices: mappingWeights, cell, inverseDistance, cellPoint"),
        ("coupling off;\nsmoothing { type gaussian; }\n", "'type' is 'gaussian'",
         "Valid choices: none, diffusion"),
        ("coupling off;\nsmoothing { type diffusion; lenght 0.01; }\n", "unknown entry 'lenght'",
         "Valid entries: type, length"),
        ("coupling off;\nsmoothing { type diffusion; }\n", "missing entry 'length'",
         "Valid: the smoothing length lambda in m, > 0"),
        ("coupling off;\nvoidFractionMin 1.2;\n", "'voidFractionMin' is 1.2",
         "Valid: 0 < voidFractionMin < 1"),
        ("coupling off;\ndemTimeStepFraction 0.8;\n", "'demTimeStepFraction' is 0.8",
         "Valid: 0 < demTimeStepFraction <= 0.5"),
        ("coupling off;\ndragAveragingRadius 0.2;\n", "'dragAveragingRadius' is 0.2",
         "Valid: 0 (the void fraction of the particle's own cells) or 0.5 to 20"),
        ("coupling off;\nparticleWriteInterval 0;\n", "'particleWriteInterval' is 0",
         "Valid: the particle output interval in s of simulated time, > 0 (leave the entry "
         "out to write the particles at the fluid's write times)"),
        ("coupling off;\nparticleWriteInterval -0.01;\n", "'particleWriteInterval' is -0.01",
         "Valid: the particle output interval in s of simulated time, > 0"),
    ],
    ids=["coupling", "voidFractionModel", "interpolation", "smoothing-type", "smoothing-keyword",
         "smoothing-length", "voidFractionMin", "demTimeStepFraction", "dragAveragingRadius",
         "particleWriteInterval-zero", "particleWriteInterval-negative"],
)
def test_unknown_choice_or_range(foam, case, body, entry, valid):
    write_dem_properties(case, body)
    message = fatal_message(foam.run(case, "demIsoFoam", expect_failure=True))
    assert "constant/demProperties" in message
    assert entry in message
    assert valid in message


PARTICLES = """materials
{
    glass { density 2500; youngsModulus 5e6; poissonRatio 0.25; restitution 0.9; friction 0.3; }
}
particles { bed { type lattice; box (0.01 0.01 0) (0.05 0.05 0.01); diameter 0.004; } }
"""


@pytest.mark.parametrize(
    "body, entry, valid",
    [
        ("overlapLimit 0;\n", "'overlapLimit' is 0", "Valid: 0 < overlapLimit <= 1"),
        ("overlapLimit 1.5;\n", "'overlapLimit' is 1.5", "Valid: 0 < overlapLimit <= 1"),
        ("initialOverlapTolerance -0.01;\n", "'initialOverlapTolerance' is -0.01",
         "Valid: 0 <= initialOverlapTolerance < 1"),
        ("initialOverlapTolerance 1;\n", "'initialOverlapTolerance' is 1",
         "Valid: 0 <= initialOverlapTolerance < 1"),
    ],
    ids=["overlapLimit-zero", "overlapLimit-above-one", "initialOverlapTolerance-negative",
         "initialOverlapTolerance-one"],
)
def test_overlap_settings_out_of_range(foam, case, body, entry, valid):
    write_dem_properties(case, "coupling off;\n" + body + PARTICLES)
    message = fatal_message(foam.run(case, "demIsoFoam", expect_failure=True))
    assert "constant/demProperties" in message
    assert entry in message
    assert valid in message


def test_settings_in_effect_are_printed(foam, case):
    """Only `coupling` given: every other setting shows its default."""
    write_dem_properties(case, "coupling off;\n")
    control = os.path.join(case, "system", "controlDict")
    replace_once(control, "endTime         0.5;", "endTime         0.002;")
    log = foam.run(case, "demIsoFoam")
    for line in [
        "DEM coupling settings (constant/demProperties):",
        "coupling             off",
        "voidFractionModel    divided",
        "voidFractionMin      0.3",
        "interpolation        mappingWeights",
        "smoothing            { type none; length 0; }",
        "demTimeStepFraction  0.2",
        "particleWriteInterval (the fluid's write times)",
        "Interface capturing: isoAdvector",
        "voidfraction: read from file, min 0.45, max 1",
    ]:
        assert line in log, line
