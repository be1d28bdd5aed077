// A single geared DC-motor joint with a 10-bit potentiometer, for closed-loop tests of the joint
// controllers: the study plant of docs/control.md ("Single-joint studies"). Not the MuJoCo plant;
// small enough to be exact and fast.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <string_view>

#include <gtest/gtest.h>

#include "dsl/plan/joints.hpp"
#include "engine/control/joint_controller.hpp"
#include "engine/model/dc_motor.hpp"
#include "engine/plant/joint_motors.hpp"
#include "tests/support/sigmoid_move.hpp"

namespace dorsa::engine::testing {

inline constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

/// The orthosis's drives as shipped (models/motors.toml): a test of the joint controllers claims
/// properties of this orthosis, so it runs them on its motors, not on a design of its own.
inline DcMotor shipped_motor(std::string_view joint) {
  const Result<JointMotors> motors = load_joint_motors(DORSA_SOURCE_DIR "/models/motors.toml");
  const std::optional<std::size_t> j = joint_index(joint);
  if (!motors.ok() || !j) {
    ADD_FAILURE() << "models/motors.toml does not load, or no joint " << joint;
    return {};
  }
  return (*motors.value)[*j];
}

/// The column's drive (alpha1's group).
inline DcMotor column_motor() {
  return shipped_motor("alpha1");
}

/// The arms' drive (theta11's group).
inline DcMotor arm_motor() {
  return shipped_motor("theta11");
}

/// The sensor chain's parameters (defaults: the prototype's, §3.2).
struct SensorSpec {
  double noise_deg = 0.05;           ///< uniform in [−noise, noise]
  double step_deg = 300.0 / 1024.0;  ///< 10-bit ADC over 300°; 0 for an ideal one
  double cutoff_Hz = 25.0;           ///< analog + digital low-pass; 0 for none
};

/// The potentiometer chain of §3.2: a 25 Hz first-order low-pass, ±noise, a 10-bit ADC over a
/// 300° track (0.293° steps). Noise from mt19937's raw output (portable, unlike the
/// distributions): a uniform in [−noise, noise].
struct Potentiometer {
  double noise_deg = 0.05;
  double step_deg = 300.0 / 1024.0;
  double cutoff_Hz = 25.0;
  std::mt19937 rng{1};
  double filtered_deg = 0.0;

  void filter(double angle_deg, double dt_s) {
    if (cutoff_Hz <= 0.0) {
      filtered_deg = angle_deg;
      return;
    }
    filtered_deg +=
        -std::expm1(-2.0 * 3.14159265358979323846 * cutoff_Hz * dt_s) * (angle_deg - filtered_deg);
  }
  double read() {
    const double u = static_cast<double>(rng()) / 4294967296.0;  // [0, 1)
    const double noisy = filtered_deg + noise_deg * (2.0 * u - 1.0);
    return step_deg > 0.0 ? std::round(noisy / step_deg) * step_deg : noisy;
  }
};

/// What the plant does that the nominal model does not know.
struct JointWorld {
  double nominal_inertia_kg_m2 = 0.4;  ///< M_ii the controller is told (armature included)
  double inertia_error = 0.2;          ///< the true M_ii is (1 + error) × nominal
  double gravity_N_m = 5.0;            ///< bias = gravity·sin(q + 0.3 rad); nominal 20 % low
  double gravity_error = 0.2;
  double friction_N_m = 0.6;           ///< Coulomb friction in the gear, unmodelled
  double load_N_m = 0.0;               ///< constant unmeasured load torque
  double stiffness_N_m_per_rad = 0.0;  ///< unmeasured spring towards q = 0
};

/// The reference: a sigmoid 0 → 45° over 6 s with the project's steepness k·d = 4·acosh(10),
/// then a hold to 10 s.
struct RunFigures {
  double max_error_deg = 0.0;             ///< max |true − reference| for t ≥ 2 s
  double hold_dither_deg = 0.0;           ///< standard deviation of the true angle over the hold
  double velocity_error_rms_deg_s = 0.0;  ///< estimate vs truth, t ≥ 2 s
  int saturated_ticks = 0;
};

inline RunFigures run_single_joint(const JointControlSettings& settings, const DcMotor& motor,
                                   const JointWorld& world, const SensorSpec& spec = {},
                                   std::uint32_t seed = 1, double duration_s = 10.0) {
  constexpr double T = 0.01;
  constexpr int kSubsteps = 20;  // 0.5 ms: the back-EMF's time constant is ≥ 10 ms
  const JointController controller(settings, motor, T);
  JointControlState state;
  const SigmoidMove reference{0.0, 45.0, SegmentPhase(6.0)};  // k·d = 4·acosh(10)
  Potentiometer sensor;
  sensor.noise_deg = spec.noise_deg;
  sensor.step_deg = spec.step_deg;
  sensor.cutoff_Hz = spec.cutoff_Hz;
  sensor.rng.seed(seed);
  const double true_inertia = world.nominal_inertia_kg_m2 * (1.0 + world.inertia_error);
  double q_deg = 0.0, w_deg_s = 0.0;
  RunFigures figures;
  double velocity_sq = 0.0, hold_sum = 0.0, hold_sq = 0.0;
  int velocity_n = 0, hold_n = 0;
  const int ticks = static_cast<int>(std::lround(duration_s / T));
  for (int k = 0; k <= ticks; ++k) {
    const double t = k * T;
    const SigmoidState r = t < 6.0 ? reference.state(t) : SigmoidState{45.0, 0.0, 0.0};
    const double measured = sensor.read();
    const double nominal_bias =
        world.gravity_N_m * std::sin(measured * kRadPerDeg + 0.3);  // at the measured posture
    const JointOutput out =
        controller.step(state, {r.position, r.velocity, r.acceleration, measured,
                                world.nominal_inertia_kg_m2, nominal_bias, 0.0});
    figures.saturated_ticks += out.saturated ? 1 : 0;
    if (t >= 2.0) {
      figures.max_error_deg = std::max(figures.max_error_deg, std::abs(q_deg - r.position));
      velocity_sq += std::pow(out.velocity_deg_s - w_deg_s, 2);
      ++velocity_n;
    }
    if (t >= 7.5) {
      hold_sum += q_deg;
      hold_sq += q_deg * q_deg;
      ++hold_n;
    }
    // The true joint: M q̈ = τ_motor − bias − friction + load − K q, the back-EMF implicit.
    const double h = T / kSubsteps;
    for (int j = 0; j < kSubsteps; ++j) {
      const double q = q_deg * kRadPerDeg;
      const double torque = motor.joint_torque_N_m(out.duty, 0.0) -
                            world.gravity_N_m * (1.0 + world.gravity_error) * std::sin(q + 0.3) -
                            world.friction_N_m * std::tanh(w_deg_s / 0.5) + world.load_N_m -
                            world.stiffness_N_m_per_rad * q;
      const double damping = motor.back_emf_damping_N_m_s() / true_inertia;
      w_deg_s = (w_deg_s + h * torque / true_inertia / kRadPerDeg) / (1.0 + h * damping);
      q_deg += h * w_deg_s;
      sensor.filter(q_deg, h);
    }
  }
  figures.velocity_error_rms_deg_s = std::sqrt(velocity_sq / velocity_n);
  const double mean = hold_sum / hold_n;
  figures.hold_dither_deg = std::sqrt(std::max(0.0, hold_sq / hold_n - mean * mean));
  return figures;
}

}  // namespace dorsa::engine::testing
