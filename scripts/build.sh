#!/usr/bin/env bash
# Configures and builds Dorsa (Ninja) with warnings as errors, as CI does. Without a
# -DCMAKE_BUILD_TYPE the build type is RelWithDebInfo. Extra arguments go to cmake, e.g.
#   scripts/build.sh -DCMAKE_BUILD_TYPE=Release
# The build directory is build/, or $DORSA_BUILD_DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${DORSA_BUILD_DIR:-build}"
cmake -S . -B "$build" -G Ninja -DDORSA_WERROR=ON "$@" >/dev/null
cmake --build "$build" --parallel "$(nproc)"
