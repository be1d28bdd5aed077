// Eq. 5 in closed loop on the MuJoCo plant: a short therapy that moves every trunk axis, on every
// dummy and volunteer, the estimator fed from the loop's own ticks (measured joints and τ_r of
// the tared pad forces, as `dorsa run` feeds it). The identified stiffness per axis is checked
// against the one the body really has, computed here from its file and the map:
//
//   K_axis = Σ_h (∂q_h/∂ψ)² k_h + (1 − gravity_compensation) · ∂²V/∂ψ²
//
// — the body's hinges bent in the map's column shares (the straps, 30–200 times stiffer than
// the trunk along every axis, make the body follow the column: they add under 1 % in series),
// and for a foam dummy, which carries nothing, gravity's negative stiffness: the second
// derivative of the trunk's potential energy along that bend.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <unistd.h>

#include "engine/identification/identification.hpp"
#include "engine/loop/simulation.hpp"
#include "engine/plant/body.hpp"
#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "tests/loop/loop_test_support.hpp"

namespace dorsa::engine::testing {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
/// The tolerance the issue proposes; docs/force.md, "Identification (eq. 5)".
constexpr double kTolerance = 0.25;

/// Every axis both ways at the default speed limit, 90 s.
constexpr std::string_view kEveryAxis =
    "therapy \"every axis\"\n"
    "flexion 30 deg in 10 s\n"
    "hold 1 s\n"
    "neutral in 10 s\n"
    "side flexion left 15 deg in 5 s\n"
    "side flexion right 15 deg in 10 s\n"
    "neutral in 5 s\n"
    "rotation left 15 deg in 5 s\n"
    "rotation right 15 deg in 10 s\n"
    "neutral in 5 s\n"
    "flexion 30 deg in 10 s\n"
    "neutral in 10 s\n"
    "hold 2 s\n";

/// The stiffness along each trunk axis of `body` bent as the map bends the column, N·m/deg.
Eigen::Vector3d true_stiffness(const Body& body) {
  const KinematicCoefficients& c = linear_map().coefficients();
  const auto share = [&](std::string_view joint, int axis) {
    return c(static_cast<Eigen::Index>(*joint_index(joint)), axis);
  };
  // The hinges follow the column's joints (docs/plant.md, "Kinematic map"): lumbar = (alpha1,
  // alpha2, —), thoracic = (alpha3, alpha4, alpha5).
  const std::array<std::string_view, kTrunkHingeCount> column{"alpha1", "alpha2", "",
                                                              "alpha3", "alpha4", "alpha5"};
  Eigen::Vector3d k = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 3; ++axis)
    for (std::size_t h = 0; h < kTrunkHingeCount; ++h)
      if (!column[h].empty()) {
        const double s = share(column[h], axis);
        k[axis] += s * s * body.stiffness_N_m_per_rad[h] * kDeg;
      }
  // Gravity: V(ψ) = g Σ m z_com, by central differences along the bend (rad).
  const double h_rad = 0.5 * kDeg;
  const double g = 9.81;
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::Vector3d about = axis == 0 ? Eigen::Vector3d(Eigen::Vector3d::UnitY())
                                            : Eigen::Vector3d(-Eigen::Vector3d::UnitX());
    const double lumbar = axis == 0 ? share("alpha1", 0) : share("alpha2", 1);
    const double thoracic = axis == 0 ? share("alpha3", 0) : share("alpha4", 1);
    const auto potential = [&](double psi_rad) {
      const Eigen::Matrix3d r1 = Eigen::AngleAxisd(lumbar * psi_rad, about).toRotationMatrix();
      const Eigen::Matrix3d r2 = Eigen::AngleAxisd(thoracic * psi_rad, about).toRotationMatrix();
      const Eigen::Vector3d lumbar_com = r1 * body.lumbar.com_m;
      const Eigen::Vector3d thoracic_com =
          r1 * (Eigen::Vector3d(0.0, 0.0, body.lumbar_length_m) + r2 * body.thoracic.com_m);
      return g * (body.lumbar.mass_kg * lumbar_com.z() + body.thoracic.mass_kg * thoracic_com.z());
    };
    const double second =
        (potential(h_rad) - 2.0 * potential(0.0) + potential(-h_rad)) / (h_rad * h_rad);  // N·m/rad
    k[axis] += (1.0 - body.gravity_compensation) * second * kDeg;
  }
  return k;
}

