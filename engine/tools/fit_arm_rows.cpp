// dorsa-fit-arm-rows: fits the first-order arm rows of models/kinematic-map.toml to the
// pad-keeping inverse kinematics of the orthosis model and checks the joints' mechanical ranges
// over the clinical posture box. Prints the rows in the file's format for the plant engineer to
// paste (tests/plant/kinematic_map_test.cpp keeps the file within tolerance of them).
#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "engine/tools/arm_row_fit.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Fit the kinematic map's first-order arm rows to the orthosis's inverse kinematics"};
  std::string models = DORSA_SOURCE_MODELS_DIR;
  double margin_deg = 10.0;
  app.add_option("--models", models, "The models folder (kinematic-map.toml, plant.xml)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--margin", margin_deg, "Degrees of mechanical range beyond what the box needs")
      ->check(CLI::Range(0.0, 45.0));
  CLI11_PARSE(app, argc, argv);

  auto map = dorsa::engine::PadConsistentKinematicMap::load(models);
  if (!map.ok()) {
    for (const dorsa::Diagnostic& d : map.diagnostics)
      std::fprintf(stderr, "%s:%u:%u: error: %s\n", d.path.c_str(), d.line, d.column,
                   d.message.c_str());
    return 1;
  }
  const dorsa::engine::ArmRowFit fit =
      dorsa::engine::fit_arm_rows(*map.value, dorsa::kClinicalMaxima, margin_deg);
  std::fputs(dorsa::engine::format_arm_rows(fit).c_str(), stdout);

  // The mechanical-limit check against the file as it is.
  int outside = 0;
  for (std::size_t j = 0; j < dorsa::kJointCount; ++j) {
    const dorsa::JointLimit& have = map.value->limits()[j];
    const dorsa::JointLimit& need = fit.ik_range[j];
    if (need.min_deg < have.min_deg + margin_deg || need.max_deg > have.max_deg - margin_deg) {
      ++outside;
      std::fprintf(stderr, "%s needs [%.1f, %.1f] deg, the file allows [%.1f, %.1f]\n",
                   std::string{dorsa::kJointNames[j]}.c_str(), need.min_deg, need.max_deg,
                   have.min_deg, have.max_deg);
    }
  }
  std::fprintf(stderr,
               "%d postures, largest pad error %.2g m, %s; %d joint(s) short of the %.0f "
               "deg margin\n",
               fit.postures, fit.max_pad_error_m,
               fit.all_converged ? "all converged" : "NOT ALL CONVERGED", outside, margin_deg);
  return fit.all_converged && outside == 0 ? 0 : 1;
}
