// The joints' DC motors (models/motors.toml, engine/model/dc_motor.hpp): the file's values, the
// saturation at the supply and the back-EMF, and in the plant a joint at full duty settling at the
// speed where its motor's torque meets the gear's friction — near its no-load speed.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "engine/plant/joint_motors.hpp"
#include "tests/plant/plant_test_support.hpp"

namespace dorsa::engine {
namespace {

using plant_testing::models_dir;
constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Motors, ColumnAndArmGroupsFromTheFile) {
  auto motors = load_joint_motors(models_dir() / kMotorsFile);
  ASSERT_TRUE(motors.ok());
  const DcMotor& alpha1 = (*motors.value)[*joint_index("alpha1")];
  const DcMotor& theta32 = (*motors.value)[*joint_index("theta32")];
  EXPECT_EQ(alpha1.gear_ratio, 160.0);
  EXPECT_EQ(theta32.gear_ratio, 200.0);
  EXPECT_EQ(alpha1.supply_V, 24.0);
  // The figures motors.toml quotes.
  EXPECT_NEAR(alpha1.joint_torque_N_m(1.0, 0.0), 270.6, 0.05);
  EXPECT_NEAR(alpha1.no_load_speed_rad_s(), 4.97, 0.005);
  EXPECT_NEAR(alpha1.back_emf_damping_N_m_s(), 54.5, 0.05);
  EXPECT_NEAR(theta32.joint_torque_N_m(1.0, 0.0), 34.3, 0.05);
  EXPECT_NEAR(theta32.no_load_speed_rad_s(), 5.11, 0.005);
  EXPECT_NEAR(theta32.back_emf_damping_N_m_s(), 6.72, 0.005);
}

TEST(Motors, TorqueSaturatesAtTheSupplyAndFallsWithSpeed) {
  auto motors = load_joint_motors(models_dir() / kMotorsFile);
  ASSERT_TRUE(motors.ok());
  for (const DcMotor& m : *motors.value) {
    const double stall = m.joint_torque_N_m(1.0, 0.0);
    EXPECT_EQ(m.joint_torque_N_m(3.0, 0.0), stall);  // |duty| ≤ 1: the supply is all there is
    EXPECT_EQ(m.joint_torque_N_m(-3.0, 0.0), -stall);
    EXPECT_NEAR(m.joint_torque_N_m(1.0, m.no_load_speed_rad_s()), 0.0, 1e-9);  // back-EMF
    EXPECT_NEAR(m.joint_torque_N_m(1.0, 0.5 * m.no_load_speed_rad_s()), 0.5 * stall, 1e-9);
    EXPECT_NEAR(m.joint_torque_N_m(0.0, 1.0), -m.back_emf_damping_N_m_s(), 1e-9);  // braking
  }
}

TEST(Motors, BadFilesAreClearErrors) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "dorsa-motors.toml";
  {
    std::ofstream out(file);
    out << "[[group]]\nname = \"column\"\njoints = [\"alpha1\", \"alpha9\"]\nsupply_V = 24.0\n"
           "gear_ratio = 300.0\ngear_efficiency = 1.5\ntorque_constant_N_m_per_A = 0.02\n"
           "back_emf_V_s_per_rad = 0.02\nresistance_ohm = 2.0\nrotor_inertia_kg_m2 = 1e-6\n";
  }
  auto motors = load_joint_motors(file);
  ASSERT_FALSE(motors.ok());
  std::string all;
  for (const Diagnostic& d : motors.diagnostics)
    all += fmt::format("{}:{}: {}\n", d.line, d.column, d.message);
  EXPECT_NE(all.find("6:19: `gear_efficiency` in [[group]] `column` = 1.5 is outside [0.05, 1]"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("unknown joint `alpha9` in [[group]] `column`; did you mean `alpha1`?"),
            std::string::npos)
      << all;
  std::filesystem::remove(file);

  auto missing = load_joint_motors(models_dir() / "no-such-motors.toml");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.diagnostics.front().message.find("cannot read"), std::string::npos);
}

/// Full duty on one joint whose axis is vertical (no gravity torque), every other joint braked.
void expect_settles_near_no_load_speed(std::string_view joint, double after_s) {
  auto plant = plant_testing::make_plant("none", plant_testing::exact_options());
  ASSERT_TRUE(plant);
  const std::size_t j = *joint_index(joint);
  JointVector duty = JointVector::Zero();
  duty[static_cast<Eigen::Index>(j)] = 1.0;
  plant->actuate(duty);
  plant->advance(after_s);
  const double speed = plant->truth().velocity_deg_s[static_cast<Eigen::Index>(j)] * kDeg;

  const DcMotor& motor = plant->motors()[j];
  const int dof = plant->layout().joints[j].dof;
  const double friction = plant->model().dof_frictionloss[dof];
  const double viscous = plant->model().dof_damping[dof];
  // Steady state: stall torque − back-EMF·ω − viscous·ω − Coulomb friction = 0.
  const double expected =
      (motor.joint_torque_N_m(1.0, 0.0) - friction) / (motor.back_emf_damping_N_m_s() + viscous);
  EXPECT_NEAR(speed, expected, 0.01 * expected) << joint;
  EXPECT_GT(speed, 0.9 * motor.no_load_speed_rad_s()) << joint;
  EXPECT_LT(speed, motor.no_load_speed_rad_s()) << joint;
}

TEST(Motors, AColumnJointAtFullDutySettlesNearItsNoLoadSpeed) {
  expect_settles_near_no_load_speed("alpha5", 0.07);  // about 20° of its 30
}

TEST(Motors, AnArmJointAtFullDutySettlesNearItsNoLoadSpeed) {
  expect_settles_near_no_load_speed("theta11", 0.14);  // 40° of its 45
}

}  // namespace
}  // namespace dorsa::engine
