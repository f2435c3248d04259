#!/usr/bin/env bash
# Sanitiser jobs: the `unit` label under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan),
# and the tests whose work runs on our threads under ThreadSanitizer (build-tsan, label `tsan`,
# only the targets those tests need). Every phase runs and prints its time; the exit status is
# non-zero if any phase failed.
set -uo pipefail
cd "$(dirname "$0")/.."

./setup.sh --no-build || exit 1

# -O1 keeps the instrumented tests fast; -g1 (line tables) names file:line in the reports and
# builds faster than full debug info; Debug keeps assertions.
# Only the unit tests run here, so the Python module and the browser and MCAP test set-ups stay out.
common=(-G Ninja -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1"
        -DRATSIM_BUILD_BENCHMARKS=OFF -DRATSIM_PYTHON=OFF -DRATSIM_BROWSER_TESTS=OFF
        -DRATSIM_MCAP_TESTS=OFF)
# A UBSan report is already fatal (-fno-sanitize-recover); print where it happened.
export UBSAN_OPTIONS=print_stacktrace=1

failed=()
phase() {
  local name=$1 start=$SECONDS
  shift
  echo "sanitizers: == $name"
  "$@" || failed+=("$name")
  echo "sanitizers: == $name: $((SECONDS - start)) s"
}

total=$SECONDS
phase "asan configure" cmake -S . -B build-asan "${common[@]}" -DRATSIM_SANITIZE=ON -DRATSIM_TSAN=OFF
phase "asan build" cmake --build build-asan -j2 --target unit_tests
phase "asan unit tests" ctest --test-dir build-asan -L unit -j2 --output-on-failure
phase "tsan configure" cmake -S . -B build-tsan "${common[@]}" -DRATSIM_TSAN=ON -DRATSIM_SANITIZE=OFF
phase "tsan build" cmake --build build-tsan -j2 --target tsan_tests
phase "tsan tests" ctest --test-dir build-tsan -L tsan -j2 --output-on-failure
echo "sanitizers: total $((SECONDS - total)) s"

if [ ${#failed[@]} -gt 0 ]; then
  printf 'sanitizers: FAILED: %s\n' "${failed[@]}"
  exit 1
fi
echo "sanitizers: all passed"
