// The measurement chain of §3.2: the ADC's quantization step at each joint, the 25 Hz analog and
// digital low-passes (−3 dB at 25 Hz), seeded noise, the bipolar pad force channel, and the pots'
// gearing against the joints' ranges.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "engine/plant/sensor_chain.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"
#include "tests/plant/plant_test_support.hpp"

namespace dorsa::engine {
namespace {

using plant_testing::models_dir;

SensorSettings settings() {
  auto s = load_sensor_settings(models_dir() / kSensorsFile);
  EXPECT_TRUE(s.ok());
  return s.ok() ? *s.value : SensorSettings{};
}

JointLimits limits() {
  auto map = load_linear_kinematic_map(models_dir() / kKinematicMapFileName);
  EXPECT_TRUE(map.ok());
  return map.value->limits();
}

TEST(Sensors, TheFilesValues) {
  const SensorSettings s = settings();
  EXPECT_EQ(s.sample_period_s, 0.01);
  EXPECT_EQ(s.pot_adc_bits, 10);
  EXPECT_EQ(s.analog_cutoff_Hz, 25.0);
  EXPECT_EQ(s.digital_cutoff_Hz, 25.0);
  // 1:1 a 300° pot would resolve 0.293°; geared, every joint resolves better than 0.15°.
  for (std::size_t j = 0; j < kJointCount; ++j) {
    EXPECT_NEAR(s.joint_step_deg(j),
                300.0 / 1024.0 / s.pot_turns_per_joint_turn[static_cast<Eigen::Index>(j)], 1e-12);
    EXPECT_LT(s.joint_step_deg(j), 0.15) << kJointNames[j];
  }
  EXPECT_NEAR(s.pad_step_N(), 400.0 / 1024.0, 1e-12);
}

TEST(Sensors, NoJointCanDriveItsPotentiometerOffItsTrack) {
  const SensorSettings s = settings();
  const JointLimits range = limits();
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const double travel = (range[j].max_deg - range[j].min_deg) *
                          s.pot_turns_per_joint_turn[static_cast<Eigen::Index>(j)];
    EXPECT_LE(travel, 0.9 * s.pot_travel_deg) << kJointNames[j];
  }
}

/// A chain with noise off, the first joint swept slowly; returns the distinct readings.
TEST(Sensors, ReadingsComeInStepsOfOneAdcCount) {
  SensorSettings s = settings();
  const JointLimits range = limits();
  SensorChain chain(s, range, 0.001, 1, false);
  const std::size_t j = *joint_index("theta12");
  const double step = s.joint_step_deg(j);
  std::set<long> counts;
  double worst_error = 0.0;
  JointVector angle = JointVector::Zero();
  for (int k = 0; k < 20000; ++k) {  // 0 → 10° over 20 s: far below the filters' cut-off
    angle[static_cast<Eigen::Index>(j)] = 10.0 * k / 20000.0;
    chain.track(angle, PadCellForces{});
    if (k % 10 == 9) {
      const double reading = chain.sample(k * 0.001).angle_deg[static_cast<Eigen::Index>(j)];
      const double mid = 0.5 * (range[j].min_deg + range[j].max_deg);
      counts.insert(std::lround((reading - mid) / step * 2.0));  // half steps: the digital mean
      worst_error = std::max(worst_error, std::abs(reading - angle[static_cast<Eigen::Index>(j)]));
    }
  }
  // 10° in steps of 0.146°: about 68 levels (and half-levels where the mean of two straddles).
  EXPECT_GT(counts.size(), 60u);
  EXPECT_LT(counts.size(), 150u);
  // Quantization (half a step) and the filters' lag (about 11 ms at 0.5°/s).
  EXPECT_LT(worst_error, 0.5 * step + 0.5 * 0.012 + 1e-9);
}

/// The amplitude of the f-Hz component of y over whole periods (a projection on sin and cos:
/// exact for a sinusoid, whatever the samples' phase).
double amplitude_at(const std::vector<double>& y, double f_Hz, double step_s) {
  double s = 0.0, c = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double w = 2.0 * std::numbers::pi * f_Hz * static_cast<double>(k) * step_s;
    s += y[k] * std::sin(w);
    c += y[k] * std::cos(w);
  }
  return 2.0 * std::hypot(s, c) / static_cast<double>(y.size());
}

/// Gain of the first-order analog filter, integrated at the plant rate, for a unit sine of f Hz.
double analog_gain(double f_Hz) {
  const double h = 0.001;
  const AnalogLowPass filter(25.0, h);
  double y = 0.0;
  std::vector<double> out;
  for (int k = 0; k < 12000; ++k) {
    y += filter.alpha * (std::sin(2.0 * std::numbers::pi * f_Hz * k * h) - y);
    if (k >= 2000) out.push_back(y);  // 10 s settled: whole periods of every f tested
  }
  return amplitude_at(out, f_Hz, h);
}

