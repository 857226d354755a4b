"""docs/demProperties.md and the solver agree.

The reference is the solver itself, run on cases/particleDamBreak (meshed
once, stopped after one fluid step):
- every setting the solver prints at start-up ("DEM coupling settings" and
  "DEM particle settings") is an entry of the reference, and where the
  reference gives a default in backticks the solver prints that value when
  the entry is left out;
- for every entry the reference lists as a closed set of names ("one of"),
  an unknown name stops the solver with a list of valid choices equal to the
  reference's set;
- an unknown keyword at the top level and in each sub-dictionary stops the
  solver with a list of valid entries equal to the reference's entries there.
"""

import os
import re
import shutil

import pytest

from conftest import CASES, ROOT
from foam_case import copy_case, set_entry

REFERENCE = os.path.join(ROOT, "docs", "demProperties.md")

HEADER = """FoamFile
{
    version     2.0;
    format      ascii;
    class       dictionary;
    object      demProperties;
}
"""

MATERIALS = """materials
{
    glass { density 2500; youngsModulus 5e6; poissonRatio 0.25; restitution 0.9; friction 0.3; }
}
"""

BED = "type lattice; box (0.0005 0.0005 0.0005) (0.0595 0.0295 0.0115); diameter 0.002;"


def dem_properties(top="", bed=BED, materials=MATERIALS):
    """A demProperties with particles and only the required entries, plus `top`."""
    return HEADER + "coupling twoWay;\n" + top + "\n" + materials + f"particles {{ bed {{ {bed} }} }}\n"


def read_reference():
    """{entry: {"type", "default", "valid", ...}} from the tables of the reference."""
    entries = {}
    with open(REFERENCE) as handle:
        for line in handle:
            cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
            if len(cells) < 6 or not cells[0].startswith("`"):
                continue
            name = cells[0].strip("`")
            assert name not in entries, f"{REFERENCE}: entry {name} listed twice"
            entries[name] = {"type": cells[1], "default": cells[2], "valid": cells[3]}
    assert len(entries) > 20, f"{REFERENCE}: only {len(entries)} entries found"
    return entries


def choices(row):
    """The closed set of names of a row (`one of` `a`, `b`), or None."""
    if "one of" not in row["valid"]:
        return None
    return set(re.findall(r"`([^`]+)`", row["valid"].split("one of", 1)[1]))


def children(entries, prefix):
    """The keywords directly below `prefix` ("" = top level)."""
    found = set()
    for name in entries:
        if prefix and not name.startswith(prefix + "."):
            continue
        rest = name[len(prefix) + 1:] if prefix else name
        if "." not in rest:
            found.add(rest)
    return found


def listed_after(message, label):
    """The names the solver lists after `label:` (comma separated, or an OpenFOAM list N(a b))."""
    match = re.search(re.escape(label) + r"[^:\n]*:\s*(.*?)(?:\n\s*\n|\nfile:|\Z)", message, re.S)
    assert match, f"no '{label}' in the error:\n{message[:2000]}"
    text = match.group(1).strip()
    listed = re.match(r"\d*\s*\((.*?)\)", text, re.S)
    if listed:
        return set(listed.group(1).split())
    text = text.split("\n")[0].split(" (")[0]
    return {name.strip() for name in text.split(",") if name.strip()}


@pytest.fixture(scope="module")
def reference():
    return read_reference()


@pytest.fixture(scope="module")
def meshed_case(foam, tmp_path_factory):
    case = copy_case(os.path.join(CASES, "particleDamBreak"),
                     str(tmp_path_factory.mktemp("reference") / "particleDamBreak"))
    control = os.path.join(case, "system", "controlDict")
    # one fluid step: the settings are printed before it
    set_entry(control, "endTime", "0.0005")
    set_entry(control, "writeInterval", "1")
    foam.restore0(case)
    foam.run(case, "blockMesh")
    foam.run(case, "setFields")
    return case


@pytest.fixture
def run_with(foam, meshed_case, tmp_path):
    """Runs demIsoFoam on a copy of the meshed case with the given demProperties."""

    def run(text, expect_failure):
        case = str(tmp_path / f"case{len(os.listdir(tmp_path))}")
        shutil.copytree(meshed_case, case)
        with open(os.path.join(case, "constant", "demProperties"), "w") as handle:
            handle.write(text)
        log = foam.run(case, "demIsoFoam", expect_failure=expect_failure)
        if expect_failure:
            assert "FOAM FATAL" in log, log[-2000:]
            return log[log.index("FOAM FATAL"):]
        return log

    return run


