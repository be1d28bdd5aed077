// A test plant for the control loop: 23 independent joints, each a geared DC motor
// (engine/model/dc_motor.hpp) on an inertia, sensed exactly. Small enough to be exact and fast
// (a tick costs microseconds), with knobs for what a real plant can do to the loop: pad forces,
// a blocked joint, a sensor link that stops delivering frames, a reading that is no number, a
// driver that reports a fault. It logs every duty vector that reached it, so that tests can say
// what the motors were given, not only what the loop recorded.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "engine/model/nominal_model.hpp"
#include "engine/model/plant.hpp"
#include "engine/plant/joint_motors.hpp"

namespace dorsa::engine::testing {

inline constexpr double kRadPerDeg = 0.017453292519943295;

class IndependentJointsPlant final : public SimulatedPlant {
 public:
  /// One duty vector as it reached the motors, at the plant's time.
  struct Actuation {
    double t_s;
    JointVector duty;
  };

  /// `link_inertia_kg_m2` is each joint's load; the motor's reflected rotor inertia is added.
  IndependentJointsPlant(const JointMotors& motors, const JointVector& link_inertia_kg_m2,
                         double step_s = 0.001)
      : motors_(motors), step_s_(step_s) {
    for (std::size_t j = 0; j < kJointCount; ++j)
      inertia_kg_m2_[j] = link_inertia_kg_m2[j] + motors[j].reflected_inertia_kg_m2();
    actuations_.reserve(1 << 16);
  }

  SensorFrame sense() override {
    if (!frozen_) {
      frame_.t_s = t_s_;
      frame_.angle_deg = angle_deg_;
      frame_.angle_deg += reading_offset_deg_;
      if (corrupt_joint_ < kJointCount)
        frame_.angle_deg[corrupt_joint_] = std::numeric_limits<double>::quiet_NaN();
      frame_.pad_force_N = pad_force_N_;
      frame_.sequence = sequence_;
    }
    return frame_;
  }

  void actuate(const JointVector& duty) override {
    duty_ = duty;
    actuations_.push_back({t_s_, duty});
  }

  /// Semi-implicit Euler at step_s: J ω̇ = τ(d, 0) − c·ω with the back-EMF damping c implicit.
  void advance(double dt_s) override {
    const auto steps = static_cast<long>(std::lround(dt_s / step_s_));
    for (long s = 0; s < steps; ++s) {
      for (std::size_t j = 0; j < kJointCount; ++j) {
        if (j == blocked_joint_) {
          velocity_deg_s_[j] = 0.0;
          continue;
        }
        const DcMotor& m = motors_[j];
        const double drive = m.joint_torque_N_m(duty_[j], 0.0) / inertia_kg_m2_[j];
        const double damping = m.back_emf_damping_N_m_s() / inertia_kg_m2_[j];
        const double w_rad_s =
            (velocity_deg_s_[j] * kRadPerDeg + step_s_ * drive) / (1.0 + step_s_ * damping);
        velocity_deg_s_[j] = w_rad_s / kRadPerDeg;
        angle_deg_[j] += step_s_ * velocity_deg_s_[j];
      }
      t_s_ += step_s_;
    }
    if (!frozen_) ++sequence_;
  }

  PlantHealth health() const override { return health_; }

  PlantTruth truth() const override {
    PlantTruth t;
    t.angle_deg = angle_deg_;
    t.velocity_deg_s = velocity_deg_s_;
    t.pad_force_N = pad_force_N_;
    return t;
  }

  // What the world does to the orthosis (tests call these between ticks).
  void set_pad_force(std::size_t pad, double force_N) { pad_force_N_[pad] = force_N; }
  void block_joint(std::size_t joint) { blocked_joint_ = joint; }
  /// The sensor link stops: sense() repeats the last frame and its sequence number.
  void freeze_sensors() { frozen_ = true; }
  void corrupt_reading(std::size_t joint) { corrupt_joint_ = joint; }
  /// The reading of a joint off its truth by this much (a sensor's flicker, an offset).
  void offset_reading(std::size_t joint, double offset_deg) {
    reading_offset_deg_[static_cast<Eigen::Index>(joint)] = offset_deg;
  }
  void report_fault(PlantFault fault, std::string_view detail) { health_ = {fault, detail}; }

  [[nodiscard]] const std::vector<Actuation>& actuations() const { return actuations_; }
  [[nodiscard]] const JointVector& inertia_kg_m2() const { return inertia_kg_m2_; }
  [[nodiscard]] double time_s() const { return t_s_; }

 private:
  JointMotors motors_;
  double step_s_;
  JointVector inertia_kg_m2_ = JointVector::Ones();
  JointVector angle_deg_ = JointVector::Zero();
  JointVector velocity_deg_s_ = JointVector::Zero();
  JointVector duty_ = JointVector::Zero();
  PadForces pad_force_N_{};
  JointVector reading_offset_deg_ = JointVector::Zero();
  double t_s_ = 0.0;
  std::uint32_t sequence_ = 1;
  SensorFrame frame_;
  bool frozen_ = false;
  std::size_t blocked_joint_ = kJointCount;  ///< none
  std::size_t corrupt_joint_ = kJointCount;  ///< none
  PlantHealth health_;
  std::vector<Actuation> actuations_;
};

/// The nominal model of that plant, exactly: its inertias, no bias (no gravity, no friction),
/// no patient. Counts its evaluations.
class IndependentJointsModel final : public NominalModel {
 public:
  explicit IndependentJointsModel(const JointVector& inertia_kg_m2)
      : inertia_kg_m2_(inertia_kg_m2) {}

  void evaluate(const JointVector&, const JointVector&, const PadForces&,
                NominalTerms& out) override {
    out.inertia_kg_m2 = inertia_kg_m2_;
    out.bias_N_m.setZero();
    out.patient_N_m.setZero();
    ++evaluations_;
  }

  [[nodiscard]] std::size_t evaluations() const { return evaluations_; }

 private:
  JointVector inertia_kg_m2_;
  std::size_t evaluations_ = 0;
};

}  // namespace dorsa::engine::testing
