// Eq. 11 for one joint: from one tick's reference, measurement and nominal model terms to a PWM
// duty cycle. The error δ_a = measured − reference is differentiated (the paper differentiates
// the tracking error, eq. 16); a feedback law turns (δ_a, δ̂_b) into a corrective duty, and the
// model terms turn the reference acceleration into the duty that tracks it:
//   duty = (ẍ* − f_i − p_i) / g_i  +  twisting(δ_a, δ̂_b)  +  linear(δ_a, δ̂_b, ∫δ_a),
// clamped to [−1, 1] (the supply). docs/control.md derives every term.
#pragma once

#include "dsl/plan/control_term.hpp"
#include "engine/control/chain_kalman_filter.hpp"
#include "engine/control/filtered_difference.hpp"
#include "engine/control/joint_dynamics.hpp"
#include "engine/control/super_twisting_differentiator.hpp"
#include "engine/control/twisting_controller.hpp"
#include "engine/model/dc_motor.hpp"

namespace dorsa::engine {

enum class RateEstimator : std::uint8_t {
  super_twisting,       ///< the STD of eq. 16 / 29 (ERRATA signs)
  filtered_difference,  ///< backward difference through a low-pass (the PD baseline of Fig. 11)
  chain_kalman,         ///< Kalman filter modelling the sensor chain (chain_kalman_filter.hpp)
};

/// Which error the feedback acts on.
enum class ErrorSignal : std::uint8_t {
  measured,   ///< δ_a from the potentiometer, as eq. 11
  estimated,  ///< the estimator's δ̂_a (implicit STD: the measurement pulled onto a
              ///< consistent trajectory, which keeps single ADC steps out of the sign; the
              ///< chain's Kalman filter: the joint now, not the sensors' lagging reading)
};

/// One joint's settings, every group override applied. The gains come in two kinds of units so
/// that one set fits every joint (docs/control.md, "Gain scaling"):
///  - authority, as shares of the joint's duty range: the twisting gains r = r_duty·g_i (eq. 12
///    with k̄ = −r), the differentiator's bound L = L_duty·g_i, the integral's clamp;
///  - dynamics, as a velocity loop: a duty buys ω_nl·duty of speed on a back-EMF-damped joint,
///    so the linear terms are duty = −(k_p δ_a + k_d δ̂_b + k_i ∫δ_a) / ω_nl, i.e. an error of 1°
///    asks for a correcting speed of k_p °/s whatever the motor and gearbox.
struct JointControlSettings {
  Discretization law_scheme = Discretization::explicit_euler;  ///< of the twisting terms
  ErrorSignal error_signal = ErrorSignal::measured;
  double r1_duty = 0.0;    ///< r1 / g_i: twisting gain on sign(δ_a); 0 with r2 = 0 for none
  double r2_duty = 0.0;    ///< r2 / g_i: twisting gain on sign(δ̂_b)
  double kp_per_s = 0.0;   ///< k_p: proportional (eq. 23's −k_a, in velocity-loop units)
  double kd = 0.0;         ///< k_d: on δ̂_b, in units of the back-EMF's own damping
  double ki_per_s2 = 0.0;  ///< k_i: integral of δ_a; 0 switches it off
  double integral_limit_duty = 0.0;  ///< anti-windup clamp of the integral's duty

  bool model_terms = true;            ///< f_i of eq. 11 (bias/gravity, back-EMF along ẋ*)
  bool reference_feedforward = true;  ///< ẍ* (h_i of eq. 15) through 1/g_i
  bool patient_compensation = true;   ///< u_{i,f} = −p_i (eq. 11, 30)

