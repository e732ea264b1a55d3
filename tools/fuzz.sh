#!/usr/bin/env bash
# Builds the libFuzzer harnesses (fuzz/) with clang-15, ASan and UBSan into build-fuzz/, replays
# the kept regression inputs (tests/fuzz_regressions/<harness>/), then fuzzes each harness for
# SECONDS (default 60) on a corpus seeded from cubist's own sample meshes, as many at once as
# there are cores. A crash stops it with the input kept in build-fuzz/artifacts/: add that file
# to tests/fuzz_regressions/<harness>/ once it is fixed.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
tools/setup.sh test
cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang-15 -DCMAKE_CXX_COMPILER=clang++-15 -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCUBIST_FUZZ=ON -DCUBIST_VULKAN=OFF -DCUBIST_TESTS=OFF -DCUBIST_PYTHON=OFF >/dev/null
# Every harness fuzz/CMakeLists.txt makes (a reader per mesh format of the registry, and more).
mapfile -t harnesses < <(cmake --build build-fuzz --target help | sed -n 's/^\.\.\. fuzz_\([a-z_]*\)$/\1/p' | grep -vx seeds)
cmake --build build-fuzz -j"$(nproc)" --target fuzz_seeds "${harnesses[@]/#/fuzz_}"
build-fuzz/fuzz/fuzz_seeds build-fuzz/corpus
mkdir -p build-fuzz/artifacts build-fuzz/logs
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

for h in "${harnesses[@]}"; do
  regressions=(tests/fuzz_regressions/"$h"/*)
  if [ -e "${regressions[0]}" ]; then
    build-fuzz/fuzz/fuzz_"$h" "${regressions[@]}" >build-fuzz/logs/regressions_"$h".log 2>&1 ||
      { tail -30 build-fuzz/logs/regressions_"$h".log; echo "fuzz: $h fails on a kept regression input"; exit 1; }
    echo "fuzz: $h: ${#regressions[@]} regression inputs pass"
  fi
done

run() {  # one harness for $seconds; its log under build-fuzz/logs
  local h="$1" options=()
  case "$h" in glb | gltf) options=(-dict=fuzz/gltf.dict) ;; esac
  mkdir -p build-fuzz/corpus/"$h"
  if build-fuzz/fuzz/fuzz_"$h" "${options[@]}" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
       -artifact_prefix=build-fuzz/artifacts/"$h"- build-fuzz/corpus/"$h" >build-fuzz/logs/"$h".log 2>&1; then
    echo "fuzz: $h: $(grep -o 'Done [0-9]* runs in [0-9]* second(s)' build-fuzz/logs/"$h".log), nothing found"
  else
    tail -40 build-fuzz/logs/"$h".log
    echo "fuzz: $h FOUND A FAILURE: input in build-fuzz/artifacts/$h-*"
    return 1
  fi
}
status=0
jobs_at_once="$(nproc)"
for h in "${harnesses[@]}"; do
  run "$h" &
  while [ "$(jobs -rp | wc -l)" -ge "$jobs_at_once" ]; do wait -n || status=1; done
done
while [ "$(jobs -rp | wc -l)" -gt 0 ]; do wait -n || status=1; done
exit "$status"
