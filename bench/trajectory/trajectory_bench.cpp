// Evaluating the references of all 23 joints at one instant (issue 2, Performance: < 100 ns),
// beside the two classical alternatives the paper argues against — a quintic (minimum-jerk) segment
// and a cubic Bézier segment — for the same 23 joints and the same move, and the tabulated path of
// a map that is not affine. Times come from a table of scattered instants, cycled, so that nothing
// is constant-folded; every output is passed through benchmark::DoNotOptimize.
//
//   build/bench/trajectory/trajectory_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include <benchmark/benchmark.h>

#include "dsl/plan/joints.hpp"
#include "dsl/plan/plan.hpp"
#include "engine/trajectory/joint_path_table.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"
#include "engine/trajectory/reference_trajectory.hpp"
#include "engine/trajectory/segment_phase.hpp"

namespace dorsa::engine {
namespace {

constexpr double kDuration_s = 16.0;
constexpr std::size_t kInstants = 1024;  // a power of two: the index wraps with a mask

/// The shipped map (models/kinematic-map.toml).
const LinearKinematicMap& shipped_map() {
  static const LinearKinematicMap map = [] {
    auto result = load_linear_kinematic_map(std::filesystem::path(DORSA_SOURCE_DIR) / "models" /
                                            kKinematicMapFileName);
    if (!result.ok()) throw std::runtime_error(result.diagnostics.at(0).message);
    return *result.value;
  }();
  return map;
}

/// Scattered instants in [0, d): a fixed LCG, the same in every run.
std::array<double, kInstants> instants(double duration_s) {
  std::array<double, kInstants> t{};
  std::uint64_t state = 0x9E3779B97F4A7C15ULL;
  for (double& value : t) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    value = duration_s * static_cast<double>(state >> 11) * 0x1.0p-53;
  }
  return t;
}

/// The move every variant makes: neutral to 45 deg flexion and 10 deg left rotation.
struct Move {
  JointVector start_deg = shipped_map().joints_deg(kNeutral);
  JointVector end_deg = shipped_map().joints_deg({45.0, 0.0, 10.0});
  JointVector delta_deg = end_deg - start_deg;
};

/// Position, velocity and acceleration of the 23 joints.
struct JointState {
  JointVector position_deg, velocity_deg_s, acceleration_deg_s2;
};

void keep(JointState& s) {
  benchmark::DoNotOptimize(s.position_deg.data());
  benchmark::DoNotOptimize(s.velocity_deg_s.data());
  benchmark::DoNotOptimize(s.acceleration_deg_s2.data());
  benchmark::ClobberMemory();
}

// --- the three segment shapes, 23 joints, one instant
// ----------------------------------------------

/// Ours: one tanh for the phase, then θ = θ0 + Δθ·p, θ̇ = Δθ·ṗ, θ̈ = Δθ·p̈ (ERRATA).
void BM_Sigmoid23(benchmark::State& state) {
  const Move move;
  const SegmentPhase phase(kDuration_s);
  const auto t = instants(kDuration_s);
  JointState out;
  std::size_t i = 0;
  for (auto _ : state) {
    const PhaseState p = phase.at(t[i++ & (kInstants - 1)]);
    out.position_deg = move.start_deg + move.delta_deg * p.p;
    out.velocity_deg_s = move.delta_deg * p.dp_dt_per_s;
    out.acceleration_deg_s2 = move.delta_deg * p.d2p_dt2_per_s2;
    keep(out);
  }
}
BENCHMARK(BM_Sigmoid23);

/// A quintic per joint, θ_j(u) = Σ c_jk·u^k with zero velocity and acceleration at both ends (the
/// minimum-jerk profile 10u³ − 15u⁴ + 6u⁵ scaled per joint), six coefficients per joint as a
/// polynomial planner stores them; Horner for θ, θ̇ and θ̈, all joints at once.
void BM_Quintic23(benchmark::State& state) {
  const Move move;
  const double d = kDuration_s;
  std::array<JointVector, 6> c;
  c[0] = move.start_deg;
  c[1] = c[2] = JointVector::Zero();
  c[3] = 10.0 * move.delta_deg;
  c[4] = -15.0 * move.delta_deg;
  c[5] = 6.0 * move.delta_deg;
  const auto t = instants(d);
  JointState out;
  std::size_t i = 0;
  for (auto _ : state) {
    const double u = t[i++ & (kInstants - 1)] / d;
    out.position_deg = c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))));
    out.velocity_deg_s =
        (c[1] + u * (2.0 * c[2] + u * (3.0 * c[3] + u * (4.0 * c[4] + u * (5.0 * c[5]))))) / d;
    out.acceleration_deg_s2 =
        (2.0 * c[2] + u * (6.0 * c[3] + u * (12.0 * c[4] + u * (20.0 * c[5])))) / (d * d);
    keep(out);
  }
}
BENCHMARK(BM_Quintic23);