TEST(Sensors, AnalogLowPassIsThreeDecibelsDownAt25Hz) {
  EXPECT_NEAR(analog_gain(25.0), 1.0 / std::sqrt(2.0), 0.01);
  EXPECT_NEAR(analog_gain(2.5), 1.0 / std::sqrt(1.01), 0.01);
  EXPECT_NEAR(analog_gain(100.0), 1.0 / std::sqrt(17.0), 0.02);
}

TEST(Sensors, DigitalLowPassIsThreeDecibelsDownAt25Hz) {
  const DigitalLowPass filter(25.0, 0.01);
  EXPECT_NEAR(filter.b, 0.5, 1e-12);  // at fs = 100 Hz: the mean of the last two samples
  EXPECT_NEAR(filter.a, 0.0, 1e-12);
  const auto gain = [&](double f_Hz) {
    double y = 0.0, last = 0.0;
    std::vector<double> out;
    for (int k = 0; k < 1200; ++k) {
      const double x = std::sin(2.0 * std::numbers::pi * f_Hz * k * 0.01 + 0.3);
      y = filter.b * (x + last) - filter.a * y;
      last = x;
      if (k >= 200) out.push_back(y);
    }
    return amplitude_at(out, f_Hz, 0.01);
  };
  EXPECT_NEAR(gain(25.0), 1.0 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(gain(2.0), std::cos(std::numbers::pi * 2.0 * 0.01), 1e-9);  // |H| = cos(π f T)
}

TEST(Sensors, NoiseIsSeededAndAboutHalfAStep) {
  const SensorSettings s = settings();
  const auto readings = [&](std::uint64_t seed) {
    SensorChain chain(s, limits(), 0.001, seed, true);
    std::vector<double> out;
    for (int k = 0; k < 2000; ++k) {
      chain.track(JointVector::Zero(), PadCellForces{});
      if (k % 10 == 9) out.push_back(chain.sample(k * 0.001).angle_deg[0]);
    }
    return out;
  };
  EXPECT_EQ(readings(7), readings(7));
  EXPECT_NE(readings(7), readings(8));
  const std::vector<double> r = readings(7);
  double mean = 0.0;
  for (double v : r)
    mean += v;
  mean /= static_cast<double>(r.size());
  double var = 0.0;
  for (double v : r)
    var += (v - mean) * (v - mean);
  const double rms_steps = std::sqrt(var / static_cast<double>(r.size())) / s.joint_step_deg(0);
  // 0.5 step of Gaussian noise plus quantization (1/√12), averaged over two samples (÷√2).
  const double expected = std::sqrt(0.25 + 1.0 / 12.0) / std::sqrt(2.0);
  EXPECT_NEAR(rms_steps, expected, 0.08);
}

TEST(Sensors, PadForceChannelIsBipolarTaredAndQuantized) {
  const SensorSettings s = settings();
  SensorChain chain(s, limits(), 0.001, 1, false);
  PadForces force{};
  force[0] = 12.3;
  force[1] = -7.0;  // the strap pulling
  for (int k = 0; k < 500; ++k)
    chain.track(JointVector::Zero(), PadCellForces{force, {}, {}});
  chain.sample(0.5);
  const SensorFrame frame = chain.sample(0.51);
  EXPECT_NEAR(frame.pad_force_N[0], 12.3, 0.5 * s.pad_step_N() + 1e-9);
  EXPECT_NEAR(frame.pad_force_N[1], -7.0, 0.5 * s.pad_step_N() + 1e-9);
  EXPECT_EQ(frame.pad_force_N[2], 0.0);
  EXPECT_EQ(frame.sequence, 2u);
}

TEST(Sensors, NormalCellsReadNoShearAndThreeAxisCellsReadBothShearChannels) {
  PadCellForces cells;
  cells.normal_N[2] = 20.0;
  cells.shear_x_N[2] = 9.0;
  cells.shear_y_N[2] = -4.5;
  const auto settled = [&](bool three_axis) {
    SensorSettings s = settings();
    s.pad_three_axis = three_axis;
    SensorChain chain(s, limits(), 0.001, 1, false);
    for (int k = 0; k < 500; ++k)
      chain.track(JointVector::Zero(), cells);
    chain.sample(0.5);
    return chain.sample(0.51);
  };
  const SensorFrame normal_only = settled(false);
  EXPECT_FALSE(normal_only.pad_shear_sensed);
  EXPECT_EQ(normal_only.pad_shear_x_N[2], 0.0);
  EXPECT_NEAR(normal_only.pad_force_N[2], 20.0, 0.5 * settings().pad_step_N() + 1e-9);

  const SensorFrame three_axis = settled(true);
  const double half_step = 0.5 * settings().pad_step_N() + 1e-9;
  EXPECT_TRUE(three_axis.pad_shear_sensed);
  EXPECT_NEAR(three_axis.pad_force_N[2], 20.0, half_step);
  EXPECT_NEAR(three_axis.pad_shear_x_N[2], 9.0, half_step);
  EXPECT_NEAR(three_axis.pad_shear_y_N[2], -4.5, half_step);
  EXPECT_EQ(three_axis.pad_shear_x_N[1], 0.0);
}

TEST(Sensors, AShearChannelAtTheEndOfItsRangeIsASensorFault) {
  SensorSettings s = settings();
  s.pad_three_axis = true;
  SensorChain chain(s, limits(), 0.001, 1, false);
  PadCellForces cells;
  cells.shear_y_N[4] = -300.0;
  for (int k = 0; k < 200; ++k)
    chain.track(JointVector::Zero(), cells);
  chain.sample(0.2);
  EXPECT_TRUE(chain.saturated());
}

TEST(Sensors, AReadingAtTheEndOfItsRangeIsASensorFault) {
  SensorChain chain(settings(), limits(), 0.001, 1, false);
  PadForces force{};
  force[3] = 400.0;  // beyond ±200 N full scale
  for (int k = 0; k < 200; ++k)
    chain.track(JointVector::Zero(), PadCellForces{force, {}, {}});
  chain.sample(0.2);
  EXPECT_TRUE(chain.saturated());
}

/// models/sensors.toml with the digital filter's cut-off changed, read back.
Result<SensorSettings> with_digital_cutoff(const std::string& cutoff) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "dorsa-sensors-nyquist.toml";
  std::ifstream in(models_dir() / kSensorsFile);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t digital = text.find("[digital_filter]");
  const std::size_t at = text.find("cutoff_Hz = 25.0", digital);
  text.replace(at, 16, "cutoff_Hz = " + cutoff);
  std::ofstream(file) << text;
  Result<SensorSettings> s = load_sensor_settings(file);
  std::filesystem::remove(file);
  return s;
}

