// Parse + check of a generated 10,000-line script (target < 50 ms), beside a baseline measured
// in the same run: one pass over the same bytes counting lines (what no reader of the text can
// beat). Report the ratios. Also the inputs the checker must answer quickly whatever they are.
#include <algorithm>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "dsl/dsl.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"
#include "engine/trajectory/reference_trajectory.hpp"

namespace {

using namespace dorsa;

/// A script of `lines` lines with every construct: warm-ups, repeats, holds, combined blocks,
/// trailing and scoped limits, comments. Its movements are small and quick (1–2° in 0.7 s, within
/// the default speed limit) so that 10,000 lines stay within the 2 h a therapy may last.
std::string generated_script(int lines) {
  std::string text = "# generated for the benchmark\ntherapy \"Benchmark\"\nforce limit 45 N\n";
  int written = 3;
  for (int block = 0; written < lines; ++block) {
    const int amplitude = 1 + block % 2;  // 2° in 0.7 s peaks at 8.6 deg/s
    switch (block % 5) {
      case 0:
        text += fmt::format(
            "warm-up 2 cycles {{\n  flexion {} deg in 0.7 s\n  neutral in 0.7 s\n}}\n", amplitude);
        written += 4;
        break;
      case 1:
        text += fmt::format(
            "repeat 2 {{\n  extension {} deg in 0.7 s   # comment\n  hold 0.3 s\n  neutral in 0.7 "
            "s\n}} force limit 40 N\n",
            amplitude);
        written += 5;
        break;
      case 2:
        text += fmt::format(
            "side flexion left {} deg in 0.7 s\nside flexion right {} deg in 1.4 s\nneutral in 0.7 "
            "s\n",
            amplitude, amplitude);
        written += 3;
        break;
      case 3:
        text += fmt::format(
            "combined in 0.7 s {{\n  flexion {} deg\n  rotation left {} deg\n}}\nhold 0.3 "
            "s\nneutral "
            "in 0.7 s\n",
            amplitude, amplitude);
        written += 6;
        break;
      default:
        text += fmt::format(
            "rotation right {} deg in 0.7 s speed limit 9.5 deg/s\nneutral in 0.7 s\n", amplitude);
        written += 2;
        break;
    }
  }
  return text;
}

const std::string& script_10k() {
  static const std::string text = generated_script(10'000);
  return text;
}

/// models/kinematic-map.toml, loaded once; nullptr if it does not load.
const engine::LinearKinematicMap* shipped_map() {
  static const auto map = engine::load_linear_kinematic_map(
      std::filesystem::path(DORSA_SOURCE_DIR) / "models" / engine::kKinematicMapFileName);
  return map.ok() ? &*map.value : nullptr;
}

void BM_Baseline_CountLines(benchmark::State& state) {
  const std::string& text = script_10k();
  for (auto _ : state)
    benchmark::DoNotOptimize(std::count(text.begin(), text.end(), '\n'));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_Baseline_CountLines)->Unit(benchmark::kMicrosecond);

void BM_Check_10kLines(benchmark::State& state) {
  const std::string& text = script_10k();
  const Result<Plan> once = dsl::check_script(text, "bench.dorsa");
  if (!once.ok()) state.SkipWithError("the generated script does not check");
  for (auto _ : state) {
    Result<Plan> r = dsl::check_script(text, "bench.dorsa");
    benchmark::DoNotOptimize(r);
  }
  state.counters["segments"] = once.ok() ? static_cast<double>(once.value->segments.size()) : 0;
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_Check_10kLines)->Unit(benchmark::kMillisecond);

void BM_Check_10kLines_WithKinematicMap(benchmark::State& state) {
  const engine::LinearKinematicMap* map = shipped_map();
  if (map == nullptr) {
    state.SkipWithError("models/kinematic-map.toml does not load");
    return;
  }
  const dsl::CheckOptions options{nullptr, map};
  const std::string& text = script_10k();
  for (auto _ : state) {
    Result<Plan> r = dsl::check_script(text, "bench.dorsa", options);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_Check_10kLines_WithKinematicMap)->Unit(benchmark::kMillisecond);

// The figure: parse + check + plan, i.e. up to the references of all 23 joints that
// the engine follows (target < 50 ms).
void BM_CheckAndPlan_10kLines(benchmark::State& state) {
  const engine::LinearKinematicMap* map = shipped_map();
  if (map == nullptr) {
    state.SkipWithError("models/kinematic-map.toml does not load");
    return;
  }
  const dsl::CheckOptions options{nullptr, map};
  const std::string& text = script_10k();
  for (auto _ : state) {
    Result<Plan> plan = dsl::check_script(text, "bench.dorsa", options);
    if (!plan.ok()) {
      state.SkipWithError("the generated script does not check");
      return;
    }
    Result<engine::ReferenceTrajectory> references =
        engine::ReferenceTrajectory::build(*plan.value, *map);
    benchmark::DoNotOptimize(references);
  }
}
BENCHMARK(BM_CheckAndPlan_10kLines)->Unit(benchmark::kMillisecond);

void BM_CheckAndRender_10kLinesOfErrors(benchmark::State& state) {
  std::string text;
  for (int i = 0; i < 10'000; ++i)
    text += "flexion 70 dgree in 5 x\n";
  for (auto _ : state) {
    const Result<Plan> r = dsl::check_script(text, "bench.dorsa");
    std::string out;
    for (const Diagnostic& d : r.diagnostics)
      out += d.message;
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_CheckAndRender_10kLinesOfErrors)->Unit(benchmark::kMillisecond);

void BM_Garbage_10MB(benchmark::State& state) {
  std::string text(10u << 20, '\0');
  std::uint32_t x = 12345;
  for (char& c : text)
    x = x * 1664525u + 1013904223u, c = static_cast<char>((x >> 24) | 1);
  for (auto _ : state)
    benchmark::DoNotOptimize(dsl::check_script(text, "garbage"));
}
BENCHMARK(BM_Garbage_10MB)->Unit(benchmark::kMillisecond);

void BM_OneWordLine_10MB(benchmark::State& state) {
  const std::string text(10u << 20, 'a');
  for (auto _ : state)
    benchmark::DoNotOptimize(dsl::check_script(text, "line"));
}
BENCHMARK(BM_OneWordLine_10MB)->Unit(benchmark::kMillisecond);

void BM_StatementsOnOneLine_10MB(benchmark::State& state) {
  std::string text = "therapy \"s\" ";
  while (text.size() < (10u << 20))
    text += "hold 1 s ";
  for (auto _ : state)
    benchmark::DoNotOptimize(dsl::check_script(text, "line"));
}
BENCHMARK(BM_StatementsOnOneLine_10MB)->Unit(benchmark::kMillisecond);

void BM_NestedBlocks_100k(benchmark::State& state) {
  std::string text;
  for (int i = 0; i < 100'000; ++i)
    text += "repeat 2 {";
  for (auto _ : state)
    benchmark::DoNotOptimize(dsl::check_script(text, "deep"));
}
BENCHMARK(BM_NestedBlocks_100k)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
