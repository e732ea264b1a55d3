#!/usr/bin/env bash
# ctest `blender`: the add-on, installed from ZIP into a throwaway user folder, tested in a real
# Blender with a window on a virtual display (undo and the modal operator need one). Skips
# (exit 77) where Blender is missing; under CI=true that is a failure.
set -euo pipefail
zip="$1"
here="$(cd "$(dirname "$0")" && pwd)"
if ! command -v blender >/dev/null; then
  if [ "${CI:-}" = true ]; then
    echo "blender: not installed (tools/setup.sh installs Debian's blender)"
    exit 1
  fi
  echo "SKIP: blender is not installed, so the add-on is not tested (tools/setup.sh installs it)"
  exit 77
fi
user="$(mktemp -d)"
trap 'rm -rf "$user"' EXIT
BLENDER_USER_SCRIPTS="$user/scripts" BLENDER_USER_CONFIG="$user/config" TMPDIR="$user" \
  timeout 600 xvfb-run -a blender --factory-startup --enable-event-simulate \
  --python "$here/test_addon.py" -- "$zip"
