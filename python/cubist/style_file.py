"""Style files as `cubist stylize --style FILE` reads them, for Python callers (cubist.batch, the
Blender add-on): one 'x y z [distance]' line per pair of opposite faces, # comments."""

import numpy as np

from ._cubist import InputError


def read_style(path):
    """(directions, distances), as stylize(style=...) takes a polyhedron; InputError naming the
    file and line of a problem."""
    directions, distances = [], []
    try:
        with open(path, encoding="utf-8") as lines:
            text = lines.read().splitlines()
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"{path}: {getattr(error, 'strerror', None) or error}") from None
    for number, line in enumerate(text, 1):
        fields = line.split("#", 1)[0].split()
        if not fields:
            continue
        if len(fields) not in (3, 4):
            raise InputError(f"{path}:{number}: expected 'x y z' or 'x y z distance', got {len(fields)} fields")
        try:
            values = [float(f) for f in fields]
        except ValueError:
            raise InputError(f"{path}:{number}: not a number in '{line.strip()}'") from None
        directions.append(values[:3])
        distances.append(values[3] if len(values) == 4 else 1.0)
    return np.array(directions, dtype=np.float64).reshape(-1, 3), distances
