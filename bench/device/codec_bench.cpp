// The link's codec on one core (docs/performance.md): encoding and decoding the two frames that
// flow every tick, against the 100 Hz the link needs each way (the `x_100Hz` counter: how many
// times over one core could carry it) and against copying the same bytes (the baseline).
#include <cstring>

#include <benchmark/benchmark.h>

#include "device/codec/frame_codec.hpp"
#include "device/codec/messages.hpp"

namespace {

using namespace dorsa::device;

Reference sample_reference() {
  Reference r;
  for (Eigen::Index j = 0; j < r.position_deg.size(); ++j) {
    r.position_deg[j] = 0.9 * static_cast<double>(j) - 10.0;
    r.velocity_deg_s[j] = 0.05 * static_cast<double>(j);
  }
  return r;
}

Telemetry sample_telemetry() {
  Telemetry t;
  t.tick = 4242;
  t.state = MasterState::running;
  t.angle_deg = sample_reference().position_deg;
  t.pad_force_N = {12.5, 13.0, 8.25, 7.75, 20.0, 21.5};
  return t;
}

template <class Message, class Decode>
void encode_decode(benchmark::State& state, const Message& message, Decode decode) {
  Frame frame;
  WireFrame wire{};
  FrameDecoder decoder;
  std::uint8_t sequence = 0;
  for (auto _ : state) {
    encode(message, frame);
    frame.sequence = sequence++;
    const std::size_t n = encode_frame(frame, wire);
    bool done = false;
    for (std::size_t i = 0; i < n; ++i)
      done = decoder.push(wire[i]);
    auto decoded = decode(decoder.frame());
    benchmark::DoNotOptimize(done);
    benchmark::DoNotOptimize(decoded);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["x_100Hz"] = benchmark::Counter(static_cast<double>(state.iterations()) / 100.0,
                                                 benchmark::Counter::kIsRate);
}

void BM_ReferenceEncodeDecode(benchmark::State& state) {
  encode_decode(state, sample_reference(), [](const Frame& f) { return decode_reference(f); });
}
BENCHMARK(BM_ReferenceEncodeDecode);

void BM_TelemetryEncodeDecode(benchmark::State& state) {
  encode_decode(state, sample_telemetry(), [](const Frame& f) { return decode_telemetry(f); });
}
BENCHMARK(BM_TelemetryEncodeDecode);

/// Baseline: copying a reference frame's wire bytes twice (out and in), no coding at all.
void BM_BaselineCopy(benchmark::State& state) {
  WireFrame a{};
  WireFrame b{};
  a.fill(0x5A);
  for (auto _ : state) {
    std::memcpy(b.data(), a.data(), 100);
    benchmark::ClobberMemory();
    std::memcpy(a.data(), b.data(), 100);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BaselineCopy);

}  // namespace

BENCHMARK_MAIN();