/// A cubic Bézier per joint with control points θ0, θ0, θf, θf (zero end velocity; a cubic
/// cannot also zero the end acceleration), evaluated from the control points in Bernstein form:
/// B = Σ b_k(u)·P_k, B' = 3Σ b'_k·ΔP_k, B'' = 6Σ b''_k·Δ²P_k.
void BM_CubicBezier23(benchmark::State& state) {
  const Move move;
  const double d = kDuration_s;
  const std::array<JointVector, 4> p{move.start_deg, move.start_deg, move.end_deg, move.end_deg};
  const auto t = instants(d);
  JointState out;
  std::size_t i = 0;
  for (auto _ : state) {
    const double u = t[i++ & (kInstants - 1)] / d, v = 1.0 - u;
    out.position_deg = (v * v * v) * p[0] + (3.0 * u * v * v) * p[1] + (3.0 * u * u * v) * p[2] +
                       (u * u * u) * p[3];
    out.velocity_deg_s = ((3.0 * v * v) * (p[1] - p[0]) + (6.0 * u * v) * (p[2] - p[1]) +
                          (3.0 * u * u) * (p[3] - p[2])) /
                         d;
    out.acceleration_deg_s2 =
        ((6.0 * v) * (p[2] - 2.0 * p[1] + p[0]) + (6.0 * u) * (p[3] - 2.0 * p[2] + p[1])) / (d * d);
    keep(out);
  }
}
BENCHMARK(BM_CubicBezier23);

/// The same synchronisation trick applied to the polynomials: one scalar minimum-jerk phase,
/// then the 23 joints as for the sigmoid. Separates the cost of the shape from the per-joint work.
void BM_QuinticPhase23(benchmark::State& state) {
  const Move move;
  const double d = kDuration_s;
  const auto t = instants(d);
  JointState out;
  std::size_t i = 0;
  for (auto _ : state) {
    const double u = t[i++ & (kInstants - 1)] / d;
    const double p = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
    const double dp = u * u * (30.0 + u * (-60.0 + 30.0 * u)) / d;
    const double d2p = u * (60.0 + u * (-180.0 + 120.0 * u)) / (d * d);
    out.position_deg = move.start_deg + move.delta_deg * p;
    out.velocity_deg_s = move.delta_deg * dp;
    out.acceleration_deg_s2 = move.delta_deg * d2p;
    keep(out);
  }
}
BENCHMARK(BM_QuinticPhase23);

/// Only the tanh: where the sigmoid's time goes.
void BM_TanhAlone(benchmark::State& state) {
  const auto t = instants(kDuration_s);
  std::size_t i = 0;
  for (auto _ : state) {
    double y = std::tanh(t[i++ & (kInstants - 1)] * 0.37 - 2.99);
    benchmark::DoNotOptimize(y);
  }
}
BENCHMARK(BM_TanhAlone);

// --- the tabulated path of a map that is not affine
// --------------------------------------------------

/// The shipped map declared non-affine: the table's cost does not depend on the map's curvature,
/// and the plant's inverse-kinematics map (~20 µs a call) would only slow the setup.
class NonAffine final : public KinematicMap {
 public:
  explicit NonAffine(const KinematicMap& map) : map_(map) {}
  JointVector joints_deg(const TrunkPosture& p) const override { return map_.joints_deg(p); }
  const JointLimits& limits() const override { return map_.limits(); }
  bool affine() const override { return false; }

 private:
  const KinematicMap& map_;
};

/// Phase, table lookup and the chain rule θ̇ = θ'·ṗ, θ̈ = θ''·ṗ² + θ'·p̈.
void BM_Tabulated23(benchmark::State& state) {
  const NonAffine map(shipped_map());
  const JointPathTable table(map, kNeutral, {45.0, 0.0, 10.0},
                             static_cast<std::size_t>(state.range(0)));
  const SegmentPhase phase(kDuration_s);
  const auto t = instants(kDuration_s);
  JointState out;
  std::size_t i = 0;
  for (auto _ : state) {
    const PhaseState p = phase.at(t[i++ & (kInstants - 1)]);
    table.evaluate(p.p, p.dp_dt_per_s, p.d2p_dt2_per_s2, out.position_deg, out.velocity_deg_s,
                   out.acceleration_deg_s2);
    keep(out);
  }
}
BENCHMARK(BM_Tabulated23)->Arg(16)->Arg(32)->Arg(64);

