#!/usr/bin/env bash
# ctest `pip_install`: `pip install .` into a fresh venv, offline, as a Python user installs the
# package (Debian's setuptools, wheel, CMake and numpy; --system-site-packages for numpy and
# Dask), then the installed module, its stubs and cubist.batch are used from outside the tree.
set -euo pipefail
source_dir="$1"
python="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir "$work/src"
tar -C "$source_dir" --exclude=./build --exclude='./build-*' --exclude=./.git -cf - . | tar -C "$work/src" -xf -
"$python" -m venv --system-site-packages "$work/venv"
"$work/venv/bin/pip" install --quiet --no-build-isolation --no-index "$work/src"
cd "$work"
"$work/venv/bin/python" - "$work/venv" <<'PY'
import pathlib, sys
import cubist
import cubist.batch
where = pathlib.Path(cubist.__file__).resolve()
assert where.is_relative_to(pathlib.Path(sys.argv[1]).resolve()), where
assert (where.parent / "__init__.pyi").exists() and (where.parent / "py.typed").exists()
V, F = cubist.sample_mesh("sphere", 2)
U, stats = cubist.stylize(V, F)
assert stats["converged"] and U.shape == V.shape
print("installed cubist", cubist.__version__, "at", where.parent)
PY
"$work/venv/bin/cubist-batch" --help >/dev/null
