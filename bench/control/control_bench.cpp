// One control tick for all 23 joints, per controller variant of models/controllers/: the
// differentiators and controllers alone (ControllerSet::step), and with the references'
// evaluation in front as the loop does it (ReferenceTrajectory::at with a cursor). The ratio
// implicit / explicit comes from twisting-implicit against twisting in the same run.
//
//   build/bench/control/control_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
//
// The measurements are the reference plus a fixed table of ADC-like errors (quantized to the
// 10-bit potentiometer's 0.293° steps), cycled, so the laws switch as they do on the plant and
// nothing is constant-folded. The nominal terms are constant: evaluating the nominal MuJoCo model
// is the plant's cost (bench/plant), not the controllers'.
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "dsl/plan/joints.hpp"
#include "dsl/plan/plan.hpp"
#include "engine/control/controller_set.hpp"
#include "engine/control/controller_settings.hpp"
#include "engine/plant/joint_motors.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"
#include "engine/trajectory/reference_trajectory.hpp"

namespace dorsa::engine {
namespace {

const std::filesystem::path kModels = std::filesystem::path(DORSA_SOURCE_DIR) / "models";
constexpr double kT = 0.01;
constexpr std::size_t kErrorRows = 256;  // a power of two: the index wraps with a mask

/// The orthosis's motors as shipped (models/motors.toml): the gains scale by them.
const ControllerSet::Motors& motors() {
  static const ControllerSet::Motors shipped = [] {
    auto m = load_joint_motors(kModels / kMotorsFile);
    if (!m.ok()) throw std::runtime_error(m.diagnostics.at(0).message);
    return *m.value;
  }();
  return shipped;
}

/// A flexion of 40° over 16 s, a 3 s hold and the return, as the probe's run.
const ReferenceTrajectory& references() {
  static const ReferenceTrajectory trajectory = [] {
    auto map = load_linear_kinematic_map(kModels / kKinematicMapFileName);
    if (!map.ok()) throw std::runtime_error(map.diagnostics.at(0).message);
    Plan plan;
    const TrunkPosture flexed{40.0, 0.0, 0.0};
    const std::array<std::pair<TrunkPosture, double>, 3> steps{
        {{flexed, 16.0}, {flexed, 3.0}, {kNeutral, 16.0}}};
    TrunkPosture at = kNeutral;
    double t = 0.0;
    for (const auto& [to, duration] : steps) {
      Segment s;
      s.kind = to == at ? SegmentKind::hold : SegmentKind::movement;
      s.start_s = t;
      s.duration_s = duration;
      s.from = at;
      s.to = to;
      plan.segments.push_back(s);
      t += duration;
      at = to;
    }
    auto built = ReferenceTrajectory::build(plan, *map.value);
    if (!built.ok()) throw std::runtime_error(built.diagnostics.at(0).message);
    return std::move(*built.value);
  }();
  return trajectory;
}

/// ADC-like tracking errors: a slow wander of a few tenths of a degree plus noise, quantized.
const std::array<JointVector, kErrorRows>& measurement_errors() {
  static const std::array<JointVector, kErrorRows> table = [] {
    std::array<JointVector, kErrorRows> rows{};
    std::uint64_t state = 0x9E3779B97F4A7C15ULL;
    const double step = 300.0 / 1024.0;
    for (std::size_t k = 0; k < kErrorRows; ++k)
      for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(kJointCount); ++j) {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        const double noise = 0.1 * (static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5);
        const double wander = 0.3 * std::sin(0.05 * static_cast<double>(k) + j);
        rows[k][j] = std::round((wander + noise) / step) * step;
      }
    return rows;
  }();
  return table;
}

NominalTerms nominal_terms() {
  NominalTerms n;
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(kJointCount); ++j) {
    const bool column = is_column_joint(static_cast<std::size_t>(j));
    n.inertia_kg_m2[j] = column ? 0.4 : 0.02;
    n.bias_N_m[j] = column ? 3.0 : 0.2;
    n.patient_N_m[j] = column ? -1.0 : -0.3;
  }
  return n;
}

