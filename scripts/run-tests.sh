#!/usr/bin/env bash
# Installs the dependencies, builds everything and runs every test: the unit, property, golden,
# closed-loop and end-to-end tests (CTest), then the libFuzzer target for a bounded time under
# ASan+UBSan. This is what CI runs (.ci/run).
#
# Two build types, both with warnings as errors: RelWithDebInfo in build/ (the default, -O2) and
# Release in build-release/ (-O3, what most users pick; GCC warns differently there). The whole
# suite runs on both. DORSA_CI_BUILD_TYPES overrides the list (space-separated).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh

for type in ${DORSA_CI_BUILD_TYPES:-RelWithDebInfo Release}; do
  if [ "$type" = RelWithDebInfo ]; then dir=build; else dir="build-$(echo "$type" | tr A-Z a-z)"; fi
  echo "run-tests: $type build in $dir/"
  SECONDS=0
  DORSA_BUILD_DIR="$dir" ./scripts/build.sh -DCMAKE_BUILD_TYPE="$type"
  echo "run-tests: $type built in ${SECONDS} s"
  SECONDS=0
  ctest --test-dir "$dir" --output-on-failure --parallel "$(nproc)" --timeout 900
  echo "run-tests: $type tests passed in ${SECONDS} s"
done
./scripts/fuzz.sh "${DORSA_FUZZ_SECONDS:-30}"
