#!/usr/bin/env bash
# Fuzzes the therapy language and the link's frame decoder: builds the libFuzzer targets with
# clang, ASan and UBSan into build-fuzz/ and runs each for a bounded time, seeded with examples/
# and the golden inputs, and valid frames (frame_corpus).
#
#   scripts/fuzz.sh [SECONDS]     total time, default 30 (1/2 scripts, 1/4 patient profiles,
#                                 1/4 link frames)
#
# Fails on any crash, leak, sanitizer report or broken promise of the checker. Crashing inputs
# are kept in build-fuzz/tests/fuzz/artifacts/ (never in the sources); reproduce one with
#   build-fuzz/tests/fuzz/script_fuzz build-fuzz/tests/fuzz/artifacts/script-crash-…
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${1:-30}"
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 2 ]; then
  echo "usage: scripts/fuzz.sh [SECONDS]   (at least 2)" >&2
  exit 2
fi
script_seconds=$(( seconds / 2 ))
frame_seconds=$(( seconds / 4 ))
profile_seconds=$(( seconds - script_seconds - frame_seconds ))

build=build-fuzz
cmake -S . -B "$build" -G Ninja -DDORSA_FUZZ=ON -DDORSA_WERROR=ON -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" --target script_fuzz profile_fuzz frame_fuzz frame_corpus --parallel 2

fuzz="$build/tests/fuzz"
mkdir -p "$fuzz/corpus/script_fuzz" "$fuzz/corpus/profile_fuzz" "$fuzz/corpus/frame_fuzz" \
  "$fuzz/artifacts"
"$fuzz/frame_corpus" "$fuzz/frame-seeds"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

run() {
  local target="$1" secs="$2" max_len="$3"; shift 3
  echo "fuzz: $target for ${secs} s"
  "$fuzz/$target" -max_total_time="$secs" -max_len="$max_len" -print_final_stats=1 \
    -artifact_prefix="$fuzz/artifacts/${target%_fuzz}-" "$fuzz/corpus/$target" "$@" \
    2> "$fuzz/$target.log" || { tail -n 60 "$fuzz/$target.log" >&2; echo "fuzz: $target FAILED" >&2; exit 1; }
  grep -E "^#[0-9]+.*(DONE|cov:)|stat::number_of_executed_units|stat::average_exec_per_sec|stat::peak_rss_mb" \
    "$fuzz/$target.log" | tail -n 4
}

run script_fuzz "$script_seconds" 16384 -dict=tests/fuzz/dorsa.dict examples tests/dsl/golden
run profile_fuzz "$profile_seconds" 4096 examples/patients tests/dsl/golden/profiles
run frame_fuzz "$frame_seconds" 2048 "$fuzz/frame-seeds"
echo "fuzz: no crash, no leak"
