// The recorder's costs: one push from the control thread (against a memcpy of the same record,
// the floor of any ring), filling a record, and the writer's throughput to disk (against plain
// write(2) calls of the same bytes).
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <unistd.h>

#include "sessions/clinical.hpp"
#include "sessions/html_report.hpp"
#include "sessions/metrics.hpp"
#include "sessions/progress.hpp"
#include "sessions/recorder.hpp"
#include "sessions/session_reader.hpp"
#include "sessions/telemetry_file.hpp"

namespace {

using namespace dorsa::sessions;
namespace fs = std::filesystem;

fs::path bench_root() {
  std::random_device rd;
  return fs::temp_directory_path() / ("dorsa-sessions-bench-" + std::to_string(rd()));
}

SessionInfo bench_info() {
  SessionInfo info;
  info.software_version = "bench";
  info.therapy = "bench";
  info.script_path = "bench.dorsa";
  info.plant = "sim";
  info.controller = "none";
  return info;
}

void fill(Record& r, std::uint64_t k) {
  r.set(0, 0.01 * static_cast<double>(k));
  for (std::size_t c = 1; c < r.schema().size(); ++c)
    r.set(c, static_cast<double>(c + k));
}

/// Baseline: copy one record's bytes, what any queue must at least do.
void BM_CopyRecord(benchmark::State& state) {
  const Schema schema{standard_columns({true})};
  Record r{schema};
  std::vector<std::byte> into(schema.record_bytes());
  for (auto _ : state) {
    std::memcpy(into.data(), r.bytes().data(), into.size());
    benchmark::DoNotOptimize(into.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CopyRecord);

/// One push from the control thread while the recorder thread drains and writes. `dropping`:
/// the ring is kept full (a recorder far behind), so every push takes the drop path.
void push_bench(benchmark::State& state, bool dropping) {
  const fs::path root = bench_root();
  RecorderOptions options;
  options.ring_records = dropping ? 1 : 1 << 17;
  if (dropping) options.poll_interval = std::chrono::seconds{10};
  std::unique_ptr<SessionRecorder> recorder;
  if (!SessionRecorder::create(root, bench_info(), standard_columns({true}), options, recorder)
           .ok()) {
    state.SkipWithError("cannot create a session");
    return;
  }
  Record r = recorder->make_record();
  fill(r, 0);
  for (auto _ : state)
    benchmark::DoNotOptimize(recorder->push(r));
  state.SetItemsProcessed(state.iterations());
  state.counters["dropped_share"] =
      static_cast<double>(recorder->dropped()) / static_cast<double>(recorder->pushed());
  recorder->finish({});
  fs::remove_all(root);
}
void BM_Push(benchmark::State& state) {
  push_bench(state, false);
}
void BM_PushDropping(benchmark::State& state) {
  push_bench(state, true);
}
// Fewer pushes than the ring holds: every one is accepted, none waits for the writer.
BENCHMARK(BM_Push)->Iterations(100000)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_PushDropping);

/// Filling all 183 standard columns of a record, as the loop does every tick.
void BM_FillRecord(benchmark::State& state) {
  const Schema schema{standard_columns({true})};
  Record r{schema};
  std::uint64_t k = 0;
  for (auto _ : state) {
    fill(r, k++);
    benchmark::DoNotOptimize(r.bytes().data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FillRecord);

/// Baseline: the same frames written with write(2) every 25 records, no ring, CRC or thread.
void BM_WriteBaseline(benchmark::State& state) {
  const Schema schema{standard_columns({true})};
  const std::size_t frame = frame_bytes(schema);
  const std::size_t records = static_cast<std::size_t>(state.range(0));
  std::vector<std::byte> chunk(frame * 25);
  const fs::path root = bench_root();
  fs::create_directories(root);
  for (auto _ : state) {
    const int fd = ::open((root / "raw").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    for (std::size_t k = 0; k < records; k += 25)
      if (::write(fd, chunk.data(), chunk.size()) < 0) state.SkipWithError("write failed");
    ::fdatasync(fd);
    ::close(fd);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(records));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(records * frame));
  fs::remove_all(root);
}
BENCHMARK(BM_WriteBaseline)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();

/// A whole session of `records` ticks through the recorder: create, push, finish (drain, CRC,
/// write, fdatasync, metrics, final manifest).
/// Arg 1: 0 plain frames (format 1), 1 zstd blocks (format 2): the compression's cost, which is
/// the recorder thread's alone.
void BM_RecorderThroughput(benchmark::State& state) {
  const std::size_t records = static_cast<std::size_t>(state.range(0));
  RecorderOptions options;
  options.ring_records = records + 1;  // measure the writer, not drops
  options.compression =
      state.range(1) != 0 ? TelemetryCompression::zstd : TelemetryCompression::none;
  std::size_t frame = 0;
  for (auto _ : state) {
    const fs::path root = bench_root();
    std::unique_ptr<SessionRecorder> recorder;
    if (!SessionRecorder::create(root, bench_info(), standard_columns({true}), options, recorder)
             .ok()) {
      state.SkipWithError("cannot create a session");
      return;
    }
    frame = frame_bytes(recorder->schema());
    Record r = recorder->make_record();
    for (std::size_t k = 0; k < records; ++k) {
      fill(r, k);
      recorder->push(r);
    }
    recorder->finish({});
    state.PauseTiming();
    fs::remove_all(root);
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(records));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(records * frame));
  state.counters["bytes_per_tick"] = static_cast<double>(frame);
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * records) * 0.01, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RecorderThroughput)
    ->Args({100000, 0})
    ->Args({100000, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// Signals like a therapy's: sigmoid-like sweeps of the plan, joints tracking them through 10-bit
/// potentiometers (0.35° steps) with noise, the trunk lagging, pads pressing with noise; truth
/// columns too (a simulated session, the larger kind).
void fill_realistic(Record& r, const StandardColumnIds& ids, std::uint64_t k, std::mt19937& rng) {
  std::normal_distribution<double> noise{0.0, 1.0};
  const double t = 0.01 * static_cast<double>(k);
  const double phase = 2.0 * M_PI * t / 40.0;
  const double flexion = 25.0 * (1.0 - std::cos(phase));
  r.set(*ids.t_s, t);
  r.set(*ids.segment, static_cast<double>(k / 2000));
  r.set(*ids.mode, 0);
  r.set(*ids.hold, (k / 1000) % 2);
  for (std::size_t j = 0; j < dorsa::kJointCount; ++j) {
    const double gain = 0.2 + 0.03 * static_cast<double>(j);
    const double ref = gain * flexion;
    const double vel = gain * 25.0 * std::sin(phase) * 2.0 * M_PI / 40.0;
    const double truth = ref + 0.05 * noise(rng);
    r.set(*ids.ref_deg[j], ref);
    r.set(*ids.ref_vel_deg_s[j], vel);
    r.set(*ids.meas_deg[j], std::round(truth / 0.35) * 0.35);
    r.set(*ids.vel_est_deg_s[j], vel + 0.3 * noise(rng));
    r.set(*ids.duty[j], 0.1 * std::sin(phase) + 0.02 * noise(rng));
    if (ids.true_deg[j]) r.set(*ids.true_deg[j], truth);
    if (ids.true_vel_deg_s[j]) r.set(*ids.true_vel_deg_s[j], vel + 0.1 * noise(rng));
  }
  for (std::size_t p = 0; p < dorsa::kPadCount; ++p) {
    r.set(*ids.pad_N[p], 10.0 + 0.4 * flexion + 0.5 * noise(rng));
    if (ids.true_pad_N[p]) r.set(*ids.true_pad_N[p], 10.0 + 0.4 * flexion + 0.1 * noise(rng));
  }
  r.set(*ids.plan_deg[0], flexion);
  r.set(*ids.plan_deg[1], 0.0);
  r.set(*ids.plan_deg[2], 0.0);
  if (ids.trunk_deg[0]) r.set(*ids.trunk_deg[0], 0.92 * flexion + 0.05 * noise(rng));
  if (ids.trunk_deg[1]) r.set(*ids.trunk_deg[1], 0.05 * noise(rng));
  if (ids.trunk_deg[2]) r.set(*ids.trunk_deg[2], 0.05 * noise(rng));
}

fs::path realistic_session(const fs::path& root, std::size_t records, TelemetryCompression how,
                           std::string patient = "p0042") {
  RecorderOptions options;
  options.ring_records = records + 1;
  options.compression = how;
  SessionInfo info = bench_info();
  info.patient_id = std::move(patient);
  std::unique_ptr<SessionRecorder> recorder;
  if (!SessionRecorder::create(root, info, standard_columns({true}), options, recorder).ok())
    return {};
  const StandardColumnIds ids = StandardColumnIds::resolve(recorder->schema());
  Record r = recorder->make_record();
  std::mt19937 rng{7};
  for (std::size_t k = 0; k < records; ++k) {
    fill_realistic(r, ids, k, rng);
    recorder->push(r);
  }
  recorder->finish({});
  return recorder->folder();
}

/// Telemetry bytes per recorded minute, plain (format 1) and compressed (format 2).
void BM_TelemetryBytesPerMinute(benchmark::State& state) {
  const auto how = state.range(0) != 0 ? TelemetryCompression::zstd : TelemetryCompression::none;
  constexpr std::size_t kMinute = 6000;
  double bytes = 0.0;
  for (auto _ : state) {
    const fs::path root = bench_root();
    const fs::path folder = realistic_session(root, kMinute, how);
    bytes = static_cast<double>(fs::file_size(folder / kTelemetryFile));
    state.PauseTiming();
    fs::remove_all(root);
    state.ResumeTiming();
  }
  state.counters["MB_per_min"] = bytes / 1e6;
}
BENCHMARK(BM_TelemetryBytesPerMinute)->Arg(0)->Arg(1)->Iterations(2)->Unit(benchmark::kMillisecond);

/// The whole HTML report of a 30-minute session (metrics, clinical figures, gnuplot's plots,
/// the page), against the text report's read of the same session (compute_metrics alone) as
/// the baseline in the same run. Bound (issue 12): under 2 s.
void report_bench(benchmark::State& state, bool html) {
  static const fs::path root = bench_root();
  static const fs::path folder = realistic_session(root, 30 * 60 * 100, TelemetryCompression::zstd);
  if (folder.empty()) {
    state.SkipWithError("cannot record the session");
    return;
  }
  const RenderOptions render = render_options_from_environment("bench");
  for (auto _ : state) {
    Session session;
    if (!Session::open(folder, session).ok()) {
      state.SkipWithError("cannot open the session");
      return;
    }
    if (!html) {
      const Metrics metrics = compute_metrics(session.telemetry(), MetricsOptions{});
      benchmark::DoNotOptimize(metrics.samples);
    } else {
      // As `dorsa report --html` does it: one pass for the clinical figures and the metrics.
      MetricsAccumulator accumulator{session.telemetry().schema(),
                                     session.telemetry().control_period_s(), MetricsOptions{}};
      ClinicalOptions options;
      options.metrics = &accumulator;
      const ClinicalSummary clinical = clinical_summary(session, nullptr, options);
      const Metrics metrics = accumulator.result();
      std::string page;
      if (Status s =
              session_html(session, metrics, clinical, {"p0042", "Bench", 1961}, render, page);
          !s.ok()) {
        state.SkipWithError(s.error.c_str());
        return;
      }
      benchmark::DoNotOptimize(page.data());
    }
  }
}
void BM_Report30MinMetricsOnly(benchmark::State& state) {
  report_bench(state, false);
}
void BM_Report30MinHtml(benchmark::State& state) {
  report_bench(state, true);
}
BENCHMARK(BM_Report30MinMetricsOnly)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Report30MinHtml)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();

/// Progress over 100 sessions of one patient (2 minutes each; progress reads manifests and event
/// logs, not telemetry), with its HTML page and plots. Bound (issue 12): under 5 s.
void BM_Progress100Sessions(benchmark::State& state) {
  static const fs::path root = bench_root();
  static const bool made = [] {
    for (int i = 0; i < 100; ++i)
      if (realistic_session(root, 12000, TelemetryCompression::zstd).empty()) return false;
    return true;
  }();
  if (!made) {
    state.SkipWithError("cannot record the sessions");
    return;
  }
  const RenderOptions render = render_options_from_environment("bench");
  for (auto _ : state) {
    std::vector<ProgressEntry> rows;
    if (!patient_progress(root, "p0042", rows).ok() || rows.size() != 100) {
      state.SkipWithError("progress did not list 100 sessions");
      return;
    }
    std::string page;
    if (Status s = progress_html({"p0042", "Bench", 1961}, rows, render, page); !s.ok()) {
      state.SkipWithError(s.error.c_str());
      return;
    }
    benchmark::DoNotOptimize(page.data());
  }
}
BENCHMARK(BM_Progress100Sessions)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
