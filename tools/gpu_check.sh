#!/usr/bin/env bash
# The GPU check, for a session lent a device machine (one GPU, 16 cores; /work/.library/device).
# One script, about 6 minutes there. Build here first (tools/build.sh); then run it there with
# build/ carried, and the Vulkan loader unpacked as the device README says:
#   tools/gpu_check.sh OUT
# It lists the Vulkan devices, runs the GPU suites on the best device (the GPU, not lavapipe:
# they hold the float path to the CPU's), times the local step on the GPU against the CPU on
# generated meshes of 160k, 643k and 2.5M vertices, and the CPU's iteration (local step and
# solve) at 643k on 1, 2, 4, 8 and 16 threads. Each step's whole output goes to OUT/STEP.log, its tail to stdout. It needs no
# ../shared: every mesh is generated.
set -uo pipefail
cd "$(dirname "$0")/.."
out="${1:-build/gpu_check}"
mkdir -p "$out"
exe=build/cubist
[ -x "$exe" ] || { echo "gpu_check: no build/cubist: run tools/build.sh here and carry build/" >&2; exit 2; }

# The test binaries name the tree they were built in (the command, the regression inputs): where
# this copy lives elsewhere, that path leads here.
built_in=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' build/CMakeCache.txt)
if [ -n "$built_in" ] && [ ! -e "$built_in" ]; then
  mkdir -p "$(dirname "$built_in")" && ln -s "$PWD" "$built_in" || echo "gpu_check: cannot link $built_in here"
fi

step() {  # NAME SECONDS COMMAND...: run it under a time limit, keep its log
  local name="$1" limit="$2" rc
  shift 2
  echo "== $name"
  timeout "$limit" "$@" >"$out/$name.log" 2>&1
  rc=$?
  tail -n 20 "$out/$name.log"
  echo "== $name: exit $rc"
}

# The median local step and solve of a run's --stats, and its backend.
medians() {
  python3 - "$1" <<'EOF'
import json, statistics, sys
stats = json.load(open(sys.argv[1]))
it = stats["history"]
print(f'{stats.get("backend", "?")}: {len(it)} iterations, local {statistics.median(r["local_ms"] for r in it):.2f} ms,'
      f' transfer {statistics.median(r["transfer_ms"] for r in it):.2f} ms, global {statistics.median(r["global_ms"] for r in it):.2f} ms')
EOF
}

step devices 60 "$exe" devices
for suite in vulkan vulkan_admm vulkan_render; do
  step "suite_$suite" 240 "build/tests/test_$suite"
done
run() {  # NAME MESH ARGUMENTS...: ten plain iterations (each a full local step), their medians
  local name="$1" mesh="$2"
  shift 2
  step "$name" 300 "$exe" stylize "$mesh" -o "$out/out.ply" --plain --max-iters 10 --tol 0 \
    --stats "$out/$name.json" -q "$@"
  [ -s "$out/$name.json" ] && medians "$out/$name.json"
}

# CUBIST_GPU_CHECK_SIZES and CUBIST_GPU_CHECK_THREADS_AT: other sizes, for a try on a small machine.
threads_at="${CUBIST_GPU_CHECK_THREADS_AT:-643000}"
for vertices in ${CUBIST_GPU_CHECK_SIZES:-160000 643000 2500000}; do
  mesh="$out/bumpy_$vertices.ply"
  step "generate_$vertices" 120 "$exe" generate bumpy --vertices "$vertices" -q -o "$mesh"
  run "cpu_$vertices" "$mesh" --backend cpu
  run "vulkan_$vertices" "$mesh" --backend vulkan
  if [ "$vertices" = "$threads_at" ]; then  # the CPU's whole iteration on 1 to 16 threads
    for threads in 1 2 4 8 16; do run "threads_$threads" "$mesh" --backend cpu --threads "$threads"; done
  fi
  rm -f "$mesh" "$out/out.ply"
done
echo "gpu_check: logs in $out"
