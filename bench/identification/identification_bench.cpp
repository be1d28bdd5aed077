// The identification's cost per tick (TrunkImpedanceEstimator::update) against the baseline of
// the same run, the default controller's tick for all 23 joints (ControllerSet::step):
//
//   build/bench/identification/identification_bench --benchmark_repetitions=5
//       --benchmark_report_aggregates_only    (one command line)
//
// The posture moves 10 deg/s on two axes, as in a therapy, so ∂Θ/∂ψ is re-evaluated every tenth
// tick or so (six evaluations of the map); with the pad-keeping map that dominates the mean.
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include <benchmark/benchmark.h>

#include "engine/control/controller_set.hpp"
#include "engine/control/controller_settings.hpp"
#include "engine/identification/identification.hpp"
#include "engine/plant/joint_motors.hpp"
#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"

namespace dorsa::engine {
namespace {

const std::filesystem::path kModels = std::filesystem::path(DORSA_SOURCE_DIR) / "models";
constexpr double kT = 0.01;
constexpr std::size_t kTicks = 4096;

template <class T>
T need(Result<T> r) {
  if (!r.ok()) throw std::runtime_error(r.diagnostics.at(0).message);
  return std::move(*r.value);
}

/// A therapy-like path: flexion and rotation swinging at 10 deg/s peak.
std::vector<JointVector> joints_along(const KinematicMap& map) {
  std::vector<JointVector> q(kTicks);
  for (std::size_t k = 0; k < kTicks; ++k) {
    const double t = static_cast<double>(k) * kT;
    q[k] = map.joints_deg(TrunkPosture{20.0 * std::sin(0.5 * t), 0.0, 10.0 * std::sin(0.5 * t)});
  }
  return q;
}

void BM_ControlTick(benchmark::State& state) {
  const ControllerSet set =
      need(ControllerSet::create(need(load_controller(kModels, kDefaultController)),
                                 need(load_joint_motors(kModels / kMotorsFile)), kT));
  const LinearKinematicMap map = need(load_linear_kinematic_map(kModels / kKinematicMapFileName));
  const std::vector<JointVector> q = joints_along(map);
  const NominalTerms nominal;
  ControllerState memory;
  ControlOutput out;
  const JointVector zero = JointVector::Zero();
  std::size_t k = 0;
  for (auto _ : state) {
    const JointVector& r = q[k++ & (kTicks - 1)];
    set.step(memory, {r, zero, zero, q[(k + 7) & (kTicks - 1)], nominal}, out);
    benchmark::DoNotOptimize(out.duty.data());
    benchmark::ClobberMemory();
  }
}

template <class Map>
void identification_tick(benchmark::State& state, const Map& map) {
  TrunkImpedanceEstimator estimator = need(TrunkImpedanceEstimator::make(map, {}, kT));
  const std::vector<JointVector> q = joints_along(map);
  JointVector tau = JointVector::Constant(0.3);
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ & (kTicks - 1);
    tau[0] = 0.01 * static_cast<double>(i & 63);
    estimator.update({q[i], tau, true});
    benchmark::DoNotOptimize(estimator.axes().data());
    benchmark::ClobberMemory();
  }
}

void BM_IdentificationTickPadKeepingMap(benchmark::State& state) {
  static const PadConsistentKinematicMap map = need(PadConsistentKinematicMap::load(kModels));
  identification_tick(state, map);
}

void BM_IdentificationTickLinearMap(benchmark::State& state) {
  static const LinearKinematicMap map =
      need(load_linear_kinematic_map(kModels / kKinematicMapFileName));
  identification_tick(state, map);
}

BENCHMARK(BM_ControlTick);
BENCHMARK(BM_IdentificationTickPadKeepingMap);
BENCHMARK(BM_IdentificationTickLinearMap);

}  // namespace
}  // namespace dorsa::engine

BENCHMARK_MAIN();