ControllerSet controller_set(const std::string& name) {
  auto settings = load_controller(kModels, name);
  if (!settings.ok()) throw std::runtime_error(settings.diagnostics.at(0).message);
  auto set = ControllerSet::create(*settings.value, motors(), kT);
  if (!set.ok()) throw std::runtime_error(set.diagnostics.at(0).message);
  return std::move(*set.value);
}

void keep(ControlOutput& out) {
  benchmark::DoNotOptimize(out.duty.data());
  benchmark::DoNotOptimize(out.velocity_deg_s.data());
  benchmark::ClobberMemory();
}

/// Differentiators and controllers of all 23 joints: ControllerSet::step.
void BM_ControlTick(benchmark::State& state, const std::string& name) {
  const ControllerSet set = controller_set(name);
  const ReferenceTrajectory& trajectory = references();
  const auto& errors = measurement_errors();
  // References and measurements precomputed: only the controllers are timed here.
  constexpr std::size_t kTicks = 1024;
  std::vector<ReferenceSample> samples(kTicks);
  std::vector<JointVector> measured(kTicks);
  for (std::size_t k = 0; k < kTicks; ++k) {
    trajectory.at(static_cast<double>(k) * 0.0171, samples[k]);
    measured[k] = samples[k].position_deg + errors[k & (kErrorRows - 1)];
  }
  const NominalTerms nominal = nominal_terms();
  ControllerState memory;
  ControlOutput out;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ & (kTicks - 1);
    const ReferenceSample& r = samples[i];
    set.step(memory,
             {r.position_deg, r.velocity_deg_s, r.acceleration_deg_s2, measured[i], nominal}, out);
    keep(out);
  }
}

/// The loop's whole control tick: the references at t (cursor), then the 23 controllers.
void BM_ControlTickWithReferences(benchmark::State& state, const std::string& name) {
  const ControllerSet set = controller_set(name);
  const ReferenceTrajectory& trajectory = references();
  const auto& errors = measurement_errors();
  const NominalTerms nominal = nominal_terms();
  const long ticks = static_cast<long>(trajectory.duration_s() / kT);
  ReferenceCursor cursor;
  ReferenceSample r;
  ControllerState memory;
  ControlOutput out;
  JointVector measured;
  long tick = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    trajectory.at(static_cast<double>(tick) * kT, cursor, r);
    measured = r.position_deg + errors[k++ & (kErrorRows - 1)];  // stands for reading the frame
    set.step(memory, {r.position_deg, r.velocity_deg_s, r.acceleration_deg_s2, measured, nominal},
             out);
    keep(out);
    if (++tick == ticks) tick = 0;
  }
}

/// The baseline in the same run: the references and the frame alone, no controllers.
void BM_ReferencesOnly(benchmark::State& state) {
  const ReferenceTrajectory& trajectory = references();
  const auto& errors = measurement_errors();
  const long ticks = static_cast<long>(trajectory.duration_s() / kT);
  ReferenceCursor cursor;
  ReferenceSample r;
  JointVector measured;
  long tick = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    trajectory.at(static_cast<double>(tick) * kT, cursor, r);
    measured = r.position_deg + errors[k++ & (kErrorRows - 1)];
    benchmark::DoNotOptimize(measured.data());
    benchmark::DoNotOptimize(r.velocity_deg_s.data());
    benchmark::ClobberMemory();
    if (++tick == ticks) tick = 0;
  }
}

}  // namespace
}  // namespace dorsa::engine

int main(int argc, char** argv) {
  using namespace dorsa::engine;
  benchmark::RegisterBenchmark("BM_ReferencesOnly", BM_ReferencesOnly);
  for (const std::string& name : controller_names(kModels)) {
    benchmark::RegisterBenchmark(("BM_ControlTick/" + name).c_str(),
                                 [name](benchmark::State& s) { BM_ControlTick(s, name); });
    benchmark::RegisterBenchmark(
        ("BM_ControlTickWithReferences/" + name).c_str(),
        [name](benchmark::State& s) { BM_ControlTickWithReferences(s, name); });
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
