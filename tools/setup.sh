#!/usr/bin/env bash
# Installs the Debian 12 packages cubist builds and tests with. Checks first and installs only
# what is missing, so it is cheap to run before every build.
set -euo pipefail

# `setup.sh` (or `setup.sh build`): what configuring and building everything takes, and running
# cubist; `setup.sh test`: that and what the test suites, the sanitizer stage and the fuzzers run.
profile="${1:-build}"
case "$profile" in build | test) ;; *) echo "setup: expected build or test, got '$profile'" >&2; exit 2 ;; esac

packages=(
  build-essential cmake pkg-config
  libeigen3-dev       # dense and sparse linear algebra, sparse Cholesky
  libmetis-dev        # nested-dissection ordering of large factorisations
  libmeshoptimizer-dev  # mesh simplification for the coarse-to-fine solve
  libtinygltf-dev     # glTF 2.0 (.gltf, .glb) in and out
  doctest-dev         # unit tests (configured with everything else)
  libcli11-dev        # command-line parsing
  nlohmann-json3-dev  # --stats and `cubist energy` JSON
  libpng-dev          # cubist render
  libvulkan-dev libvulkan-volk-dev glslang-tools  # the Vulkan compute path
  libglfw3-dev        # the cubist preview window (optional: without it the rest builds)
  pybind11-dev python3-dev python3-numpy  # the Python module
)
if [ "$profile" = test ]; then
  packages+=(
    mesa-vulkan-drivers vulkan-validationlayers     # lavapipe and the validation layer, for tests
    xvfb xauth          # a virtual X display for the preview's tests (xvfb-run)
    python3-matplotlib  # tools/plot_convergence.py, with Debian's /usr/bin/python3
    python3-pytest      # the Python module's tests
    blender             # the Blender add-on's tests (Debian's blender runs the system Python 3.11)
    python3-distributed python3-tqdm  # cubist.batch (Dask) and its progress bar
    python3-venv python3-setuptools python3-wheel  # `pip install .` of the Python package, tested in a venv
    clang-15 libomp-15-dev  # tools/fuzz.sh: libFuzzer harnesses with ASan and UBSan (clang-14 lacks <source_location>)
  )
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all packages for $profile present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
