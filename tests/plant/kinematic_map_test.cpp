// The pad-keeping kinematic map: every pad on its body point along paths across the whole
// clinical posture box, a function of the posture alone, its column the linear map's and its arm
// rows' first-order part fitted within tolerance; and in the plant, joints driven exactly along
// it leave the straps all but slack — the 23 motors do not fight each other through the pads.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "engine/tools/arm_row_fit.hpp"
#include "tests/plant/plant_test_support.hpp"

namespace dorsa::engine {
namespace {

using plant_testing::exact_options;
using plant_testing::named_body;
using plant_testing::make_plant;
using plant_testing::models_dir;
using plant_testing::pad_map;
using plant_testing::PadExtremes;
using plant_testing::TruthPd;

constexpr double kDeg = std::numbers::pi / 180.0;

/// The corners of the clinical posture box.
std::vector<TrunkPosture> corners() {
  std::vector<TrunkPosture> out;
  for (double f : {-kClinicalMaxima[0].negative_deg, kClinicalMaxima[0].positive_deg})
    for (double s : {-kClinicalMaxima[1].negative_deg, kClinicalMaxima[1].positive_deg})
      for (double r : {-kClinicalMaxima[2].negative_deg, kClinicalMaxima[2].positive_deg})
        out.push_back({f, s, r});
  return out;
}

TEST(PadKinematicMap, PadsStayOnTheBodyAlongPathsAcrossTheWholeBox) {
  const PadConsistentKinematicMap& map = pad_map();
  EXPECT_FALSE(map.affine());
  std::vector<std::pair<TrunkPosture, TrunkPosture>> paths;
  const std::vector<TrunkPosture> c = corners();
  for (const TrunkPosture& corner : c)
    paths.emplace_back(kNeutral, corner);
  for (std::size_t i = 0; i < c.size(); ++i)
    paths.emplace_back(c[i], c[c.size() - 1 - i]);
  for (const auto& [from, to] : paths) {
    JointVector previous = JointVector::Zero();
    JointVector before_previous = JointVector::Zero();
    for (int k = 0; k <= 40; ++k) {
      const double p = k / 40.0;
      TrunkPosture posture;
      for (TrunkAxis a : kTrunkAxes)
        posture[a] = from[a] + (to[a] - from[a]) * p;
      const PadKinematicsSolution s = map.solve(posture);
      ASSERT_TRUE(s.converged);
      EXPECT_LT(s.max_pad_error_m, 1e-9);
      for (std::size_t j = 0; j < kJointCount; ++j) {
        EXPECT_TRUE(map.limits()[j].contains(s.joints_deg[static_cast<Eigen::Index>(j)]))
            << kJointNames[j] << " at " << posture.flexion_deg << "/" << posture.side_flexion_deg
            << "/" << posture.rotation_deg;
      }
      // Smooth along the path: no branch switch (second differences stay small).
      if (k >= 2) {
        const double bend = (s.joints_deg - 2.0 * previous + before_previous).cwiseAbs().maxCoeff();
        EXPECT_LT(bend, 0.5) << "k = " << k;
      }
      before_previous = previous;
      previous = s.joints_deg;
    }
  }
}

TEST(PadKinematicMap, TheSamePostureGivesTheSameAnglesWhateverCameBefore) {
  const TrunkPosture posture{37.0, -11.0, 9.5};
  auto fresh = PadConsistentKinematicMap::load(models_dir());
  ASSERT_TRUE(fresh.ok());
  const JointVector first = fresh.value->joints_deg(posture);
  for (const TrunkPosture& other : corners())
    (void)fresh.value->joints_deg(other);
  EXPECT_EQ(fresh.value->joints_deg(posture), first);  // bit for bit
  EXPECT_EQ(pad_map().joints_deg(posture), first);
  EXPECT_EQ(fresh.value->joints_deg(kNeutral), JointVector::Zero());
}

TEST(PadKinematicMap, ColumnAndTrunkBendByTheLinearMapsShares) {
  const PadConsistentKinematicMap& map = pad_map();
  const TrunkPosture posture{40.0, 15.0, -12.0};
  const JointVector q = map.joints_deg(posture);
  const JointVector linear = map.linear().joints_deg(posture);
  EXPECT_EQ(q.tail<kColumnJointCount>(), linear.tail<kColumnJointCount>());
  const std::array<double, 6> trunk = map.trunk_hinges_deg(posture);
  EXPECT_NEAR(trunk[0] + trunk[3], 40.0, 1e-12);   // flexion, shared by the two levels
  EXPECT_NEAR(trunk[1] + trunk[4], 15.0, 1e-12);   // side flexion
  EXPECT_NEAR(trunk[2] + trunk[5], -12.0, 1e-12);  // rotation, all thoracic
  EXPECT_EQ(trunk[2], 0.0);
}

// The pads' pressure sensors read along the skin's normal; the controllers take that normal from
// the link each arm is mounted on (pad_normal_ sites). Along the map the two are the same axis:
// the map bends the trunk with the column.
TEST(PadKinematicMap, TheControllersPadNormalsAreTheSkinsNormalsAlongIt) {
  auto loaded = load_mjcf(models_dir() / kPlantModelFile);
  ASSERT_TRUE(loaded.ok());
  const mjModel& m = **loaded.value;
  auto layout = OrthosisLayout::resolve(m, "plant.xml");
  auto trunk = TrunkLayout::resolve(m, "plant.xml");
  ASSERT_TRUE(layout.ok() && trunk.ok());
  MjDataPtr d = make_data(m);
  std::vector<TrunkPosture> postures = corners();
  postures.push_back({30.0, 0.0, 0.0});
  postures.push_back({0.0, 0.0, 18.0});
  for (const TrunkPosture& posture : postures) {
    const JointVector q = pad_map().joints_deg(posture);
    const std::array<double, 6> hinges = pad_map().trunk_hinges_deg(posture);
    for (std::size_t j = 0; j < kJointCount; ++j)
      d->qpos[layout.value->joints[j].qpos] = q[static_cast<Eigen::Index>(j)] * kDeg;
    for (std::size_t h = 0; h < kTrunkHingeCount; ++h)
      d->qpos[trunk.value->hinges[h].qpos] = hinges[h] * kDeg;
    mj_kinematics(&m, d.get());
    double tip_off_deg = 0.0;
    for (std::size_t pad = 0; pad < kPadCount; ++pad) {
      const auto z = [&](int site) {
        return Eigen::Vector3d{d->site_xmat[9 * site + 2], d->site_xmat[9 * site + 5],
                               d->site_xmat[9 * site + 8]};
      };
      const Eigen::Vector3d skin = z(trunk.value->body_sites[pad]);
      EXPECT_GT(z(layout.value->pad_normal_sites[pad]).dot(skin), 1.0 - 1e-12)
          << pad_name(pad) << " at " << posture.flexion_deg << ", " << posture.side_flexion_deg
          << ", " << posture.rotation_deg;
      tip_off_deg = std::max(
          tip_off_deg, std::acos(std::min(1.0, z(layout.value->pad_sites[pad]).dot(skin))) / kDeg);
    }
    // The arm's last link does not turn with the skin (three joints place the pad, none orients
    // it): a sensor fixed to it would read along an axis tens of degrees off the skin's normal.
    if (posture.flexion_deg == kClinicalMaxima[0].positive_deg) {
      EXPECT_GT(tip_off_deg, 20.0);
    }
  }
}

TEST(PadKinematicMap, TheFilesArmRowsAreTheFirstOrderPartAndItsLimitsLeaveMargin) {
  const ArmRowFit fit = fit_arm_rows(pad_map());
  EXPECT_TRUE(fit.all_converged);
  const KinematicCoefficients& file = pad_map().linear().coefficients();
  for (std::size_t j = 0; j < kArmCount * kJointsPerArm; ++j)
    for (Eigen::Index a = 0; a < 3; ++a)
      EXPECT_NEAR(file(static_cast<Eigen::Index>(j), a),
                  fit.deg_per_deg(static_cast<Eigen::Index>(j), a), 2e-3)
          << kJointNames[j] << " axis " << a << ": rerun dorsa_fit_arm_rows";
  // The mechanical-limit check: the exact map stays 10° inside every limit over the box.
  for (std::size_t j = 0; j < kJointCount; ++j) {
    EXPECT_GE(fit.ik_range[j].min_deg, pad_map().limits()[j].min_deg + 10.0) << kJointNames[j];
    EXPECT_LE(fit.ik_range[j].max_deg, pad_map().limits()[j].max_deg - 10.0) << kJointNames[j];
  }
}

/// A ghost of a volunteer's trunk: their geometry and straps, but no stiffness, no damping and a
/// hundredth of their mass, so that it goes wherever the pads take it. Any strap stretch is then
/// the orthosis disagreeing with itself (or with the body's geometry), not the body resisting.
Body ghost(const std::string& name) {
  Body p = named_body(name);
  p.stiffness_N_m_per_rad.fill(0.0);
  p.damping_N_m_s_per_rad.fill(0.0);
  for (SegmentInertia* s : {&p.lumbar, &p.thoracic}) {
    s->mass_kg *= 0.1;
    s->inertia_kg_m2 *= 0.1;
  }
  p.guarding.reset();
  return p;
}

/// A therapy-like sequence through the box: flexion, rotation on top, side flexion, back.
PadExtremes drive(SimulatedOrthosis& plant, const KinematicMap& map) {
  TruthPd pd(plant);
  PadExtremes extremes;
  const std::vector<TrunkPosture> waypoints{kNeutral,          {40.0, 0.0, 0.0},
                                            {40.0, 0.0, 15.0}, {20.0, 15.0, 15.0},
                                            {-20.0, 0.0, 0.0}, kNeutral};
  for (std::size_t i = 1; i < waypoints.size(); ++i)
    plant_testing::follow(pd, plant, map, waypoints[i - 1], waypoints[i], 5.0, &extremes);
  EXPECT_EQ(plant.health().fault, PlantFault::none) << plant.health().detail;
  return extremes;
}

TEST(PadKinematicMap, DrivingTheJointsAlongItLeavesTheStrapsAllButSlack) {
  auto plant = make_plant(ghost("volunteer1"), exact_options());
  ASSERT_TRUE(plant);
  const PadExtremes along_map = drive(*plant, pad_map());
  // Tracking errors of the PD and the ghost's inertia only: measured 0.22 mm and 0.44 N (the
  // truth PD's error is mostly the gear friction of the drives sized for the admissible pad
  // forces, 0.6 N·m at an arm and 3 N·m at the column; 0.06 mm with the first, smaller drives).
  EXPECT_LT(along_map.stretch_m, 0.3e-3);
  EXPECT_LT(along_map.force_N, 0.6);

  // The first-order rows alone make the motors fight through the pads (measured 5.8 mm, 15 N).
  auto linear_plant = make_plant(ghost("volunteer1"), exact_options());
  const PadExtremes along_rows = drive(*linear_plant, pad_map().linear());
  std::fprintf(
      stderr, "straps along the map %.3f mm %.2f N, along the linear rows %.2f mm %.1f N\n",
      1e3 * along_map.stretch_m, along_map.force_N, 1e3 * along_rows.stretch_m, along_rows.force_N);
  EXPECT_GT(along_rows.stretch_m, 10.0 * along_map.stretch_m);
  EXPECT_GT(along_rows.force_N, 10.0);
}

TEST(PadKinematicMap, ASmallerVolunteerFitsTheOrthosisLessWell) {
  auto design = make_plant(ghost("volunteer1"), exact_options());
  auto smaller = make_plant(ghost("volunteer2"), exact_options());
  ASSERT_TRUE(design && smaller);
  const PadExtremes fits = drive(*design, pad_map());
  const PadExtremes misfits = drive(*smaller, pad_map());
  std::fprintf(stderr, "straps of the design build %.3f mm %.2f N, of the smaller %.3f mm %.2f N\n",
               1e3 * fits.stretch_m, fits.force_N, 1e3 * misfits.stretch_m, misfits.force_N);
  // Her joints are lower than the column's: the straps drag along her back as she bends
  // (measured 1.03 mm on the ghost, against 0.22 mm for the design build, whose figure is the
  // truth PD's friction floor; 0.85 and 0.06 mm with the first, smaller drives).
  EXPECT_GT(misfits.stretch_m, 4.0 * fits.stretch_m);
  EXPECT_GT(misfits.stretch_m, 0.5e-3);
}

}  // namespace
}  // namespace dorsa::engine