  RateEstimator rate_estimator = RateEstimator::super_twisting;
  Discretization differentiator_scheme = Discretization::explicit_euler;
  bool differentiator_feed = true;     ///< feed the model's predicted error acceleration
  double lipschitz_duty = 0.003;       ///< L / g_i (l_a = 1.5√L, l_b = 1.1 L)
  double derivative_cutoff_Hz = 10.0;  ///< filtered difference only
  ChainKalmanTuning kalman;            ///< chain_kalman only
  /// chain_kalman fed the model's prediction only: cancel its estimate d̂ of what the model
  /// misses, duty −d̂/g_i (a disturbance observer), so the feedback only covers its error.
  bool disturbance_observer = false;
};

/// The duty each part of eq. 11 asked for in one tick (before the supply's clamp): what the
/// report's term shares are made of.
struct JointTerms {
  double model_duty = 0.0;     ///< f_i, h_i, u_f: the nominal model's feedforward
  double linear_duty = 0.0;    ///< k_p, k_d
  double integral_duty = 0.0;  ///< k_i
  double sliding_duty = 0.0;   ///< the twisting terms r1, r2
  double observer_duty = 0.0;  ///< −d̂/g_i

  /// The same in kControlTerms order (dsl/plan/control_term.hpp), as the telemetry records it.
  [[nodiscard]] PerControlTerm by_term() const {
    PerControlTerm t{};
    t[static_cast<std::size_t>(ControlTerm::model)] = model_duty;
    t[static_cast<std::size_t>(ControlTerm::linear)] = linear_duty;
    t[static_cast<std::size_t>(ControlTerm::integral)] = integral_duty;
    t[static_cast<std::size_t>(ControlTerm::sliding)] = sliding_duty;
    t[static_cast<std::size_t>(ControlTerm::observer)] = observer_duty;
    return t;
  }
};

/// One joint's memory between ticks.
struct JointControlState {
  SuperTwistingState differentiator;
  FilteredDifferenceState difference;
  ChainKalmanState kalman;
  double integral_duty = 0.0;  ///< the integral term's duty: the estimate of unmodelled load
  double predicted_error_acceleration_deg_s2 = 0.0;  ///< the feed for the next tick
  double known_acceleration_deg_s2 = 0.0;            ///< the chain filter's input for the next tick
  bool started = false;  ///< false until the first measurement after a reset
};

/// One tick's inputs for one joint: reference (deg, deg/s, deg/s²), measurement (deg) and the
/// nominal model's terms (SI, nominal_terms.hpp).
struct JointInput {
  double reference_deg = 0.0;
  double reference_velocity_deg_s = 0.0;
  double reference_acceleration_deg_s2 = 0.0;
  double measured_deg = 0.0;
  double inertia_kg_m2 = 1.0;  ///< M_ii
  double bias_N_m = 0.0;       ///< gravity + Coriolis + passive
  double patient_N_m = 0.0;    ///< τ_r,i = (Jᵀ f_ext)_i from the pad sensors
};

struct JointOutput {
  double duty = 0.0;              ///< what the bridge gets, in [−1, 1]
  double unclamped_duty = 0.0;    ///< what the law asked for
  double error_deg = 0.0;         ///< δ_a = measured − reference
  double error_rate_deg_s = 0.0;  ///< δ̂_b
  double velocity_deg_s = 0.0;    ///< estimated joint speed ẋ* + δ̂_b
  bool saturated = false;         ///< the supply limited the command
  JointTerms terms;
};

/// Immutable: the settings, the motor and T. The state is passed in (mjModel / mjData).
class JointController {
 public:
  /// The motor must be a real one (positive K_t, K_e, R, gear, supply): the gain scaling
  /// divides by its no-load speed and torque; ControllerSet checks this with a diagnostic.
  /// `sensor` is what the chain filter (RateEstimator::chain_kalman) models.
  JointController(const JointControlSettings& settings, const DcMotor& motor, double sample_s,
                  const SensorChannel& sensor = {});

  /// One tick. The first call after reset() starts the estimates from this measurement.
  JointOutput step(JointControlState& state, const JointInput& input) const;

  const JointControlSettings& settings() const { return settings_; }
  const DcMotor& motor() const { return motor_; }
  double sample_s() const { return sample_s_; }

 private:
  JointControlSettings settings_;
  DcMotor motor_;
  double sample_s_;
  double per_no_load_speed_;       ///< 1 / ω_nl in duty per (deg/s)
  double torque_per_duty_N_m_;     ///< the motor's ∂τ/∂d, once
  double back_emf_damping_N_m_s_;  ///< and its −∂τ/∂ω
  SuperTwistingDifferentiator differentiator_;
  FilteredDifference difference_;
  ChainKalmanFilter kalman_;
};

}  // namespace dorsa::engine
