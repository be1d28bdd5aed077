#include "engine/plant/sensor_chain.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <span>
#include <string>

#include <fmt/format.h>

#include "dsl/settings/settings_file.hpp"

namespace dorsa::engine {

double SensorSettings::joint_step_deg(std::size_t j) const {
  return pot_travel_deg / std::ldexp(1.0, pot_adc_bits) /
         pot_turns_per_joint_turn[static_cast<Eigen::Index>(j)];
}

double SensorSettings::pad_step_N() const {
  return 2.0 * pad_range_N / std::ldexp(1.0, pad_adc_bits);
}

Result<SensorSettings> load_sensor_settings(const std::filesystem::path& file) {
  using settings::Range;
  settings::SettingsFile f = settings::SettingsFile::read(file);
  SensorSettings s;
  s.path = file.string();
  if (!f.parsed()) return Result<SensorSettings>::failure(f.take_diagnostics());
  const settings::Field sampling = settings::table(
      "sampling", {settings::real("period_s", s.sample_period_s, Range::closed(1e-4, 1.0), "s")});
  // The sample period first: the digital filter's range depends on it. The bilinear transform's
  // K = tan(π f_c T) wraps at f_c = 1/(2T) (a 1 kHz cut-off at T = 10 ms froze the output), so a
  // cut-off at or above the Nyquist frequency is an error, not a filter.
  if (const toml::table* t = f.root().get_as<toml::table>("sampling"))
    f.read(*t, "sampling", sampling.fields);
  const double nyquist_Hz = 0.5 / s.sample_period_s;
  f.read(
      f.root(), "",
      {sampling.already_read(),
       settings::table("analog_filter", {settings::real("cutoff_Hz", s.analog_cutoff_Hz,
                                                        Range::closed(0.1, 1e4), "Hz")}),
       settings::table(
           "digital_filter",
           {settings::real("cutoff_Hz", s.digital_cutoff_Hz, Range::below(0.1, nyquist_Hz), "Hz")
                .because("a digital filter passes only what is below half the sample rate, "
                         "1/(2 period_s) (Nyquist)")}),
       settings::table(
           "potentiometer",
           {settings::real("electrical_travel_deg", s.pot_travel_deg, Range::closed(10.0, 3600.0),
                           "deg"),
            settings::integer("adc_bits", s.pot_adc_bits, Range::closed(4, 24), "bits"),
            settings::real("noise_lsb", s.pot_noise_lsb, Range::closed(0.0, 100.0), "LSB"),
            settings::per_name("turns_per_joint_turn", kJointNames, "joint", true,
                               std::span<double>(s.pot_turns_per_joint_turn.data(), kJointCount),
                               Range::closed(0.1, 100.0))}),
       settings::table("pad_force",
                       {settings::real("range_N", s.pad_range_N, Range::closed(1.0, 1e5), "N"),
                        settings::integer("adc_bits", s.pad_adc_bits, Range::closed(4, 24), "bits"),
                        settings::real("noise_N", s.pad_noise_N, Range::closed(0.0, 1e3), "N"),
                        settings::boolean("three_axis", s.pad_three_axis)})});
  if (!f.ok()) return Result<SensorSettings>::failure(f.take_diagnostics());
  return Result<SensorSettings>::success(s, f.take_diagnostics());
}

AnalogLowPass::AnalogLowPass(double cutoff_Hz, double step_s)
    : alpha(1.0 - std::exp(-2.0 * std::numbers::pi * cutoff_Hz * step_s)) {}

DigitalLowPass::DigitalLowPass(double cutoff_Hz, double sample_period_s) {
  const double k = std::tan(std::numbers::pi * cutoff_Hz * sample_period_s);
  b = k / (1.0 + k);
  a = (k - 1.0) / (k + 1.0);
}

SensorChain::SensorChain(const SensorSettings& settings, const JointLimits& range,
                         double plant_step_s, std::uint64_t seed, bool noise)
    : settings_(settings),
      analog_(settings.analog_cutoff_Hz, plant_step_s),
      digital_(settings.digital_cutoff_Hz, settings.sample_period_s),
      noise_(noise),
      rng_(seed) {
  for (std::size_t j = 0; j < kJointCount; ++j)
    joint_mid_deg_[static_cast<Eigen::Index>(j)] = 0.5 * (range[j].min_deg + range[j].max_deg);
  reset(JointVector::Zero(), PadCellForces{});
}

namespace {

std::array<PadForces, 3> channels(const PadCellForces& pad) {
  return {pad.normal_N, pad.shear_x_N, pad.shear_y_N};
}

}  // namespace

void SensorChain::reset(const JointVector& angle_deg, const PadCellForces& pad) {
  pot_deg_ = (0.5 * settings_.pot_travel_deg +
              settings_.pot_turns_per_joint_turn.array() * (angle_deg - joint_mid_deg_).array())
                 .matrix();
  pad_N_ = channels(pad);
  // Settled: the digital filter's memory holds a noise-free conversion of the same values.
  convert(false);
  last_angle_raw_deg_ = angle_raw_deg_;
  angle_deg_ = angle_raw_deg_;
  last_pad_raw_N_ = pad_raw_N_;
  pad_filtered_N_ = pad_raw_N_;
  sequence_ = 0;
  saturated_ = false;
}

void SensorChain::track(const JointVector& angle_deg, const PadCellForces& pad) {
  const double a = analog_.alpha;
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(kJointCount); ++j) {
    const double pot = 0.5 * settings_.pot_travel_deg +
                       settings_.pot_turns_per_joint_turn[j] * (angle_deg[j] - joint_mid_deg_[j]);
    pot_deg_[j] += a * (pot - pot_deg_[j]);
  }
  const PadChannels in = channels(pad);
  for (std::size_t c = 0; c < pad_channels(); ++c)
    for (std::size_t p = 0; p < kPadCount; ++p)
      pad_N_[c][p] += a * (in[c][p] - pad_N_[c][p]);
}

