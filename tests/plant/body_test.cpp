// The bodies the orthosis holds (models/bodies/*.toml): the profiles load or say why not, the
// foam dummies are light and as stiff as their foam, the volunteers carry their own trunk and
// resist with K_st, guarding comes and goes by seed, and the pads read nothing at neutral and more
// the further the orthosis is from the body.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "engine/plant/guarding_schedule.hpp"
#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "tests/plant/plant_test_support.hpp"

namespace dorsa::engine {
namespace {

using plant_testing::exact_options;
using plant_testing::make_plant;
using plant_testing::models_dir;
using plant_testing::named_body;
using plant_testing::pad_map;
using plant_testing::TruthPd;
constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Bodies, EveryProfileLoads) {
  EXPECT_EQ(body_names(models_dir()),
            (std::vector<std::string>{"firm", "medium", "none", "soft", "volunteer1", "volunteer2",
                                      "volunteer3"}));
  EXPECT_EQ(named_body("none").kind, BodyKind::none);
  EXPECT_EQ(named_body("soft").kind, BodyKind::foam);
  EXPECT_EQ(named_body("volunteer2").kind, BodyKind::volunteer);
  EXPECT_TRUE(named_body("volunteer1").guarding.has_value());
  EXPECT_FALSE(named_body("medium").guarding.has_value());
  // Volunteer 3 is volunteer 2 guarding three times harder (issue 8's stress case).
  ASSERT_TRUE(named_body("volunteer3").guarding.has_value());
  EXPECT_DOUBLE_EQ(named_body("volunteer3").guarding->factor,
                   3.0 * named_body("volunteer2").guarding->factor);
}

TEST(Bodies, AnUnknownProfileListsTheValidOnes) {
  auto plant = make_simulated_orthosis(models_dir(), "mediun", PlantOptions{});
  ASSERT_FALSE(plant.ok());
  EXPECT_EQ(plant.diagnostics.front().message,
            "unknown body 'mediun'; the bodies are: firm, medium, none, soft, "
            "volunteer1, volunteer2, volunteer3");
}

TEST(Bodies, ABrokenProfileSaysWhereAndWhy) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "dorsa-broken-profile.toml";
  {
    std::ifstream in(models_dir() / "bodies" / "volunteer1.toml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("mass_kg = 8.71"), 14, "mass_kg = -8.7");
    text.replace(text.find("factor = 3.0"), 12, "factr = 3.0");
    std::ofstream(file) << text;
  }
  auto profile = load_body(file);
  ASSERT_FALSE(profile.ok());
  std::string all;
  for (const Diagnostic& d : profile.diagnostics)
    all += fmt::format("{}:{}: {}\n", d.line, d.column, d.message);
  EXPECT_NE(all.find("`mass_kg` in [segments.lumbar] = -8.7 kg is outside [0.01, 200] kg"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("unknown key `factr` in [guarding]; did you mean `factor`?"),
            std::string::npos)
      << all;
  std::filesystem::remove(file);

  // A models folder without its motors: the plant cannot be made, and says which file.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "dorsa-models-copy";
  std::filesystem::remove_all(dir);
  std::filesystem::copy(models_dir(), dir, std::filesystem::copy_options::recursive);
  std::filesystem::remove(dir / "motors.toml");
  auto plant = make_simulated_orthosis(dir, "medium", PlantOptions{});
  ASSERT_FALSE(plant.ok());
  EXPECT_EQ(plant.diagnostics.front().path, (dir / "motors.toml").string());
  EXPECT_NE(plant.diagnostics.front().message.find("cannot read"), std::string::npos);
  std::filesystem::remove_all(dir);
}

/// E·I/L of an elliptic foam cylinder, written out independently of the loader.
struct FoamFigures {
  double lumbar_kg, thoracic_kg, k_flexion_lumbar, k_flexion_thoracic, k_side_lumbar;
};
FoamFigures foam_figures(double density, double modulus) {
  const double a = 0.15, b = 0.10, area = std::numbers::pi * a * b;
  const double i_y = std::numbers::pi * a * b * b * b / 4.0;
  const double i_x = std::numbers::pi * b * a * a * a / 4.0;
  return {density * area * 0.20, density * area * 0.25, modulus * i_y / 0.20, modulus * i_y / 0.25,
          modulus * i_x / 0.20};
}

TEST(Bodies, FoamDummiesAreLightWithTheirFoamsStiffness) {
  const std::array<std::pair<const char*, FoamFigures>, 3> dummies{
      std::pair{"soft", foam_figures(25.0, 19.5e3)}, std::pair{"medium", foam_figures(40.0, 50e3)},
      std::pair{"firm", foam_figures(60.0, 112.5e3)}};
  for (const auto& [name, expected] : dummies) {
    const Body p = named_body(name);
    EXPECT_NEAR(p.lumbar.mass_kg, expected.lumbar_kg, 1e-9) << name;
    EXPECT_NEAR(p.thoracic.mass_kg, expected.thoracic_kg, 1e-9) << name;
    EXPECT_LT(p.lumbar.mass_kg + p.thoracic.mass_kg, 1.5) << name;  // foam carries nothing
    EXPECT_NEAR(p.stiffness_N_m_per_rad[0], expected.k_flexion_lumbar, 1e-9) << name;
    EXPECT_NEAR(p.stiffness_N_m_per_rad[3], expected.k_flexion_thoracic, 1e-9) << name;
    EXPECT_NEAR(p.stiffness_N_m_per_rad[1], expected.k_side_lumbar, 1e-9) << name;
    EXPECT_EQ(p.gravity_compensation, 0.0);
  }
}

/// The torque the pads and gravity exert at each trunk hinge, per radian of that hinge, once the
/// orthosis has held the body still at a posture: the body's stiffness as a tester would measure
/// it, by quasi-static force and angle.
std::array<double, kTrunkHingeCount> measured_stiffness(SimulatedOrthosis& plant,
                                                        const TrunkPosture& posture) {
  TruthPd pd(plant);
  plant_testing::follow(pd, plant, pad_map(), kNeutral, posture, 4.0);
  pd.hold(pad_map().joints_deg(posture), 3.0);
  const TrunkState trunk = plant.trunk();
  // Gravity's generalized force at this posture, from the plant's own model.
  MjDataPtr d = make_data(plant.model());
  mju_copy(d->qpos, plant.data().qpos, plant.model().nq);
  mj_forward(&plant.model(), d.get());
  std::array<double, kTrunkHingeCount> k{};
  auto layout = TrunkLayout::resolve(plant.model(), "plant.xml");
  for (std::size_t h = 0; h < kTrunkHingeCount; ++h) {
    const int dof = layout.value->hinges[h].dof;
    const double external = trunk.pad_torque_N_m[h] - d->qfrc_bias[dof];
    k[h] = std::abs(trunk.angle_deg[h]) > 0.5 ? external / (trunk.angle_deg[h] * kDeg) : 0.0;
  }
  return k;
}

TEST(Bodies, EachDummyResistsWithItsFoamsStiffness) {
  for (const char* name : {"soft", "medium", "firm"}) {
    auto plant = make_plant(name, exact_options());
    ASSERT_TRUE(plant);
    const std::array<double, kTrunkHingeCount> k = measured_stiffness(*plant, {15.0, 0.0, 0.0});
    const Body& p = plant->body();
    EXPECT_NEAR(k[0], p.stiffness_N_m_per_rad[0], 0.03 * p.stiffness_N_m_per_rad[0]) << name;
    EXPECT_NEAR(k[3], p.stiffness_N_m_per_rad[3], 0.03 * p.stiffness_N_m_per_rad[3]) << name;
  }
  auto medium = make_plant("medium", exact_options());
  const std::array<double, kTrunkHingeCount> side = measured_stiffness(*medium, {0.0, 12.0, 0.0});
  const Body& p = medium->body();
  EXPECT_NEAR(side[1], p.stiffness_N_m_per_rad[1], 0.03 * p.stiffness_N_m_per_rad[1]);
  EXPECT_NEAR(side[4], p.stiffness_N_m_per_rad[4], 0.03 * p.stiffness_N_m_per_rad[4]);
}

TEST(Bodies, VolunteersCarryTheirOwnTrunkWithoutTheOrthosis) {
  for (const char* name : {"volunteer1", "volunteer2", "volunteer3"}) {
    Body alone = named_body(name);
    for (PadStrap& strap : alone.straps)
      strap = PadStrap{};  // unstrapped
    auto plant = make_plant(alone, exact_options());
    ASSERT_TRUE(plant);
    plant->advance(5.0);
    for (double a : plant->trunk().angle_deg)
      EXPECT_LT(std::abs(a), 0.01) << name;

    // A limp trunk (no postural control of its weight) would not stay upright.
    Body limp = alone;
    limp.gravity_compensation = 0.0;
    auto falls = make_plant(limp, exact_options());
    falls->advance(5.0);
    EXPECT_GT(std::abs(falls->truth().trunk.flexion_deg), 5.0) << name;
  }
}

TEST(Bodies, AVolunteerResistsWithKst) {
  auto plant = make_plant("volunteer1", exact_options());
  ASSERT_TRUE(plant);
  TruthPd pd(*plant);
  const TrunkPosture flexed{12.0, 0.0, 0.0};
  plant_testing::PadExtremes extremes;
  plant_testing::follow(pd, *plant, pad_map(), kNeutral, flexed, 4.0, &extremes);
  pd.hold(pad_map().joints_deg(flexed), 3.0, &extremes);
  const TrunkState trunk = plant->trunk();
  const Body& p = plant->body();
  // The volunteer's muscles carry the weight, so the pads' torque is K_st (φ_s − φ) alone.
  for (std::size_t h : {0u, 3u}) {
    const double expected = p.stiffness_N_m_per_rad[h] * trunk.angle_deg[h] * kDeg;
    EXPECT_NEAR(trunk.pad_torque_N_m[h], expected, 0.02 * std::abs(expected)) << h;
  }
  // Therapy-sized forces: a few to a few tens of newtons, nothing like carrying a limp trunk.
  EXPECT_GT(extremes.force_N, 3.0);
  EXPECT_LT(extremes.force_N, 30.0);
}

TEST(Bodies, GuardingEpisodesAreSeededAndReproducible) {
  GuardingSettings settings;  // 60 s apart on average, 1–4 s, ×3
  const auto run = [&](std::uint64_t seed) {
    GuardingSchedule schedule(settings, true, seed);
    double peak = 1.0, t = 0.0;
    for (; t < 3600.0; t += 0.01)
      peak = std::max(peak, schedule.level(t));
    return std::pair{schedule.episodes(), peak};
  };
  const auto [episodes, peak] = run(5);
  EXPECT_NEAR(static_cast<double>(episodes.size()), 3600.0 / 63.0, 4.0 * std::sqrt(57.0));
  EXPECT_NEAR(peak, 3.0, 1e-6);
  for (const GuardingEpisode& e : episodes) {
    EXPECT_GE(e.duration_s, 1.0);
    EXPECT_LE(e.duration_s, 4.0);
  }
  const auto [again, peak_again] = run(5);
  ASSERT_EQ(again.size(), episodes.size());
  for (std::size_t i = 0; i < again.size(); ++i)
    EXPECT_EQ(again[i].start_s, episodes[i].start_s);
  EXPECT_NE(run(6).first.front().start_s, episodes.front().start_s);

  GuardingSchedule off(settings, false, 5);
  for (double t = 0.0; t < 600.0; t += 0.1)
    EXPECT_EQ(off.level(t), 1.0);
  EXPECT_TRUE(off.episodes().empty());

  // Inside an episode the level is the factor; outside, 1.
  GuardingSchedule schedule(settings, true, 5);
  schedule.level(episodes.front().start_s + 0.5 * episodes.front().duration_s);
  EXPECT_NEAR(schedule.level(episodes.front().start_s + 0.5 * episodes.front().duration_s), 3.0,
              1e-9);
  EXPECT_EQ(schedule.level(episodes[1].start_s - 0.01), 1.0);
}

TEST(Bodies, AGuardingVolunteerResistsHarder) {
  PlantOptions options = exact_options();
  options.guarding = true;
  options.seed = 3;
  auto plant = make_plant("volunteer1", options);
  ASSERT_TRUE(plant);
  TruthPd pd(*plant);
  const TrunkPosture flexed{10.0, 0.0, 0.0};
  plant_testing::follow(pd, *plant, pad_map(), kNeutral, flexed, 3.0);
  const JointVector hold = pad_map().joints_deg(flexed);
  double calm_force = 0.0, guarding_force = 0.0;
  while (plant->time_s() < 120.0) {
    pd.hold(hold, 0.1);
    const double level = plant->guarding_level();
    const double force = plant->pads()[0].force_on_body_N.norm();
    if (level == 1.0 && plant->guarding_episodes().empty()) calm_force = force;
    if (level > 2.99) {
      guarding_force = force;
      break;
    }
  }
  ASSERT_FALSE(plant->guarding_episodes().empty()) << "no episode within 120 s with this seed";
  EXPECT_GT(calm_force, 1.0);
  EXPECT_GT(guarding_force, 2.0 * calm_force);
}

TEST(Bodies, PadsReadNothingAtNeutralAndMoreTheFurtherTheOrthosisIsFromTheBody) {
  auto plant = make_plant("medium", exact_options());
  ASSERT_TRUE(plant);
  TruthPd pd(*plant);
  plant_testing::PadExtremes at_rest;
  pd.hold(JointVector::Zero(), 1.0, &at_rest);
  EXPECT_LT(at_rest.force_N, 0.05);
  const std::size_t theta12 = *joint_index("theta12");
  std::vector<double> force;
  for (double offset_deg : {1.0, 2.0, 4.0}) {
    JointVector q = JointVector::Zero();
    q[static_cast<Eigen::Index>(theta12)] = offset_deg;
    pd.hold(q, 1.5);
    force.push_back(plant->pads()[0].force_on_body_N.norm());
  }
  EXPECT_GT(force[0], 1.0);
  EXPECT_NEAR(force[1] / force[0], 2.0, 0.2);  // an elastic strap: about linear
  EXPECT_NEAR(force[2] / force[1], 2.0, 0.2);
}

}  // namespace
}  // namespace dorsa::engine
