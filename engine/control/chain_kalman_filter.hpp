// A kinematic Kalman filter that knows the measurement chain (§3.2, docs/plant.md "Sensors"):
// the joint angle θ passes a first-order analog RC stage, is quantized by the ADC (with noise)
// every T, and the digital low-pass mixes each conversion with the previous one. A
// differentiator of the filtered reading sees the RC stage's and the two-sample mean's lag
// (≈ 11 ms at 25 Hz / 100 Hz) and every ADC step through its own bandwidth; this filter models
// both, so that its estimates are of the joint itself, now:
//   state x = [θ, ω, d, y, y₋]   θ'' = u + d + w_a,  d' = w_d,  y' = ω_c (θ − y),
//   measurement z = y + y₋ + n (the digital filter's input pair, recovered from its output),
// with u the known acceleration (the reference's, or the model's prediction) and d what the
// model does not know (a disturbance observer, when u is the model's prediction). The gain is
// the steady-state one, solved once at construction: a tick is a 5×5 product.
#pragma once

#include <Eigen/Core>

namespace dorsa::engine {

/// What the controller knows of one joint's measurement chain (models/sensors.toml), as seen at
/// the joint. An ideal sensor: no analog stage, no digital filter, a tiny noise.
struct SensorChannel {
  double analog_cutoff_Hz = 0.0;  ///< first-order RC before the ADC; 0: none
  bool digital_filter = false;    ///< y[n] = b (x[n] + x[n−1]) − a y[n−1] after the ADC
  double digital_b = 0.5;
  double digital_a = 0.0;
  double step_deg = 0.0;       ///< one ADC step at the joint (quantization: step²/12)
  double noise_rms_deg = 0.0;  ///< noise at the ADC input, at the joint
};

/// The filter's tuning: how fast what it does not know may change.
struct ChainKalmanTuning {
  /// SD per tick of the white part of the unknown acceleration [deg/s²].
  double acceleration_deg_s2 = 10.0;
  /// SD per tick of the increments of d, the slowly varying unknown acceleration [deg/s²].
  double disturbance_step_deg_s2 = 1.0;
};

struct ChainKalmanState {
  Eigen::Matrix<double, 5, 1> x = Eigen::Matrix<double, 5, 1>::Zero();
  double last_output_deg = 0.0;  ///< the digital filter's previous output, to recover its input
  double angle_deg() const { return x[0]; }
  double velocity_deg_s() const { return x[1]; }
  double disturbance_deg_s2() const { return x[2]; }
};

class ChainKalmanFilter {
 public:
  using Vector = Eigen::Matrix<double, 5, 1>;
  using Matrix = Eigen::Matrix<double, 5, 5>;

  /// The steady-state filter for this chain at sample time T.
  ChainKalmanFilter(const SensorChannel& channel, ChainKalmanTuning tuning, double sample_s);

  /// The state of a joint at rest at `measured_deg` with every filter of the chain settled.
  ChainKalmanState start(double measured_deg, double velocity_deg_s = 0.0) const;

  /// One sample: propagates over the last T with the known acceleration `input_deg_s2` held
  /// over it, then corrects with the new reading.
  void step(ChainKalmanState& state, double measured_deg, double input_deg_s2) const;

  const Vector& gain() const { return gain_; }
  const Matrix& transition() const { return F_; }

 private:
  SensorChannel channel_;
  Matrix F_ = Matrix::Identity();
  Vector B_ = Vector::Zero();
  Eigen::Matrix<double, 1, 5> H_ = Eigen::Matrix<double, 1, 5>::Zero();
  Vector gain_ = Vector::Zero();
};

}  // namespace dorsa::engine