void SensorChain::convert(bool noise) {
  const double top = std::ldexp(1.0, settings_.pot_adc_bits) - 1.0;
  const double pot_step = settings_.pot_travel_deg / std::ldexp(1.0, settings_.pot_adc_bits);
  saturated_ = false;
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(kJointCount); ++j) {
    const double n = noise ? settings_.pot_noise_lsb * unit_normal_(rng_) : 0.0;
    const double count = std::clamp(std::round(pot_deg_[j] / pot_step + n), 0.0, top);
    if (count <= 0.0 || count >= top) saturated_ = true;
    angle_raw_deg_[j] = joint_mid_deg_[j] + (count * pot_step - 0.5 * settings_.pot_travel_deg) /
                                                settings_.pot_turns_per_joint_turn[j];
  }
  // Every force channel is bipolar: zero force at mid-scale, tared when the pads are attached.
  // Shear is signed (either way along the pad's axis), and so is a strap pulling off the skin.
  const double pad_step = settings_.pad_step_N();
  const double pad_top = std::ldexp(1.0, settings_.pad_adc_bits) - 1.0;
  const double pad_mid = std::ldexp(1.0, settings_.pad_adc_bits - 1);
  for (std::size_t c = 0; c < pad_channels(); ++c)
    for (std::size_t p = 0; p < kPadCount; ++p) {
      const double n = noise ? settings_.pad_noise_N * unit_normal_(rng_) : 0.0;
      const double count =
          std::clamp(std::round((pad_N_[c][p] + n) / pad_step + pad_mid), 0.0, pad_top);
      if (count <= 0.0 || count >= pad_top) saturated_ = true;
      pad_raw_N_[c][p] = (count - pad_mid) * pad_step;
    }
}

SensorFrame SensorChain::sample(double t_s) {
  convert(noise_);
  const double b = digital_.b;
  const double a = digital_.a;
  angle_deg_ = (b * (angle_raw_deg_ + last_angle_raw_deg_) - a * angle_deg_).eval();
  last_angle_raw_deg_ = angle_raw_deg_;
  for (std::size_t c = 0; c < pad_channels(); ++c)
    for (std::size_t p = 0; p < kPadCount; ++p) {
      pad_filtered_N_[c][p] =
          b * (pad_raw_N_[c][p] + last_pad_raw_N_[c][p]) - a * pad_filtered_N_[c][p];
      last_pad_raw_N_[c][p] = pad_raw_N_[c][p];
    }
  SensorFrame frame;
  frame.t_s = t_s;
  frame.sequence = ++sequence_;
  frame.angle_deg = angle_deg_;
  frame.pad_force_N = pad_filtered_N_[0];
  frame.pad_shear_sensed = settings_.pad_three_axis;
  if (frame.pad_shear_sensed) {
    frame.pad_shear_x_N = pad_filtered_N_[1];
    frame.pad_shear_y_N = pad_filtered_N_[2];
  }
  return frame;
}

}  // namespace dorsa::engine
