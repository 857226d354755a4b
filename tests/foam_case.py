"""Small helpers for the case tests: an OpenFOAM ascii field reader, case
copying and solver runs. Only numpy is needed.

The reader handles what the solvers write with `writeFormat ascii`:
`internalField uniform <v>` or `nonuniform List<scalar|vector> N ( ... )`.
"""

import os
import re
import shutil
import subprocess

import numpy as np

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def read_internal_field(path, n_cells=None):
    """The cell values of an ascii volScalarField/volVectorField file.

    Returns an array of shape (n,) for scalars and (n, 3) for vectors. A
    uniform field needs n_cells to be expanded.
    """
    with open(path) as handle:
        text = handle.read()
    match = re.search(r"internalField\s+(uniform|nonuniform)", text)
    if match is None:
        raise ValueError(f"{path}: no internalField entry")
    rest = text[match.end():]
    if match.group(1) == "uniform":
        value = rest.split(";", 1)[0].strip()
        if value.startswith("("):
            numbers = [float(x) for x in re.findall(_NUMBER, value)]
            if n_cells is None:
                raise ValueError(f"{path}: uniform field, pass n_cells")
            return np.tile(np.array(numbers), (n_cells, 1))
        if n_cells is None:
            raise ValueError(f"{path}: uniform field, pass n_cells")
        return np.full(n_cells, float(value))
    header = re.match(r"\s*List<(\w+)>\s*(\d+)\s*\(", rest)
    if header is None:
        raise ValueError(f"{path}: cannot parse the nonuniform list header")
    kind, count = header.group(1), int(header.group(2))
    body = rest[header.end():]
    if kind == "scalar":
        end = body.index(")")
        values = np.array(body[:end].split(), dtype=float)
        shape = (count,)
    elif kind == "vector":
        end = body.index(")\n;") if ")\n;" in body else body.rindex(")")
        values = np.array(re.findall(_NUMBER, body[:end]), dtype=float)
        shape = (count, 3)
    else:
        raise ValueError(f"{path}: unsupported list type {kind}")
    if values.size != int(np.prod(shape)):
        raise ValueError(
            f"{path}: expected {np.prod(shape)} numbers, read {values.size}"
        )
    return values.reshape(shape)


def time_dirs(case):
    """Time directories of a case (numeric names), sorted by value, 0 excluded."""
    found = []
    for name in os.listdir(case):
        try:
            value = float(name)
        except ValueError:
            continue
        if value > 0 and os.path.isdir(os.path.join(case, name)):
            found.append((value, name))
    return [name for _, name in sorted(found)]


def replace_once(path, old, new):
    """Replaces the first `old` in the file `path` by `new`; `old` must be there."""
    with open(path) as handle:
        text = handle.read()
    assert old in text, f"{old!r} not in {path}"
    with open(path, "w") as handle:
        handle.write(text.replace(old, new, 1))


def set_entry(path, key, value):
    """Replace (or append) the top-level `key value;` entry of a dictionary file."""
    with open(path) as handle:
        text = handle.read()
    pattern = re.compile(rf"^(\s*){re.escape(key)}\s+[^;]*;", re.MULTILINE)
    if pattern.search(text):
        text = pattern.sub(lambda m: f"{m.group(1)}{key} {value};", text, count=1)
    else:
        text += f"\n{key} {value};\n"
    with open(path, "w") as handle:
        handle.write(text)


def close_atmosphere(case, patch="atmosphere"):
    """Makes the open top `patch` of a restored two-phase case (0/U, 0/p_rgh,
    0/alpha.water) a closed wall, and fixes the pressure level the closed box
    then needs (pRefCell 0, pRefValue 0 in PIMPLE). An open top with water near
    it lets a pool on a coarse 3-D mesh start moving by itself."""
    for field, condition in (("U", "type noSlip;"),
                             ("p_rgh", "type fixedFluxPressure; value uniform 0;"),
                             ("alpha.water", "type zeroGradient;")):
        path = os.path.join(case, "0", field)
        with open(path) as handle:
            text = handle.read()
        text, count = re.subn(patch + r"\s*\{[^}]*\}", patch + " { " + condition + " }", text)
        assert count == 1, f"{path}: no patch {patch}"
        with open(path, "w") as handle:
            handle.write(text)
    solution = os.path.join(case, "system", "fvSolution")
    with open(solution) as handle:
        text = handle.read()
    with open(solution, "w") as handle:
        handle.write(re.sub(r"(PIMPLE\s*\{)", r"\1\n    pRefCell 0;\n    pRefValue 0;", text))


def committed_files(case):
    """The files git tracks under `case`, relative to it, or None when `case`
    is not in a git checkout (an unpacked release, say)."""
    try:
        listing = subprocess.run(
            ["git", "-C", case, "ls-files", "-z", "--full-name", "--", "."],
            capture_output=True,
            check=True,
        ).stdout.decode()
        top = subprocess.run(
            ["git", "-C", case, "rev-parse", "--show-toplevel"],
            capture_output=True,
            check=True,
            text=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    here = os.path.realpath(case)
    return [os.path.relpath(os.path.join(top, name), here)
            for name in listing.split("\0") if name]


def copy_case(source, destination):
    """Copy a case as it is committed, whatever has been run in it.

    In a git checkout that is the files git tracks under `source` (their
    working-tree content, so an edited dictionary is used as edited); results,
    logs and anything else a run leaves are not copied. Outside git the whole
    directory is copied and the copy is cleaned with the case's own Allclean.
    """
    source = os.path.abspath(source)
    files = committed_files(source)
    if files:
        missing = [name for name in files if not os.path.lexists(os.path.join(source, name))]
        if missing:
            raise RuntimeError(
                f"{source}: committed files missing from the working tree: "
                + ", ".join(missing[:5])
                + " (restore them with `git checkout -- .` in the case)"
            )
        os.makedirs(destination)
        for name in files:
            target = os.path.join(destination, name)
            os.makedirs(os.path.dirname(target), exist_ok=True)
            shutil.copy2(os.path.join(source, name), target)
        return destination
    allclean = os.path.join(source, "Allclean")
    if not os.path.isfile(allclean):
        raise RuntimeError(
            f"{source}: no committed files (git ls-files lists none) and no Allclean "
            "to clean a copy with; commit the case or give it an Allclean"
        )
    shutil.copytree(source, destination, symlinks=True)
    env = dict(os.environ)
    if not env.get("WM_PROJECT_DIR"):
        env["WM_PROJECT_DIR"] = _openfoam_dir()
    subprocess.run([os.path.join(destination, "Allclean")], env=env, check=True,
                   stdout=subprocess.DEVNULL)
    return destination


def _openfoam_dir():
    """WM_PROJECT_DIR from build/env.sh, for a case's Allclean (CleanFunctions)."""
    env_script = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                              "build", "env.sh")
    return subprocess.run(
        ["bash", "-c", f". '{env_script}' >/dev/null 2>&1 && printf %s \"$WM_PROJECT_DIR\""],
        capture_output=True, check=True, text=True,
    ).stdout


def liquid_volume_lines(log_text):
    """(sum(eps alpha V), min alpha, max alpha) for each time step, from
    demIsoFoam's log line `Liquid volume sum(voidfraction*alpha*V) = ...`."""
    rows = re.findall(
        rf"Liquid volume sum\(voidfraction\*alpha\*V\) = ({_NUMBER})"
        rf"\s+min\(alpha\) = ({_NUMBER})\s+max\(alpha\) = ({_NUMBER})",
        log_text,
    )
    return np.array(rows, dtype=float).reshape(-1, 3)
