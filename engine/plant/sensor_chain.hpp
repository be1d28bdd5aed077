// The prototype's measurement chain (§3.2, Fig. 14): rotary potentiometers and pad pressure
// sensors, each behind a 25 Hz active analog low-pass, sampled by a 10-bit ADC at the control
// rate and smoothed by a 25 Hz digital low-pass. Settings in models/sensors.toml.
#pragma once

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <string_view>

#include "dsl/plan/diagnostic.hpp"
#include "dsl/plan/joints.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/pads.hpp"
#include "engine/model/plant.hpp"

namespace dorsa::engine {

inline constexpr std::string_view kSensorsFile = "sensors.toml";

struct SensorSettings {
  double sample_period_s = 0.01;   ///< ADC sampling = the control period T (§3.2)
  double analog_cutoff_Hz = 25.0;  ///< first-order active RC filter before the ADC
  double digital_cutoff_Hz = 25.0;
  double pot_travel_deg = 300.0;  ///< the potentiometer's electrical travel
  int pot_adc_bits = 10;
  double pot_noise_lsb = 0.5;  ///< RMS noise at the ADC input, in ADC steps
  JointVector pot_turns_per_joint_turn = JointVector::Ones();  ///< gear between joint and pot
  double pad_range_N = 200.0;                                  ///< the force channel spans ±range
  int pad_adc_bits = 10;
  double pad_noise_N = 0.3;  ///< RMS noise at the ADC input
  /// Three-axis cells: two shear channels beside the normal one, each with the normal channel's
  /// range, ADC and noise (docs/force.md, "Forces as the patient feels them").
  bool pad_three_axis = false;
  std::string path;  ///< the file read, for messages about these settings

  /// One ADC step seen at joint j, degrees.
  [[nodiscard]] double joint_step_deg(std::size_t j) const;
  [[nodiscard]] double pad_step_N() const;
};

[[nodiscard]] Result<SensorSettings> load_sensor_settings(const std::filesystem::path& file);

/// First-order low-pass y' = ω_c (x − y) for an input held over each step of h, integrated
/// exactly: y ← y + (1 − e^(−ω_c h))(x − y). The active RC filter of §3.2 at the plant rate.
struct AnalogLowPass {
  double alpha = 1.0;
  AnalogLowPass(double cutoff_Hz, double step_s);
};

/// First-order digital low-pass at the sample rate by the bilinear transform with the cut-off
/// prewarped, so that |H| is exactly 1/√2 (−3 dB) at cutoff_Hz:
/// y[n] = b (x[n] + x[n−1]) − a y[n−1], K = tan(π f_c T), b = K/(1+K), a = (K−1)/(K+1).
/// At f_c = 25 Hz and T = 10 ms, K = 1: the mean of the last two samples.
struct DigitalLowPass {
  double b = 1.0;
  double a = 0.0;
  DigitalLowPass(double cutoff_Hz, double sample_period_s);
};

/// The chain for all 23 joints and 6 pads: the analog filters follow the true signals at every
/// plant step; sample() is the ADC and the digital filter, once per sample period.
class SensorChain {
 public:
  /// `range` places each potentiometer: the middle of the joint's range at mid-travel.
  SensorChain(const SensorSettings& settings, const JointLimits& range, double plant_step_s,
              std::uint64_t seed, bool noise);

  /// Every filter settled at these values (the instant the pads are attached).
  void reset(const JointVector& angle_deg, const PadCellForces& pad);
  /// One plant step of the analog filters.
  void track(const JointVector& angle_deg, const PadCellForces& pad);
  /// ADC conversion and digital filter; a channel at either end of its ADC's range is a fault.
  SensorFrame sample(double t_s);

  [[nodiscard]] bool saturated() const { return saturated_; }
  [[nodiscard]] const SensorSettings& settings() const { return settings_; }

 private:
  /// The ADC: quantized, clamped readings of the analog filters' outputs.
  void convert(bool noise);

  SensorSettings settings_;
  AnalogLowPass analog_;
  DigitalLowPass digital_;
  JointVector joint_mid_deg_;
  JointVector pot_deg_;  ///< analog filter state: potentiometer angle from its start, degrees
  /// A pad's channels: normal, shear x, shear y (only the first without three-axis cells).
  static constexpr std::size_t kPadChannels = 3;
  using PadChannels = std::array<PadForces, kPadChannels>;
  [[nodiscard]] std::size_t pad_channels() const { return settings_.pad_three_axis ? 3 : 1; }
  PadChannels pad_N_{};  ///< analog filter state
  JointVector angle_raw_deg_;
  JointVector last_angle_raw_deg_;
  JointVector angle_deg_;
  PadChannels pad_raw_N_{};
  PadChannels last_pad_raw_N_{};
  PadChannels pad_filtered_N_{};
  std::uint32_t sequence_ = 0;
  bool saturated_ = false;
  bool noise_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
};

}  // namespace dorsa::engine