TEST(Sensors, ADigitalCutOffAtOrAboveHalfTheSampleRateIsRefused) {
  // tan(π f_c T) wraps at f_c = 1/(2T) = 50 Hz: 1 kHz gave K ≈ 0, a filter that never moves.
  for (const std::string cutoff : {"50.0", "1000.0"}) {
    const Result<SensorSettings> s = with_digital_cutoff(cutoff);
    ASSERT_FALSE(s.ok()) << cutoff;
    ASSERT_EQ(s.diagnostics.size(), 1u);
    EXPECT_NE(s.diagnostics[0].message.find(
                  "`cutoff_Hz` in [digital_filter] = " + cutoff.substr(0, cutoff.find('.')) +
                  " Hz is outside [0.1, 50) Hz"),
              std::string::npos)
        << s.diagnostics[0].message;
    EXPECT_NE(s.diagnostics[0].message.find("Nyquist"), std::string::npos);
  }
  const Result<SensorSettings> below = with_digital_cutoff("49.0");
  ASSERT_TRUE(below.ok());
  const DigitalLowPass filter(below.value->digital_cutoff_Hz, below.value->sample_period_s);
  EXPECT_GT(filter.b, 0.9);  // close to Nyquist the filter passes nearly everything
}

TEST(Sensors, BadSettingsAreClearErrors) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "dorsa-sensors.toml";
  {
    std::ifstream in(models_dir() / kSensorsFile);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("theta63 = 5.0"), 13, "theta64 = 5.0");
    text.replace(text.find("cutoff_Hz = 25.0"), 16, "cutof_Hz = 25.0");
    std::ofstream(file) << text;
  }
  auto s = load_sensor_settings(file);
  ASSERT_FALSE(s.ok());
  std::string all;
  for (const Diagnostic& d : s.diagnostics)
    all += d.message + "\n";
  EXPECT_NE(all.find("unknown key `cutof_Hz` in [analog_filter]; did you mean `cutoff_Hz`?"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("unknown joint `theta64` in [potentiometer.turns_per_joint_turn]; did you "
                     "mean `theta63`?"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("missing `theta63` in [potentiometer.turns_per_joint_turn]: every one needs "
                     "a value"),
            std::string::npos)
      << all;
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace dorsa::engine
