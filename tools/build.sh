#!/usr/bin/env bash
# Installs what is missing and builds cubist (Release) into build/. Used by the README's commands.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCUBIST_WERROR=OFF >/dev/null
cmake --build build -j"$(nproc)"
