// The sensor chain's Kalman filter (engine/control/chain_kalman_filter.hpp) against known
// answers: a signal with a known derivative, read through an ideal sensor and through the real
// measurement chain of the plant (engine/plant/sensor_chain: 25 Hz RC at the plant step, the
// 10-bit ADC with its noise, the two-sample mean), beside the implicit super-twisting
// differentiator on the same readings.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "engine/control/chain_kalman_filter.hpp"
#include "engine/control/super_twisting_differentiator.hpp"
#include "engine/loop/simulation.hpp"
#include "engine/plant/sensor_chain.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"
#include "tests/plant/plant_test_support.hpp"

namespace dorsa::engine {
namespace {

constexpr double kT = 0.01;
constexpr double kStep = 0.001;  // the plant's step: the RC stage is followed at it

/// A therapy-like move: 20° · sin(2π t / 6 s) (peak 20.9 deg/s), with its derivatives.
struct Signal {
  double amplitude = 20.0;
  double omega = 2.0 * std::numbers::pi / 6.0;
  double x(double t) const { return amplitude * std::sin(omega * t); }
  double v(double t) const { return amplitude * omega * std::cos(omega * t); }
  double a(double t) const { return -amplitude * omega * omega * std::sin(omega * t); }
};

struct Figures {
  double velocity_rms = 0.0, velocity_max = 0.0;
  double angle_mean = 0.0;  ///< mean of estimate − truth: a lag shows as a bias ∝ v
  double lag_mean = 0.0;    ///< mean of (measurement − truth)·sign(v)
};

JointLimits joint_limits() {
  auto map = load_linear_kinematic_map(plant_testing::models_dir() / kKinematicMapFileName);
  EXPECT_TRUE(map.ok());
  return map.value->limits();
}

SensorSettings shipped() {
  auto s = load_sensor_settings(plant_testing::models_dir() / kSensorsFile);
  EXPECT_TRUE(s.ok());
  return s.ok() ? *s.value : SensorSettings{};
}

/// Runs the real chain on joint theta12 (the coarsest pot, 0.146° a step) for 20 s and feeds
/// every reading to the chain filter (kinematic: the signal's acceleration is the known input)
/// and to the implicit STD; figures over t ≥ 2 s.
struct ChainRun {
  Figures kalman, std_implicit;
};

ChainRun run_chain(const SensorSettings& settings, bool noise, std::uint64_t seed,
                   ChainKalmanTuning tuning = {}) {
  const std::size_t j = *joint_index("theta12");
  const auto j_index = static_cast<Eigen::Index>(j);
  const JointLimits range = joint_limits();
  SensorChain chain(settings, range, kStep, seed, noise);
  const Signal f;
  const double mid = 0.5 * (range[j].min_deg + range[j].max_deg);
  JointVector angle = JointVector::Constant(0.0);
  for (std::size_t i = 0; i < kJointCount; ++i)
    angle[static_cast<Eigen::Index>(i)] = 0.5 * (range[i].min_deg + range[i].max_deg);
  angle[j_index] = mid + f.x(0.0);
  chain.reset(angle, PadCellForces{});
  SensorFrame frame = chain.sample(0.0);

  const ChainKalmanFilter kalman(sensor_channels(settings)[j], tuning, kT);
  ChainKalmanState ks = kalman.start(frame.angle_deg[j_index] - mid, f.v(0.0));
  const SuperTwistingDifferentiator stdiff(SuperTwistingGains::levant(200.0),
                                           Discretization::implicit_euler, kT);
  SuperTwistingState ss =
      SuperTwistingDifferentiator::start(frame.angle_deg[j_index] - mid, f.v(0.0));
  ChainRun out;
  double n = 0.0, kv2 = 0.0, sv2 = 0.0, kmean = 0.0, smean = 0.0, lag = 0.0;
  const int ticks = 2000;
  for (int k = 1; k <= ticks; ++k) {
    const double t0 = (k - 1) * kT;
    for (int i = 1; i <= 10; ++i) {
      angle[j_index] = mid + f.x(t0 + i * kStep);
      chain.track(angle, PadCellForces{});
    }
    const double t = k * kT;
    frame = chain.sample(t);
    const double measured = frame.angle_deg[j_index] - mid;
    kalman.step(ks, measured, f.a(t0));
    stdiff.step(ss, measured, f.a(t0));
    if (t < 2.0) continue;
    const double kv = ks.velocity_deg_s() - f.v(t);
    const double sv = ss.derivative - f.v(t);
    n += 1.0;
    kv2 += kv * kv;
    sv2 += sv * sv;
    out.kalman.velocity_max = std::max(out.kalman.velocity_max, std::abs(kv));
    out.std_implicit.velocity_max = std::max(out.std_implicit.velocity_max, std::abs(sv));
    kmean += (ks.angle_deg() - f.x(t)) * (f.v(t) > 0 ? 1.0 : -1.0);
    smean += (ss.estimate - f.x(t)) * (f.v(t) > 0 ? 1.0 : -1.0);
    lag += (measured - f.x(t)) * (f.v(t) > 0 ? 1.0 : -1.0);
  }
  out.kalman.velocity_rms = std::sqrt(kv2 / n);
  out.std_implicit.velocity_rms = std::sqrt(sv2 / n);
  out.kalman.angle_mean = kmean / n;
  out.std_implicit.angle_mean = smean / n;
  out.kalman.lag_mean = out.std_implicit.lag_mean = lag / n;
  return out;
}

TEST(ChainKalmanFilter, ExactOnAnIdealSensorWithTheKnownAcceleration) {
  // No filters, a vanishing step: the known input makes the model exact but for the held
  // acceleration within a tick, so both estimates sit on the signal.
  const Signal f;
  const ChainKalmanFilter kalman(SensorChannel{}, ChainKalmanTuning{}, kT);
  ChainKalmanState s = kalman.start(f.x(0.0), f.v(0.0));
  double worst_x = 0.0, worst_v = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    const double t = k * kT;
    // The mean acceleration over the tick: what a held input must be for θ and ω to be exact.
    const double mean_a = (f.v(t) - f.v(t - kT)) / kT;
    kalman.step(s, f.x(t), mean_a);
    worst_x = std::max(worst_x, std::abs(s.angle_deg() - f.x(t)));
    worst_v = std::max(worst_v, std::abs(s.velocity_deg_s() - f.v(t)));
  }
  EXPECT_LT(worst_x, 1e-6);
  EXPECT_LT(worst_v, 1e-3);
}

TEST(ChainKalmanFilter, ExactOnANoiseFreeChainWithFiltersButNoQuantization) {
  // The RC stage and the two-sample mean alone are linear and known: the filter inverts them.
  SensorSettings s = shipped();
  s.pot_adc_bits = 24;
  const ChainRun r = run_chain(s, false, 1);
  EXPECT_LT(r.kalman.velocity_rms, 0.02);
  // Within a twentieth of the lag: the plant follows its RC stage at 1 ms steps, the filter
  // models the continuous one.
  EXPECT_LT(std::abs(r.kalman.angle_mean), 0.01);
  // The measurement itself lags: ≈ 11 ms × the mean |speed| (13.3 deg/s) behind.
  EXPECT_LT(r.kalman.lag_mean, -0.1);
}

TEST(ChainKalmanFilter, ShippedChainBeatsTheImplicitDifferentiatorAndHasNoLag) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const ChainRun r = run_chain(shipped(), true, seed);
    EXPECT_LT(r.kalman.velocity_rms, 0.5) << "seed " << seed;
    EXPECT_LT(r.kalman.velocity_rms, 0.5 * r.std_implicit.velocity_rms) << "seed " << seed;
    // The implicit STD follows the lagging reading; the chain filter the joint.
    EXPECT_LT(std::abs(r.kalman.angle_mean), 0.02) << "seed " << seed;
    EXPECT_LT(r.std_implicit.angle_mean, -0.1) << "seed " << seed;
  }
}

}  // namespace
}  // namespace dorsa::engine
