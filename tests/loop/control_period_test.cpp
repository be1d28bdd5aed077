// T has one owner (dsl/plan/control_period.hpp): the controllers are made for it, the loop ticks
// at their T, and a plant whose sensors convert at another period is refused when the run is
// prepared, through the real Simulation::prepare with a models folder whose sensors.toml differs.
#include "engine/loop/control_period.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "dsl/plan/control_period.hpp"
#include "engine/loop/simulation.hpp"
#include "tests/loop/loop_test_support.hpp"

namespace dorsa::engine {
namespace {

using testing::controller;
using testing::linear_map;
using testing::models_dir;
using testing::plan_of;

/// A plant that only reports how often it samples.
class SamplingPlant final : public Plant {
 public:
  explicit SamplingPlant(std::optional<PlantSampling> sampling) : sampling_(std::move(sampling)) {}
  SensorFrame sense() override { return {}; }
  void actuate(const JointVector&) override {}
  void advance(double) override {}
  PlantHealth health() const override { return {}; }
  std::optional<PlantSampling> sampling() const override { return sampling_; }

 private:
  std::optional<PlantSampling> sampling_;
};

TEST(ControlPeriod, SensorsAtTheControllersPeriodPass) {
  const ControllerSet twisting = controller("twisting", kControlPeriod_s);
  EXPECT_TRUE(check_control_period(SamplingPlant({{0.01, "sensors.toml"}}), twisting).empty());
  EXPECT_TRUE(check_control_period(SamplingPlant(std::nullopt), twisting).empty());
}

TEST(ControlPeriod, SensorsAtAnotherPeriodAreAnErrorNamingTheFile) {
  const Diagnostics d =
      check_control_period(SamplingPlant({{0.005, "m/sensors.toml"}}), controller("pd", 0.01));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].path, "m/sensors.toml");
  EXPECT_EQ(d[0].message,
            "the sensors convert every 0.005 s ([sampling] period_s) but the control period T is "
            "0.01 s (controller `pd`): the loop reads one new conversion every tick, so the two "
            "must be equal");
}

std::string read(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(ControlPeriod, PrepareRefusesSensorsThatDisagreeWithT) {
  // A copy of models/ whose sensors convert every 5 ms: the plant step (1 ms) divides it, so
  // only the period check can refuse it.
  const std::filesystem::path dir =
      std::filesystem::path(DORSA_BINARY_DIR) / "control_period_test" / "models";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir.parent_path());
  std::filesystem::copy(models_dir(), dir, std::filesystem::copy_options::recursive);
  std::string sensors = read(dir / kSensorsFile);
  const std::size_t at = sensors.find("period_s = 0.01");
  ASSERT_NE(at, std::string::npos);
  sensors.replace(at, 15, "period_s = 0.005");
  std::ofstream(dir / kSensorsFile, std::ios::binary) << sensors;

  const Plan plan = plan_of("flexion 5 deg in 2 s\nneutral in 2 s\n", linear_map());
  SimulationSpec spec;
  spec.models_dir = dir;
  const auto refused = Simulation::prepare(plan, linear_map(), spec);
  ASSERT_FALSE(refused.ok());
  ASSERT_EQ(refused.diagnostics.size(), 1u) << testing::describe(refused.diagnostics);
  EXPECT_EQ(refused.diagnostics[0].path, (dir / kSensorsFile).string());
  EXPECT_NE(refused.diagnostics[0].message.find("every 0.005 s"), std::string::npos);

  // The shipped files at another T: the controllers are made for 0.02 s, the sensors are not.
  SimulationSpec slow;
  slow.models_dir = models_dir();
  slow.period_s = 0.02;
  const auto slower = Simulation::prepare(plan, linear_map(), slow);
  ASSERT_FALSE(slower.ok());
  EXPECT_NE(slower.diagnostics.at(0).message.find("control period T is 0.02 s"), std::string::npos)
      << testing::describe(slower.diagnostics);

  // And at T itself, the shipped files prepare, and the loop ticks at the controllers' T.
  SimulationSpec shipped;
  shipped.models_dir = models_dir();
  const auto ok = Simulation::prepare(plan, linear_map(), shipped);
  ASSERT_TRUE(ok.ok()) << testing::describe(ok.diagnostics);
  EXPECT_EQ((*ok.value)->controllers().sample_s(), kControlPeriod_s);
}

}  // namespace
}  // namespace dorsa::engine
