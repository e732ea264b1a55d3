#!/usr/bin/env bash
# Installs what building needs and builds cubist (Release) into build/: the targets given, or
# everything. Both README commands configure build/ here, the same way, so the second one builds
# only what the first left out. Warnings are errors: the commands are for Debian 12's GCC, on
# which the code is warning-free (a user's own configuration, with another compiler, only warns).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh build
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCUBIST_WERROR=ON >/dev/null
if [ $# -gt 0 ]; then
  targets=()
  for t in "$@"; do targets+=(--target "$t"); done
  cmake --build build -j"$(nproc)" "${targets[@]}"
else
  cmake --build build -j"$(nproc)"
fi
