#include "engine/control/chain_kalman_filter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dorsa::engine {
namespace {

/// The analog stage is integrated over sub-steps of T with the exact first-order hold of its
/// input (what an RC does between two conversions); 20 keep the model within 0.1 % of the
/// continuous filter's lag at 25 Hz and T = 10 ms.
constexpr int kSubSteps = 20;
/// The Riccati recursion converges in a few hundred iterations for these chains; the cap only
/// bounds start-up time.
constexpr int kRiccatiIterations = 20000;

}  // namespace

ChainKalmanFilter::ChainKalmanFilter(const SensorChannel& channel, ChainKalmanTuning tuning,
                                     double sample_s)
    : channel_(channel) {
  const double T = sample_s;
  const double h = T / kSubSteps;
  const double alpha = channel.analog_cutoff_Hz > 0.0
                           ? -std::expm1(-2.0 * std::numbers::pi * channel.analog_cutoff_Hz * h)
                           : 1.0;
  // One sub-step: θ, ω under a held acceleration u + d; y follows θ's new value through the RC.
  Matrix f = Matrix::Identity();
  f(0, 1) = h;
  f(0, 2) = 0.5 * h * h;
  f(1, 2) = h;
  f.row(3) = alpha * f.row(0);
  f(3, 3) += 1.0 - alpha;
  Vector b = Vector::Zero();
  b[0] = 0.5 * h * h;
  b[1] = h;
  b[3] = alpha * b[0];
  // Continuous white noise on the acceleration and on d's rate, spread over the sub-steps.
  const double q_a = tuning.acceleration_deg_s2 * tuning.acceleration_deg_s2 * T;
  const double q_d = tuning.disturbance_step_deg_s2 * tuning.disturbance_step_deg_s2 / T;
  Matrix q_h = Matrix::Zero();
  q_h(1, 1) = q_a * h;
  q_h(2, 2) = q_d * h;

  // The tick: first the previous conversion's RC value moves to y₋, then the sub-steps.
  Matrix shift = Matrix::Identity();
  shift(4, 4) = 0.0;
  shift(4, 3) = 1.0;
  F_ = shift;
  B_.setZero();
  Matrix Q = Matrix::Zero();
  for (int i = 0; i < kSubSteps; ++i) {
    F_ = (f * F_).eval();
    B_ = (f * B_ + b).eval();
    Q = (f * Q * f.transpose() + q_h).eval();
  }

  // Measurement: the digital filter's input pair y + y₋ (or y alone without the filter), with
  // the quantization's and the noise's variance per conversion. The two conversions' noises are
  // taken as independent (the pair shares one with the previous pair: a small loss, not a bias).
  const double per_sample = std::max(
      channel.step_deg * channel.step_deg / 12.0 + channel.noise_rms_deg * channel.noise_rms_deg,
      1e-12);
  H_.setZero();
  H_(0, 3) = 1.0;
  if (channel.digital_filter) H_(0, 4) = 1.0;
  const double R = (channel.digital_filter ? 2.0 : 1.0) * per_sample;

  Matrix P = Q * 10.0;
  Vector K = Vector::Zero();
  for (int i = 0; i < kRiccatiIterations; ++i) {
    const Matrix predicted = F_ * P * F_.transpose() + Q;
    const double s = (H_ * predicted * H_.transpose())(0, 0) + R;
    const Vector next = predicted * H_.transpose() / s;
    P = ((Matrix::Identity() - next * H_) * predicted).eval();
    P = (0.5 * (P + P.transpose())).eval();
    const bool settled = (next - K).norm() <= 1e-13 * (1.0 + next.norm());
    K = next;
    if (settled && i > 10) break;
  }
  gain_ = K;
}

ChainKalmanState ChainKalmanFilter::start(double measured_deg, double velocity_deg_s) const {
  ChainKalmanState s;
  s.x << measured_deg, velocity_deg_s, 0.0, measured_deg, measured_deg;
  s.last_output_deg = measured_deg;
  return s;
}

void ChainKalmanFilter::step(ChainKalmanState& state, double measured_deg,
                             double input_deg_s2) const {
  // The digital filter's input pair from its output: b (x[n] + x[n−1]) = y[n] + a y[n−1].
  const double z =
      channel_.digital_filter
          ? (measured_deg + channel_.digital_a * state.last_output_deg) / channel_.digital_b
          : measured_deg;
  state.last_output_deg = measured_deg;
  state.x = (F_ * state.x + B_ * input_deg_s2).eval();
  const double innovation = z - (H_ * state.x)(0, 0);
  state.x += gain_ * innovation;
}

}  // namespace dorsa::engine
