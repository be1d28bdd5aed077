#include "engine/control/joint_controller.hpp"

#include <algorithm>
#include <cmath>

#include "engine/control/sign.hpp"

namespace dorsa::engine {

JointController::JointController(const JointControlSettings& settings, const DcMotor& motor,
                                 double sample_s, const SensorChannel& sensor)
    : settings_(settings),
      motor_(motor),
      sample_s_(sample_s),
      per_no_load_speed_(1.0 / (motor.no_load_speed_rad_s() * kDegPerRad)),
      torque_per_duty_N_m_(motor.torque_per_duty_N_m()),
      back_emf_damping_N_m_s_(motor.back_emf_damping_N_m_s()),
      // The gains for g_i = 1; step() scales L by the joint's g_i of the tick (eq. 16).
      differentiator_(SuperTwistingGains::levant(settings.lipschitz_duty),
                      settings.differentiator_scheme, sample_s),
      difference_(settings.derivative_cutoff_Hz, sample_s),
      kalman_(sensor, settings.kalman, sample_s) {}

JointOutput JointController::step(JointControlState& state, const JointInput& in) const {
  const JointControlSettings& s = settings_;
  const double T = sample_s_;
  const JointDynamics model = JointDynamics::of(torque_per_duty_N_m_, back_emf_damping_N_m_s_,
                                                in.inertia_kg_m2, in.bias_N_m, in.patient_N_m);
  const double g = model.gain_deg_s2;
  const double per_g = 1.0 / g;  // duty per deg/s²
  const double error = in.measured_deg - in.reference_deg;
  const bool sta = s.rate_estimator == RateEstimator::super_twisting;
  const bool kalman = s.rate_estimator == RateEstimator::chain_kalman;

  // δ̂_b. At the first measurement the joint is taken to be at rest: the estimate starts on the
  // measured error with rate −ẋ*, so that nothing jumps.
  if (!state.started) {
    state.differentiator = SuperTwistingDifferentiator::start(error, -in.reference_velocity_deg_s);
    state.difference = FilteredDifference::start(error, -in.reference_velocity_deg_s);
    state.kalman = kalman_.start(in.measured_deg);
    state.integral_duty = 0.0;
    state.predicted_error_acceleration_deg_s2 = 0.0;
    state.known_acceleration_deg_s2 = 0.0;
    state.started = true;
  } else if (sta) {
    const double feed = s.differentiator_feed ? state.predicted_error_acceleration_deg_s2 : 0.0;
    differentiator_.step(state.differentiator, error, feed,
                         SuperTwistingGains::levant(s.lipschitz_duty * g));
  } else if (kalman) {
    // The chain filter estimates the joint itself (not its error): the reference's acceleration,
    // or the model's prediction, is its known input.
    kalman_.step(state.kalman, in.measured_deg, state.known_acceleration_deg_s2);
  } else {
    difference_.step(state.difference, error);
  }
  const double rate = sta      ? state.differentiator.derivative
                      : kalman ? state.kalman.velocity_deg_s() - in.reference_velocity_deg_s
                               : state.difference.derivative;
  double e = error;
  if (s.error_signal == ErrorSignal::estimated) {
    if (sta) e = state.differentiator.estimate;
    if (kalman) e = state.kalman.angle_deg() - in.reference_deg;
  }
  const double velocity = in.reference_velocity_deg_s + rate;

  // Feedback, in duty. Linear terms (eq. 23) as a velocity loop: k_p °/s of correcting speed per
  // degree of error, ω_nl °/s per unit duty.
  JointTerms terms;
  terms.linear_duty = -(s.kp_per_s * e + s.kd * rate) * per_no_load_speed_;
  if (s.r1_duty != 0.0 || s.r2_duty != 0.0) {
    // Eq. 11 / 12: k_a sign δ_a + k_b sign δ̂_b with k_a = −r1 / g_i, i.e. −r1_duty sign δ_a.
    terms.sliding_duty =
        s.law_scheme == Discretization::explicit_euler
            ? explicit_twisting(e, rate, {s.r1_duty, s.r2_duty})
            : implicit_twisting(e, rate, {s.r1_duty * g, s.r2_duty * g}, T) * per_g;
  }

  // Model terms (eq. 11, 15): the duty with which the nominal joint follows ẍ*, carries its bias
  // and the measured patient force. f_i's back-EMF part is taken at the reference speed: along
  // the error, −b·δ_b is the motor's own dissipation, which the loop keeps rather than replaces
  // by a noisy estimate (docs/control.md, "Why f_i at ẋ*").
  double model_duty = 0.0;
  if (s.reference_feedforward) model_duty += in.reference_acceleration_deg_s2 * per_g;
  if (s.model_terms) model_duty -= model.f_deg_s2(in.reference_velocity_deg_s) * per_g;
  if (s.patient_compensation) model_duty -= model.patient_deg_s2 * per_g;  // u_{i,f} = −p_i
  terms.model_duty = model_duty;
  // The disturbance observer: d̂ is the joint acceleration the model did not predict.
  if (kalman && s.disturbance_observer)
    terms.observer_duty = -state.kalman.disturbance_deg_s2() * per_g;
  terms.integral_duty = state.integral_duty;
  const double feedback = terms.linear_duty + terms.sliding_duty + terms.observer_duty;

  const double unclamped = model_duty + feedback + state.integral_duty;
  const double applied = std::clamp(unclamped, -1.0, 1.0);
  const double disturbance_duty = -state.integral_duty;  // what the integral has learned

  // Integral action in duty (a constant load torque is a constant duty whatever M_ii), frozen
  // while the supply saturates in the direction it would push (anti-windup), and clamped.
  if (s.ki_per_s2 != 0.0) {
    const double increment = -s.ki_per_s2 * T * e * per_no_load_speed_;
    const bool winds_up =
        (unclamped > 1.0 && increment > 0.0) || (unclamped < -1.0 && increment < 0.0);
    if (!winds_up)
      state.integral_duty = std::clamp(state.integral_duty + increment, -s.integral_limit_duty,
                                       s.integral_limit_duty);
  }

  // The differentiator's known input for the next tick (ERRATA: feed = u − h): the error
  // acceleration the nominal model predicts for the duty just applied, the integral's share
  // counted as the load it cancels (else the feed would be off by exactly that load). Averaged
  // over the tick: the back-EMF relaxes the speed within T (b/M·T ≈ 0.4–0.8 on the orthosis's
  // drives), and the mean of c − a·ω(t) over the tick is (c − a·ω₀)·(1 − e^(−aT))/(aT); the
  // Euler value would overshoot and, for aT > 2, make the prediction unstable.
  if (sta && s.differentiator_feed) {
    const double aT = model.damping_per_s * T;
    const double hold = aT > 1e-9 ? -std::expm1(-aT) / aT : 1.0;
    state.predicted_error_acceleration_deg_s2 =
        hold * model.acceleration_deg_s2(applied + disturbance_duty, velocity) -
        in.reference_acceleration_deg_s2;
  }
  // The chain filter's known input over the next tick: the model's prediction for the duty just
  // applied (the integral's share counted as the load it cancels; the observer's not: d̂ is the
  // filter's own state), or, kinematic, the reference's acceleration.
  if (kalman) {
    const double aT = model.damping_per_s * T;
    const double hold = aT > 1e-9 ? -std::expm1(-aT) / aT : 1.0;
    state.known_acceleration_deg_s2 =
        s.differentiator_feed
            ? hold * model.acceleration_deg_s2(applied + disturbance_duty, velocity)
            : in.reference_acceleration_deg_s2;
  }

  return {applied, unclamped, error, rate, velocity, applied != unclamped, terms};
}

}  // namespace dorsa::engine