struct Identified {
  TrunkImpedance axes;
  std::array<double, 3> converged_s{};  ///< from then on within the tolerance (−1: never)
  LoopResult result;
  double measured_error_deg = 0.0, planned_error_deg = 0.0;
};

/// Feeds the estimator from the loop's ticks, as the session sink does.
class IdentifyingSink final : public TelemetrySink {
 public:
  IdentifyingSink(TrunkImpedanceEstimator& estimator, const Eigen::Vector3d& truth)
      : estimator_(estimator), truth_(truth) {}
  void record(const TickTelemetry& tick) noexcept override {
    estimator_.update(identification_sample(tick));
    // Which posture is the body's: the one measured off the column, or the planned one?
    for (std::size_t a = 0; a < 3; ++a) {
      const double truth = tick.truth.trunk[kTrunkAxes[a]];
      measured_error_deg =
          std::max(measured_error_deg, std::abs(estimator_.axes()[a].posture_deg - truth));
      planned_error_deg =
          std::max(planned_error_deg, std::abs(tick.planned[kTrunkAxes[a]] - truth));
    }
    for (int a = 0; a < 3; ++a) {
      const double k = estimator_.axes()[static_cast<std::size_t>(a)].stiffness_N_m_per_deg;
      const bool within = std::abs(k - truth_[a]) <= kTolerance * std::abs(truth_[a]);
      if (!within) converged_[static_cast<std::size_t>(a)] = -1.0;
      if (within && converged_[static_cast<std::size_t>(a)] < 0.0)
        converged_[static_cast<std::size_t>(a)] = tick.t_s;
    }
  }
  void event(double, LoopEventKind, std::string_view) noexcept override {}
  std::array<double, 3> converged_{-1.0, -1.0, -1.0};
  double measured_error_deg = 0.0, planned_error_deg = 0.0;  ///< max |ψ − trunk truth|

 private:
  TrunkImpedanceEstimator& estimator_;
  Eigen::Vector3d truth_;
};

/// models/ as shipped but with normal-only pad cells (`three_axis = false` in sensors.toml): what
/// a device without shear channels gives the estimator.
std::filesystem::path normal_cells_models_dir() {
  namespace fs = std::filesystem;
  static const fs::path dir = [] {
    const fs::path to = fs::temp_directory_path() /
                        ("dorsa-identification-normal-cells-" + std::to_string(::getpid()));
    fs::remove_all(to);
    fs::copy(models_dir(), to, fs::copy_options::recursive);
    std::ifstream in(to / "sensors.toml");
    std::stringstream text;
    text << in.rdbuf();
    std::string s = text.str();
    const std::string on = "three_axis = true";
    const std::size_t at = s.find(on);
    if (at == std::string::npos)
      ADD_FAILURE() << "models/sensors.toml has no `" << on << "`";
    else
      s.replace(at, on.size(), "three_axis = false");
    std::ofstream(to / "sensors.toml") << s;
    return to;
  }();
  return dir;
}

Identified identify(const std::string& body_name, bool guarding, std::uint64_t seed,
                    const Eigen::Vector3d& truth, bool three_axis = true) {
  const Plan plan = plan_of(kEveryAxis, pad_map());
  SimulationSpec spec;
  spec.models_dir = three_axis ? models_dir() : normal_cells_models_dir();
  spec.body = body_name;
  spec.plant.seed = seed;
  spec.plant.guarding = guarding;
  auto simulation = require(Simulation::prepare(plan, pad_map(), spec), "simulation");
  const IdentificationSettings settings =
      require(load_identification_settings(models_dir() / std::string(kIdentificationSettingsFile)),
              "models/identification.toml");
  TrunkImpedanceEstimator estimator =
      require(TrunkImpedanceEstimator::make(pad_map(), settings, spec.period_s), "the estimator");
  IdentifyingSink sink(estimator, truth);
  OperatorCommands commands;
  Identified out;
  out.result = simulation->run(sink, commands, LoopSettings{});
  out.axes = estimator.axes();
  out.converged_s = sink.converged_;
  out.measured_error_deg = sink.measured_error_deg;
  out.planned_error_deg = sink.planned_error_deg;
  return out;
}

