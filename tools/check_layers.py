#!/usr/bin/env python3
"""Checks that src/'s folders keep their layers: solver/ and io/ may include geometry/ and util/,
geometry/ only util/, util/ nothing of src/; every src/ include names its folder; no file sits
in src/ itself. Prints each breach with its file and line and exits 1 when there is one."""
import pathlib
import re
import sys

ALLOWED = {
    "util": {"util"},
    "geometry": {"geometry", "util"},
    "io": {"io", "geometry", "util"},
    "solver": {"solver", "geometry", "util"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def main(root: pathlib.Path) -> int:
    src = root / "src"
    breaches = []
    for path in sorted(src.rglob("*")):
        if not path.is_file() or path.suffix not in {".h", ".cpp"}:
            continue
        relative = path.relative_to(src)
        if len(relative.parts) != 2 or relative.parts[0] not in ALLOWED:
            breaches.append(f"{path}: outside the layer folders {sorted(ALLOWED)}")
            continue
        layer = relative.parts[0]
        for number, line in enumerate(path.read_text().splitlines(), 1):
            match = INCLUDE.match(line)
            if not match or match.group(1).startswith("cubist/"):
                continue
            target = match.group(1).split("/")
            if len(target) != 2 or not (src / match.group(1)).is_file():
                breaches.append(f"{path}:{number}: include \"{match.group(1)}\" names no src/ folder and file")
            elif target[0] not in ALLOWED[layer]:
                breaches.append(f"{path}:{number}: {layer}/ includes {target[0]}/ "
                                f"(allowed: {', '.join(sorted(ALLOWED[layer]))})")
    for breach in breaches:
        print(breach)
    if not breaches:
        print(f"src/ layers hold: {sum(1 for p in src.rglob('*') if p.is_file())} files checked")
    return 1 if breaches else 0


if __name__ == "__main__":
    sys.exit(main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent)))
