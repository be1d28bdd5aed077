// Golden tests of the settings readers' exact messages: every tests/settings/golden/NAME.toml is
// read by the reader its name starts with (safety-, sensors-, motors-, body-, controller-, map-)
// and what `dorsa` would print (the diagnostics with their source lines, or "ok") is compared
// byte for byte with NAME.expected. Patient profiles have theirs in tests/dsl/golden/profiles.
//
// To regenerate the expected files after a deliberate change of wording, run
//   DORSA_UPDATE_GOLDEN=1 build/tests/settings/settings_golden_test
// and review the diff with git before committing it.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dsl/dsl.hpp"
#include "engine/control/controller_settings.hpp"
#include "engine/plant/joint_motors.hpp"
#include "engine/plant/sensor_chain.hpp"
#include "engine/plant/body.hpp"
#include "engine/safety/safety_settings.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"

namespace dorsa {
namespace {

namespace fs = std::filesystem;

const fs::path kGoldenDir = fs::path(DORSA_SOURCE_DIR) / "tests/settings/golden";

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> golden_files() {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(kGoldenDir))
    if (entry.path().extension() == ".toml") names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

template <class T>
std::string rendered(const Result<T>& r, const std::string& name) {
  std::ostringstream out;
  dsl::render(out, r.diagnostics, read(kGoldenDir / name));
  if (r.ok()) out << name << ": ok\n";
  return out.str();
}

/// What the reader of `name`'s kind says about it; diagnostics name the file as `name`.
std::string output_of(const std::string& name) {
  const fs::path file = name;  // relative: the test runs in kGoldenDir
  if (name.starts_with("safety-")) return rendered(engine::load_safety_settings(file), name);
  if (name.starts_with("sensors-")) return rendered(engine::load_sensor_settings(file), name);
  if (name.starts_with("motors-")) return rendered(engine::load_joint_motors(file), name);
  if (name.starts_with("body-")) return rendered(engine::load_body(file), name);
  if (name.starts_with("controller-"))
    return rendered(engine::load_controller_settings(file), name);
  if (name.starts_with("map-")) return rendered(engine::load_linear_kinematic_map(file), name);
  return "no reader for this name: start it with safety-, sensors-, motors-, body-, "
         "controller- or map-\n";
}

class GoldenSettings : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenSettings, DiagnosticsAreExactly) {
  const std::string name = GetParam();
  const fs::path before = fs::current_path();
  fs::current_path(kGoldenDir);
  const std::string actual = output_of(name);
  fs::current_path(before);
  const fs::path expected_path = kGoldenDir / fs::path(name).replace_extension(".expected");
  if (const char* update = std::getenv("DORSA_UPDATE_GOLDEN");
      update != nullptr && *update != '\0') {
    std::ofstream(expected_path, std::ios::binary) << actual;
    return;
  }
  ASSERT_TRUE(fs::exists(expected_path))
      << expected_path << " is missing; DORSA_UPDATE_GOLDEN=1 writes it. Actual output:\n"
      << actual;
  EXPECT_EQ(read(expected_path), actual) << "golden file " << expected_path;
}

std::string test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = fs::path(info.param).stem().string();
  std::replace_if(
      name.begin(), name.end(), [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); },
      '_');
  return name;
}

INSTANTIATE_TEST_SUITE_P(Golden, GoldenSettings, ::testing::ValuesIn(golden_files()), test_name);

TEST(GoldenSettings, EveryReaderHasGoldenFiles) {
  const std::vector<std::string> names = golden_files();
  for (const std::string_view prefix :
       {"safety-", "sensors-", "motors-", "body-", "controller-", "map-"})
    EXPECT_TRUE(std::any_of(names.begin(), names.end(),
                            [&](const std::string& n) { return n.starts_with(prefix); }))
        << "no golden file for " << prefix;
}

}  // namespace
}  // namespace dorsa
