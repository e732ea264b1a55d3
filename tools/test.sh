#!/usr/bin/env bash
# The README's second command: install, build, run every test suite; then the same suites built
# with AddressSanitizer and UndefinedBehaviorSanitizer, and every fuzzer for CUBIST_FUZZ_SECONDS
# (default 60) each. CUBIST_QUICK_TEST=1 stops after the first part.
set -euo pipefail
cd "$(dirname "$0")/.."
# build/ as tools/build.sh configures it for the sample, so nothing built there is built again.
tools/setup.sh test
tools/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
[ "${CUBIST_QUICK_TEST:-0}" = 1 ] && exit 0

echo "test: the suites again under ASan and UBSan (build-asan/)"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCUBIST_SANITIZE=ON -DCUBIST_PYTHON=OFF >/dev/null
cmake --build build-asan -j"$(nproc)"
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --test-dir build-asan --output-on-failure -j"$(nproc)"

echo "test: fuzzing every reader"
tools/fuzz.sh "${CUBIST_FUZZ_SECONDS:-60}"