def printed_settings(log, title, last=None):
    """The `    key value` lines of the settings block that starts with `title`, up to the line
    of `last` if given (the bridge's summary of the particles follows the particle settings)."""
    lines = log.splitlines()
    start = next((i for i, line in enumerate(lines) if line.startswith(title)), None)
    assert start is not None, f"no '{title}' block in the log:\n{log[:3000]}"
    settings = {}
    for line in lines[start + 1:]:
        match = re.match(r"^    (\w+)\s+(.*)$", line)
        if not match:
            break
        settings[match.group(1)] = match.group(2).strip()
        if match.group(1) == last:
            break
    assert settings, f"empty '{title}' block"
    assert last is None or last in settings, f"no '{last}' in the '{title}' block"
    return settings


def normalised(value):
    """A printed or documented value with OpenFOAM's list counts and spacing removed."""
    value = re.sub(r"\b\d+\(", "(", value.strip())
    value = value.replace("drag ", "", 1) if value.startswith("drag ") else value
    return " ".join(value.split())


def same_value(printed, documented):
    try:
        return float(printed) == pytest.approx(float(documented), rel=1e-12)
    except ValueError:
        return normalised(printed) == normalised(documented)


def test_printed_settings_are_documented_with_their_defaults(run_with, reference):
    log = run_with(dem_properties(), expect_failure=False)
    printed = printed_settings(log, "DEM coupling settings")
    printed.update(printed_settings(log, "DEM particle settings", last="overlapLimit"))
    missing = sorted(set(printed) - set(reference))
    assert not missing, f"printed at start-up but not in {REFERENCE}: {missing}"

    smoothing = re.fullmatch(r"\{ type (\w+); length ([^;]+); \}", printed.pop("smoothing"))
    assert smoothing, "smoothing is printed as { type ...; length ...; }"
    printed["smoothing.type"], printed["smoothing.length"] = smoothing.groups()

    compared = []
    for name, value in printed.items():
        default = re.match(r"^`([^`]+)`", reference[name]["default"])
        if default is None or name == "coupling":
            continue
        assert same_value(value, default.group(1)), (
            f"{name}: the solver's default is '{value}', {REFERENCE} says '{default.group(1)}'")
        compared.append(name)
    # the entries with a plain default that the solver prints
    assert {"voidFractionModel", "voidFractionMin", "interpolation", "demTimeStepFraction",
            "smoothing.type", "smoothing.length", "normalModel", "tangentialModel",
            "rollingModel", "dragModel", "forces", "initialOverlapTolerance",
            "overlapLimit"} <= set(compared), compared


def bad_name_input(name):
    """demProperties text with the unknown name `notAName` for the entry `name`."""
    if name == "coupling":
        return HEADER + "coupling notAName;\n" + MATERIALS + f"particles {{ bed {{ {BED} }} }}\n"
    if name == "smoothing.type":
        return dem_properties("smoothing { type notAName; }")
    if name == "forces":
        return dem_properties("forces (notAName);")
    if name == "particles.<fill>.type":
        return dem_properties(bed=BED.replace("type lattice;", "type notAName;"))
    if name == "particles.<fill>.distribution.type":
        return dem_properties(bed=BED.replace(
            "diameter 0.002;", "distribution { type notAName; min 0.001; max 0.002; }"))
    assert "." not in name, f"no bad input written for {name}"
    return dem_properties(f"{name} notAName;")


def choice_entries():
    return sorted(name for name, row in read_reference().items() if choices(row))


@pytest.mark.parametrize("name", choice_entries())
def test_valid_choices_are_the_documented_ones(run_with, reference, name):
    message = run_with(bad_name_input(name), expect_failure=True)
    assert "notAName" in message, message[:2000]
    valid = listed_after(message, "Valid choices")
    assert valid == choices(reference[name]), (
        f"{name}: the solver accepts {sorted(valid)}, {REFERENCE} lists "
        f"{sorted(choices(reference[name]))}")


UNKNOWN_KEYWORD = {
    "": lambda: dem_properties("notAnEntry 1;"),
    "smoothing": lambda: dem_properties("smoothing { type none; notAnEntry 1; }"),
    "materials.<name>": lambda: dem_properties(materials=MATERIALS.replace("friction 0.3;", "friction 0.3; notAnEntry 1;")),
    "particles.<fill>": lambda: dem_properties(bed=BED + " notAnEntry 1;"),
    "particles.<fill>.distribution": lambda: dem_properties(bed=BED.replace(
        "diameter 0.002;", "distribution { type uniform; min 0.001; max 0.002; notAnEntry 1; }")),
}


@pytest.mark.parametrize("prefix", sorted(UNKNOWN_KEYWORD), ids=lambda p: p or "top")
def test_valid_entries_are_the_documented_ones(run_with, reference, prefix):
    message = run_with(UNKNOWN_KEYWORD[prefix](), expect_failure=True)
    assert "notAnEntry" in message, message[:2000]
    valid = listed_after(message, "Valid entries")
    assert valid == children(reference, prefix), (
        f"'{prefix or 'top level'}': the solver accepts {sorted(valid)}, {REFERENCE} lists "
        f"{sorted(children(reference, prefix))}")
