#!/usr/bin/env bash
# Fuzz stage: installs clang and its libFuzzer (Debian 12 packages), builds the harnesses of
# tests/fuzz with ASan+UBSan in build-fuzz, and fuzzes each for RATSIM_FUZZ_SECONDS (default 20)
# from its seed corpus. Any crash, sanitizer report, hang or oversized allocation fails the run;
# the input is kept in build-fuzz/tests/fuzz/run/<harness>/artifacts/.
#   .ci/fuzz.sh                          the CI run
#   RATSIM_FUZZ_SECONDS=300 .ci/fuzz.sh  a longer search
set -euo pipefail
cd "$(dirname "$0")/.."

# The project's own libraries and headers, and clang with its libFuzzer runtime.
RATSIM_EXTRA_PACKAGES="clang-14 libclang-rt-14-dev" ./setup.sh --no-build

# -O1 -g1: a quicker build for a 20 s run; reports still give file and line.
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" \
  -DCMAKE_CXX_COMPILER=clang++-14 -DRATSIM_FUZZ=ON -DRATSIM_FUZZ_SECONDS="${RATSIM_FUZZ_SECONDS:-20}" \
  -DRATSIM_BUILD_TESTS=OFF -DRATSIM_BUILD_BENCHMARKS=OFF
cmake --build build-fuzz --target fuzz -j "$(nproc)"
ctest --test-dir build-fuzz -L fuzz --output-on-failure -j "$(nproc)"
