#!/usr/bin/env bash
# The README's first command: install, build, generate cubist's own sample mesh and cubify it.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/build.sh cubist  # only what it runs
build/cubist generate blob --detail 5 -o build/sample_blob.obj
build/cubist stylize build/sample_blob.obj -o build/sample_blob_cubic.obj --stats build/sample_blob_cubic.json
echo "result: $(pwd)/build/sample_blob_cubic.obj (statistics in build/sample_blob_cubic.json)"
