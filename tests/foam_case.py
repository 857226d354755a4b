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


def copy_case(source, destination):
    """Copy a case directory, leaving out time directories other than 0/0.orig and logs."""
    def ignore(directory, names):
        skipped = []
        for name in names:
            if name.startswith("log.") or name.startswith("processor"):
                skipped.append(name)
                continue
            try:
                if float(name) > 0 and directory == source:
                    skipped.append(name)
            except ValueError:
                pass
        return skipped

    shutil.copytree(source, destination, ignore=ignore)
    return destination


def liquid_volume_lines(log_text):
    """(sum(eps alpha V), min alpha, max alpha) for each time step, from
    demIsoFoam's log line `Liquid volume sum(voidfraction*alpha*V) = ...`."""
    rows = re.findall(
        rf"Liquid volume sum\(voidfraction\*alpha\*V\) = ({_NUMBER})"
        rf"\s+min\(alpha\) = ({_NUMBER})\s+max\(alpha\) = ({_NUMBER})",
        log_text,
    )
    return np.array(rows, dtype=float).reshape(-1, 3)
