// What the loop's tests share: where models/ is, the files of models/ loaded once, and plans
// from inline scripts checked like `dorsa check` checks them.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

#include "dsl/dsl.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "engine/control/controller_set.hpp"
#include "engine/plant/joint_motors.hpp"
#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "engine/safety/safety_settings.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"

namespace dorsa::engine::testing {

inline std::filesystem::path models_dir() {
  if (const char* env = std::getenv("DORSA_MODELS")) return env;
  return std::filesystem::path{DORSA_SOURCE_DIR} / "models";
}

/// Every diagnostic of a failed load, one a line.
inline std::string describe(const Diagnostics& diagnostics) {
  std::ostringstream out;
  for (const Diagnostic& d : diagnostics)
    out << d.path << ':' << d.line << ": " << d.message << '\n';
  return out.str();
}

/// The value of a Result that a test cannot do without (models/ must load).
template <class T>
T require(Result<T> result, std::string_view what) {
  if (!result.ok())
    throw std::runtime_error(std::string(what) + ":\n" + describe(result.diagnostics));
  return std::move(*result.value);
}

inline const LinearKinematicMap& linear_map() {
  static const LinearKinematicMap map = require(
      load_linear_kinematic_map(models_dir() / kKinematicMapFileName), "models/kinematic-map.toml");
  return map;
}

/// The pad-keeping map the loop follows, loaded once per test binary (it solves the arms'
/// inverse kinematics on the MuJoCo model at load).
inline const PadConsistentKinematicMap& pad_map() {
  static const PadConsistentKinematicMap map =
      require(PadConsistentKinematicMap::load(models_dir()), "pad-consistent kinematic map");
  return map;
}

inline const JointMotors& catalogue_motors() {
  static const JointMotors motors =
      require(load_joint_motors(models_dir() / kMotorsFile), "models/motors.toml");
  return motors;
}

inline SafetySettings shipped_safety_settings() {
  return require(load_safety_settings(models_dir() / std::string(kSafetySettingsFile)),
                 "models/safety.toml");
}

/// A controller variant of models/controllers/ for the catalogue's motors at T.
inline ControllerSet controller(std::string_view name, double period_s = 0.01) {
  return require(
      ControllerSet::create(require(load_controller(models_dir(), name), "controller settings"),
                            catalogue_motors(), period_s),
      "controller set");
}

/// A script's plan, checked against `map` as `dorsa check` would; the test fails on errors.
inline Plan plan_of(std::string_view script, const KinematicMap& map) {
  const dsl::CheckOptions options{.patient = nullptr, .kinematics = &map};
  const Result<Plan> plan = dsl::check_script(script, "test.dorsa", options);
  if (!plan.ok()) {
    std::ostringstream out;
    dsl::render(out, plan.diagnostics, script);
    throw std::runtime_error("the test's script does not check:\n" + out.str());
  }
  return *plan.value;
}

}  // namespace dorsa::engine::testing