struct Case {
  std::string_view body;
  bool guarding;
  bool three_axis = true;  ///< the shipped three-axis cells; false: normal-only cells
};
void PrintTo(const Case& c, std::ostream* out) {
  *out << c.body << (c.guarding ? " guarding" : "") << (c.three_axis ? "" : " normal cells");
}

class ClosedLoopIdentification : public ::testing::TestWithParam<Case> {};

TEST_P(ClosedLoopIdentification, IdentifiesTheBodysStiffnessOnEveryAxis) {
  const Case c = GetParam();
  const Body body = require(load_named_body(models_dir(), c.body), "body");
  const Eigen::Vector3d truth = true_stiffness(body);
  const Identified id = identify(std::string(c.body), c.guarding, 1, truth, c.three_axis);
  EXPECT_EQ(id.result.outcome, LoopOutcome::completed);
  std::fprintf(stderr,
               "%-10s posture off the column within %.2f deg of the body's, the planned within "
               "%.2f deg\n",
               std::string(c.body).c_str(), id.measured_error_deg, id.planned_error_deg);
  // Measured (docs/force.md): both postures are 1.0–1.3° from the body's (2.4° on volunteer 2
  // guarding): the body trails the orthosis through the straps. The measured one is what a
  // device has and does not stop when a force hold parks the reference; only printed here.
  for (std::size_t a = 0; a < 3; ++a) {
    const AxisImpedance& axis = id.axes[a];
    const auto i = static_cast<Eigen::Index>(a);
    std::fprintf(stderr,
                 "%-10s %-9s %-6s %-12s identified %.4f ± %.4f N·m/deg, true %.4f (%+.1f %%), "
                 "converged at %.1f s; damping %.4f, inertia %.4f; fitted %.4f, state %d\n",
                 std::string(c.body).c_str(), c.guarding ? "guarding" : "steady",
                 c.three_axis ? "3-axis" : "normal", std::string(axis_name(kTrunkAxes[a])).c_str(),
                 axis.stiffness_N_m_per_deg, axis.stiffness_se_N_m_per_deg, truth[i],
                 100.0 * (axis.stiffness_N_m_per_deg / truth[i] - 1.0), id.converged_s[a],
                 axis.damping_N_m_s_per_deg, axis.inertia_N_m_s2_per_deg, axis.fitted_N_m_per_deg,
                 static_cast<int>(axis.state));
    // Normal-only pad cells cannot see side flexion's force (the shoulder pads carry it in
    // shear; docs/force.md): that axis may report nothing, but never a wrong figure. Flexion and
    // rotation must be identified, and with three-axis cells (τ_r of the full reading) every
    // axis.
    if (!c.three_axis && kTrunkAxes[a] == TrunkAxis::frontal &&
        axis.state == AxisIdentification::not_observed)
      continue;
    ASSERT_EQ(axis.state, AxisIdentification::identified) << axis_name(kTrunkAxes[a]);
    if (!c.guarding) {
      EXPECT_NEAR(axis.stiffness_N_m_per_deg, truth[i], kTolerance * truth[i])
          << axis_name(kTrunkAxes[a]);
    } else {
      // Guarding: the figure is a secant over the axis's own movements, and an episode inside
      // them raises it towards the guarding stiffness (side flexion moves for 20 s only:
      // volunteer 2's reads +46 %, docs/force.md). The body's own range bounds it.
      const double factor = body.guarding ? body.guarding->factor : 1.0;
      EXPECT_GE(axis.stiffness_N_m_per_deg, (1.0 - kTolerance) * truth[i])
          << axis_name(kTrunkAxes[a]);
      EXPECT_LE(axis.stiffness_N_m_per_deg, factor * truth[i]) << axis_name(kTrunkAxes[a]);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Bodies, ClosedLoopIdentification,
                         ::testing::Values(Case{"soft", false}, Case{"medium", false},
                                           Case{"firm", false}, Case{"volunteer1", false},
                                           Case{"volunteer2", false}, Case{"volunteer1", true},
                                           Case{"volunteer2", true}, Case{"medium", false, false},
                                           Case{"volunteer1", false, false}),
                         [](const auto& info) {
                           return std::string(info.param.body) +
                                  (info.param.guarding ? "_guarding" : "") +
                                  (info.param.three_axis ? "" : "_normal_cells");
                         });

}  // namespace
}  // namespace dorsa::engine::testing
