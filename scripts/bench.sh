#!/usr/bin/env bash
# Builds and runs every benchmark of bench/ and prints its figures (docs/performance.md says how
# to read them). Each Google Benchmark binary runs with repetitions and prints mean, median and
# spread; the long ones run too: whole sessions (loop_bench --sessions) and the peak memory of
# 3-, 10- and 30-minute sessions (loop_session_memory, about two minutes), and the device link's
# latencies over a real pseudo-terminal (bench/device/link_bench.sh). Benchmarks are never part
# of the test suite.
#
#   scripts/bench.sh                 # everything, 3 repetitions
#   DORSA_BENCH_REPETITIONS=5 scripts/bench.sh
#   DORSA_BENCH_QUICK=1 scripts/bench.sh   # no whole sessions, memory at 1 and 3 minutes only
#   DORSA_BUILD_DIR=build-x scripts/bench.sh
#
# Figures are only comparable within one run (ratios against the baseline of the same run): the
# machine's load is printed first; run it on an idle machine for the figures you publish.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${DORSA_BUILD_DIR:-build}"
repetitions="${DORSA_BENCH_REPETITIONS:-3}"
quick="${DORSA_BENCH_QUICK:-0}"

mapfile -t benches < <(grep -ho 'dorsa_add_bench([A-Za-z0-9_]*' bench/*/CMakeLists.txt | sed 's/.*(//' | sort)
cmake -S . -B "$build" -G Ninja -DDORSA_BUILD_BENCH=ON >/dev/null
cmake --build "$build" --parallel "$(nproc)" --target "${benches[@]}"

echo "== $(date -Iseconds) on $(nproc) cores: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "== load average: $(cut -d' ' -f1-3 /proc/loadavg)"
gbench_flags=(--benchmark_repetitions="$repetitions" --benchmark_report_aggregates_only=true)
for bench in "${benches[@]}"; do
  binary=$(find "$build/bench" -type f -name "$bench" -perm -u+x | head -n1)
  echo
  echo "== $bench"
  case "$bench" in
    loop_session_memory)
      if [[ "$quick" == 1 ]]; then "$binary" --minutes 1,3; else "$binary" --minutes 3,10,30; fi
      ;;
    loop_bench)
      if [[ "$quick" == 1 ]]; then "$binary" "${gbench_flags[@]}"; else "$binary" --sessions "${gbench_flags[@]}"; fi
      ;;
    *)
      "$binary" "${gbench_flags[@]}"
      ;;
  esac
done

if [[ "$quick" != 1 ]]; then
  echo
  echo "== device link over a pseudo-terminal (bench/device/link_bench.sh, about 2 minutes)"
  cmake --build "$build" --target dorsa
  bench/device/link_bench.sh "$build"
fi