// --- whole plans
// -----------------------------------------------------------------------------------

/// A plan like the lumbar mobilisation, repeated to `segments` segments.
Plan therapy(std::size_t segments) {
  const std::array<std::pair<TrunkPosture, double>, 8> pattern{{{{50.0, 0.0, 0.0}, 20.0},
                                                                {{50.0, 0.0, 0.0}, 3.0},
                                                                {kNeutral, 20.0},
                                                                {{-20.0, 0.0, 0.0}, 10.0},
                                                                {kNeutral, 10.0},
                                                                {{0.0, 15.0, 0.0}, 8.0},
                                                                {{45.0, 0.0, 10.0}, 20.0},
                                                                {kNeutral, 20.0}}};
  Plan plan;
  TrunkPosture at = kNeutral;
  double t = 0.0;
  for (std::size_t i = 0; i < segments; ++i) {
    const auto& [to, duration] = pattern[i % pattern.size()];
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
  return plan;
}

ReferenceTrajectory build(const Plan& plan, const KinematicMap& map) {
  Result<ReferenceTrajectory> result = ReferenceTrajectory::build(plan, map);
  if (!result.ok()) throw std::runtime_error(result.diagnostics.at(0).message);
  return std::move(*result.value);
}

/// ReferenceTrajectory::at with a cursor, t advancing by T = 0.01 s through a whole plan
/// (segment changes included), as the control loop calls it.
void run_at_100Hz(benchmark::State& state, const KinematicMap& map) {
  const Plan plan = therapy(64);
  const ReferenceTrajectory reference = build(plan, map);
  ReferenceCursor cursor;
  ReferenceSample out;
  long tick = 0;
  const long ticks = static_cast<long>(plan.duration_s() / 0.01);
  for (auto _ : state) {
    reference.at(static_cast<double>(tick) * 0.01, cursor, out);
    if (++tick == ticks) tick = 0;
    benchmark::DoNotOptimize(out.position_deg.data());
    benchmark::DoNotOptimize(out.velocity_deg_s.data());
    benchmark::DoNotOptimize(out.acceleration_deg_s2.data());
    benchmark::ClobberMemory();
  }
}

/// The control loop on the shipped (linear) map. The headline number.
void BM_ReferenceCursor100Hz(benchmark::State& state) {
  run_at_100Hz(state, shipped_map());
}
BENCHMARK(BM_ReferenceCursor100Hz);

/// The same loop over a non-affine map's tables.
void BM_ReferenceCursor100HzTabulated(benchmark::State& state) {
  run_at_100Hz(state, NonAffine(shipped_map()));
}
BENCHMARK(BM_ReferenceCursor100HzTabulated);

/// Random access, binary search over 10,000 segments.
void BM_ReferenceRandomAccess(benchmark::State& state) {
  const Plan plan = therapy(10'000);
  const ReferenceTrajectory reference = build(plan, shipped_map());
  const auto t = instants(plan.duration_s());
  ReferenceSample out;
  std::size_t i = 0;
  for (auto _ : state) {
    reference.at(t[i++ & (kInstants - 1)], out);
    benchmark::DoNotOptimize(out.position_deg.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ReferenceRandomAccess);

/// Building the references of a plan (what parse + check + plan of a long script adds).
void BM_BuildReferences(benchmark::State& state) {
  const Plan plan = therapy(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    Result<ReferenceTrajectory> reference = ReferenceTrajectory::build(plan, shipped_map());
    benchmark::DoNotOptimize(reference.value->segment_count());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_BuildReferences)->Arg(10'000)->Unit(benchmark::kMicrosecond);

/// The same with tables (8 distinct movements in the pattern, shared by their repeats).
void BM_BuildReferencesTabulated(benchmark::State& state) {
  const Plan plan = therapy(static_cast<std::size_t>(state.range(0)));
  const NonAffine map(shipped_map());
  for (auto _ : state) {
    Result<ReferenceTrajectory> reference = ReferenceTrajectory::build(plan, map);
    benchmark::DoNotOptimize(reference.value->segment_count());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_BuildReferencesTabulated)->Arg(10'000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace dorsa::engine

BENCHMARK_MAIN();
