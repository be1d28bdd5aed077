#!/usr/bin/env bash
# The link's figures over a real pseudo-terminal (docs/performance.md), a timed command rather
# than a unit test: `dorsa master-sim` and `dorsa run --device` as two real processes.
#   1. a 60 s therapy over the link: round-trip latency p50/p99/max, the loop's tick jitter
#      p50/p99/max, the link's counts, and the tracking figures;
#   2. the same therapy with --sim on the same body and seed: the tracking figures to compare;
#   3. an emergency stop 3 s into a run: from the stop frame to the master's cut.
#
#   bench/device/link_bench.sh [BUILD_DIR]     (default build)
set -euo pipefail
cd "$(dirname "$0")/../.."
build="${1:-build}"
dorsa="$build/app/dorsa"
script=bench/device/link-60s.dorsa
seed=5
body=medium
work=$(mktemp -d)
trap 'kill $master 2>/dev/null || true; wait 2>/dev/null || true; rm -rf "$work"' EXIT

start_master() {
  "$dorsa" master-sim --link "$work/tty" --body "$body" --seed "$seed" > "$work/master.log" 2>&1 &
  master=$!
  for _ in $(seq 100); do [ -L "$work/tty" ] && return; sleep 0.1; done
  echo "master-sim did not start" >&2; cat "$work/master.log" >&2; exit 1
}
stop_master() { kill -TERM "$master"; wait "$master" || true; }

manifest() { echo "$(tail -n 1 "$1")/manifest.json"; }

start_master
"$dorsa" run "$script" --device "$work/tty" --sessions "$work/sessions" > "$work/device.out" || true
stop_master
"$dorsa" run "$script" --sim --body "$body" --seed "$seed" --sessions "$work/sessions" \
  > "$work/sim.out" || true

start_master
"$dorsa" run "$script" --device "$work/tty" --sessions "$work/sessions" > "$work/estop.out" &
run=$!
sleep 3
kill -TERM "$run"; sleep 0.05; kill -TERM "$run"
wait "$run" || true
stop_master
estop_tick=$(grep -o "emergency stop (category 0): drive cut at tick [0-9]*" "$work/master.log" || true)

python3 - "$(manifest "$work/device.out")" "$(manifest "$work/sim.out")" \
  "$(manifest "$work/estop.out")" "$estop_tick" <<'PY'
import json, sys
dev, sim, estop = (json.load(open(p)) for p in sys.argv[1:4])
link = dev["summary"]["device"]["link"]
pace = dev["summary"]["pace"]
ms = lambda s: f"{1e3 * s:.2f} ms"
print(f"over the link: {dev['outcome']}, {dev['counts']['ticks']} ticks, "
      f"{link['telemetry_frames']} telemetry frames, {link['crc_errors']} CRC errors, "
      f"{link['gaps']} gaps, {link['resyncs']} resyncs, {dev['counts']['overruns']} overruns")
print(f"round trip reference -> telemetry: p50 {ms(link['round_trip_p50_s'])}, "
      f"p99 {ms(link['round_trip_p99_s'])}, max {ms(link['round_trip_max_s'])} "
      f"over {link['round_trips']} frames")
print(f"tick jitter (--device, real time): p50 {ms(pace['p50_jitter_s'])}, "
      f"p99 {ms(pace['p99_jitter_s'])}, max {ms(pace['max_jitter_s'])}")
for key in ("rms_error_deg", "max_abs_error_deg", "mse_eq31_max_settled"):
    d, s = dev["metrics"].get(key), sim["metrics"].get(key)
    ratio = f"{d / s:.3f}" if d and s else "n/a"
    print(f"{key}: link {d}, sim {s}, link/sim {ratio}")
el = estop["summary"]["device"]["link"]
r = el.get("stop_reaction_s")
print(f"emergency stop: outcome {estop['outcome']}; stop frame -> telemetry showing the cut "
      f"{ms(r) if r is not None else 'n/a'} ({(r or 0) / 0.01:.2f} ticks, an upper bound: it "
      f"includes the telemetry's way back); master: {sys.argv[4] or 'no log line'}")
PY
