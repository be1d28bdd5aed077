// The plant in a loop at the control period T = 0.01 s: a simple PD on the truth through the
// motors follows therapy-sized moves within the default pad force limit; the plant step of 1 ms
// is as accurate as a finer one; the perturbation is seeded; advance() keeps time and the sensors'
// clock whatever the slices it is called with.
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "tests/plant/plant_test_support.hpp"

namespace dorsa::engine {
namespace {

using plant_testing::exact_options;
using plant_testing::make_plant;
using plant_testing::models_dir;
using plant_testing::pad_map;
using plant_testing::PadExtremes;
using plant_testing::TruthPd;

struct MoveResult {
  PadExtremes extremes;
  double measured_force_N = 0.0;  ///< the largest |pad sensor reading|
  double hold_flexion_deg = 0.0;  ///< the body's true flexion at the end of the hold
};

/// Out to `target`, hold, back; the PD at T = 0.01 s on the (perturbed) plant.
MoveResult flex_and_return(SimulatedOrthosis& plant, const TrunkPosture& target) {
  TruthPd pd(plant, 0.01);
  MoveResult r;
  const auto observe = [&] {
    for (double f : plant.sense().pad_force_N)
      r.measured_force_N = std::max(r.measured_force_N, std::abs(f));
  };
  plant_testing::follow(pd, plant, pad_map(), kNeutral, target, 8.0, &r.extremes);
  observe();
  pd.hold(pad_map().joints_deg(target), 3.0, &r.extremes);
  observe();
  r.hold_flexion_deg = plant.truth().trunk.flexion_deg;
  plant_testing::follow(pd, plant, pad_map(), target, kNeutral, 8.0, &r.extremes);
  EXPECT_EQ(plant.health().fault, PlantFault::none) << plant.health().detail;
  return r;
}

TEST(ClosedLoop, APdOnTheTruthFlexesTheMediumDummyTwentyDegreesWithinTheForceLimit) {
  PlantOptions options;  // perturbed masses, friction and motors; noisy sensors
  options.seed = 11;
  auto plant = make_plant("medium", options);
  ASSERT_TRUE(plant);
  const MoveResult r = flex_and_return(*plant, {20.0, 0.0, 0.0});
  EXPECT_LT(r.extremes.force_N, kDefaultForceLimit_N);
  EXPECT_LT(r.measured_force_N, kDefaultForceLimit_N);
  EXPECT_GT(r.extremes.force_N, 2.0);
  // The straps give a little and the soft 100 Hz PD lets the foam and the perturbed masses push
  // the column back (no integral action): within 3°.
  EXPECT_NEAR(r.hold_flexion_deg, 20.0, 3.0);
  std::fprintf(stderr,
               "medium 20 deg flexion: max pad force %.1f N (sensor %.1f N), stretch %.2f mm,"
               " trunk %.2f deg\n",
               r.extremes.force_N, r.measured_force_N, 1e3 * r.extremes.stretch_m,
               r.hold_flexion_deg);
}

TEST(ClosedLoop, TherapyMovesOnEveryBodyStayWithinTheForceLimit) {
  PlantOptions options;
  options.guarding = false;  // holding a force limit while a patient guards is the safety's job
  for (const char* body : {"soft", "firm", "volunteer1", "volunteer2"}) {
    auto plant = make_plant(body, options);
    ASSERT_TRUE(plant);
    const MoveResult flexion = flex_and_return(*plant, {20.0, 0.0, 0.0});
    const MoveResult rotation = flex_and_return(*plant, {0.0, 0.0, 15.0});
    EXPECT_LT(flexion.extremes.force_N, kDefaultForceLimit_N) << body;
    EXPECT_LT(rotation.extremes.force_N, kDefaultForceLimit_N) << body;
    std::fprintf(stderr, "%-10s max pad force: flexion 20 deg %.1f N, rotation 15 deg %.1f N\n",
                 body, flexion.extremes.force_N, rotation.extremes.force_N);
  }
}

/// Joint angles (truth) and pad forces every 10 ms through a move, at plant step h.
struct Trace {
  std::vector<JointVector> angle_deg;
  std::vector<PadForces> force_N;
};
Trace trace(const char* body, double h) {
  PlantOptions options = exact_options();
  options.step_s = h;
  auto plant = make_plant(body, options);
  TruthPd pd(*plant, 0.01);
  Trace t;
  const SegmentPhase phase(6.0);
  const JointPathTable path(pad_map(), kNeutral, {30.0, 0.0, 12.0});
  JointPathPoint point;
  for (int k = 1; k <= 800; ++k) {  // 6 s out and 2 s of hold
    const PhaseState s = phase.at(std::min(k * 0.01, 6.0));
    path.evaluate(s.p, point);
    pd.step(point.theta_deg, point.dtheta_dp_deg * (k * 0.01 < 6.0 ? s.dp_dt_per_s : 0.0));
    t.angle_deg.push_back(plant->truth().angle_deg);
    t.force_N.push_back(plant->truth().pad_force_N);
  }
  return t;
}

std::pair<double, double> deviation(const Trace& a, const Trace& b) {
  double angle = 0.0, force = 0.0;
  for (std::size_t k = 0; k < a.angle_deg.size(); ++k) {
    angle = std::max(angle, (a.angle_deg[k] - b.angle_deg[k]).cwiseAbs().maxCoeff());
    for (std::size_t p = 0; p < kPadCount; ++p)
      force = std::max(force, std::abs(a.force_N[k][p] - b.force_N[k][p]));
  }
  return {angle, force};
}

TEST(ClosedLoop, AOneMillisecondPlantStepIsAsAccurateAsAFinerOne) {
  for (const char* body : {"medium", "volunteer1"}) {
    const Trace reference = trace(body, 0.00025);
    const auto [angle_05, force_05] = deviation(trace(body, 0.0005), reference);
    const auto [angle_1, force_1] = deviation(trace(body, 0.001), reference);
    const auto [angle_2, force_2] = deviation(trace(body, 0.002), reference);
    std::fprintf(stderr,
                 "%-10s against a 0.25 ms step: 0.5 ms %.4f deg %.3f N, 1 ms %.4f deg %.3f N, "
                 "2 ms %.4f deg %.3f N\n",
                 body, angle_05, force_05, angle_1, force_1, angle_2, force_2);
    // Far below the finest ADC step (0.059 deg) and the pad sensor's (0.39 N).
    EXPECT_LT(angle_1, 0.01) << body;
    EXPECT_LT(force_1, 0.1) << body;
  }
}

TEST(ClosedLoop, ThePerturbationIsSeededAndLeavesTheNominalModelAlone) {
  PlantOptions a;
  a.seed = 21;
  auto p1 = make_plant("medium", a);
  auto p2 = make_plant("medium", a);
  PlantOptions b = a;
  b.seed = 22;
  auto p3 = make_plant("medium", b);
  auto nominal = make_plant("medium", PlantOptions::unperturbed(21));
  ASSERT_TRUE(p1 && p2 && p3 && nominal);
  const mjModel& ref = p1->nominal_model().model();  // orthosis.xml as written
  int differing = 0;
  for (int body = 1; body < ref.nbody; ++body) {
    const char* name = mj_id2name(&ref, mjOBJ_BODY, body);
    const int in_plant = mj_name2id(&p1->model(), mjOBJ_BODY, name);
    const double ratio = p1->model().body_mass[in_plant] / ref.body_mass[body];
    EXPECT_GE(ratio, 0.8 - 1e-12) << name;
    EXPECT_LE(ratio, 1.2 + 1e-12) << name;
    differing += std::abs(ratio - 1.0) > 0.01;
    EXPECT_EQ(p1->model().body_mass[in_plant], p2->model().body_mass[in_plant]) << name;
    EXPECT_EQ(nominal->model().body_mass[in_plant], ref.body_mass[body]) << name;
  }
  EXPECT_GT(differing, ref.nbody / 2);
  EXPECT_NE(p1->model().body_mass[5], p3->model().body_mass[5]);

  // Same seed, same duties: the same plant, bit for bit (noise included).
  JointVector duty = JointVector::Constant(0.05);
  for (auto* p : {p1.get(), p2.get(), p3.get()}) {
    p->actuate(duty);
    p->advance(0.5);
  }
  EXPECT_EQ(p1->truth().angle_deg, p2->truth().angle_deg);
  EXPECT_EQ(p1->sense().angle_deg, p2->sense().angle_deg);
  EXPECT_NE(p1->truth().angle_deg, p3->truth().angle_deg);
}

TEST(ClosedLoop, ImpossibleOptionsAreClearErrors) {
  PlantOptions spread;
  spread.mass_scale_spread = 1.5;
  auto a = make_simulated_orthosis(models_dir(), "medium", spread);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.diagnostics.front().message,
            "mass_scale_spread is 1.5: a spread must be in [0, 0.9)");
  PlantOptions step;
  step.step_s = 0.003;
  auto b = make_simulated_orthosis(models_dir(), "medium", step);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.diagnostics.front().message.find("must divide the sensors' sample period"),
            std::string::npos);
  PlantOptions coarse;
  coarse.step_s = 0.005;  // divides 10 ms, but the foam on its straps would not be stable
  auto c = make_simulated_orthosis(models_dir(), "soft", coarse);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.diagnostics.front().message.find("too light for its straps"), std::string::npos);
}

TEST(ClosedLoop, AdvanceKeepsTimeAndTheSensorsClockWhateverItsSlices) {
  auto whole = make_plant("soft", exact_options());
  auto sliced = make_plant("soft", exact_options());
  ASSERT_TRUE(whole && sliced);
  EXPECT_EQ(whole->sense().sequence, 1u);  // the frame of the attachment, t = 0
  whole->advance(0.1);
  for (int k = 0; k < 40; ++k)
    sliced->advance(0.0025);
  EXPECT_NEAR(whole->time_s(), 0.1, 1e-12);
  EXPECT_NEAR(sliced->time_s(), 0.1, 1e-12);
  EXPECT_EQ(whole->sense().sequence, 11u);  // a frame every 10 ms
  EXPECT_EQ(sliced->sense().sequence, 11u);
  EXPECT_NEAR(sliced->sense().t_s, 0.1, 1e-12);
  EXPECT_EQ(whole->truth().angle_deg, sliced->truth().angle_deg);
  sliced->advance(0.0004);  // less than a step: carried, not lost
  sliced->advance(0.0007);
  EXPECT_NEAR(sliced->time_s(), 0.101, 1e-12);
}

TEST(ClosedLoop, TheSensorsReportTheTruthWithinTheirResolution) {
  PlantOptions options;
  auto plant = make_plant("volunteer1", options);
  ASSERT_TRUE(plant);
  TruthPd pd(*plant, 0.01);
  const TrunkPosture target{15.0, 5.0, 5.0};
  plant_testing::follow(pd, *plant, pad_map(), kNeutral, target, 5.0);
  pd.hold(pad_map().joints_deg(target), 1.0);
  const SensorFrame frame = plant->sense();
  const PlantTruth truth = plant->truth();
  for (std::size_t j = 0; j < kJointCount; ++j)
    EXPECT_NEAR(frame.angle_deg[static_cast<Eigen::Index>(j)],
                truth.angle_deg[static_cast<Eigen::Index>(j)], 0.25)
        << kJointNames[j];  // about ±2 ADC steps of noise, quantization and filter lag
  for (std::size_t p = 0; p < kPadCount; ++p) {
    EXPECT_NEAR(frame.pad_force_N[p], plant->pads()[p].normal_N, 1.5) << pad_name(p);
    // The cell reads the spring's normal component plus the strap's preload (docs/plant.md,
    // "Strapping"); the spring's part is never more than the whole force.
    EXPECT_LE(std::abs(plant->pads()[p].normal_N - options.strap_preload_N),
              truth.pad_force_N[p] + 1e-12)
        << pad_name(p);
  }
}

}  // namespace
}  // namespace dorsa::engine

namespace dorsa::engine {
namespace {

// In rotation the straps pass most of their load as shear (docs/force.md): a normal-only cell
// under-reads what the patient feels, a three-axis cell (models/sensors.toml) reads all of it.
TEST(ClosedLoop, ThreeAxisCellsReadTheForceThePatientFeelsWhereNormalCellsUnderRead) {
  PlantOptions options;
  options.guarding = false;
  auto plant = plant_testing::make_plant("volunteer1", options);
  ASSERT_TRUE(plant);
  const SensorFrame attached = plant->sense();
  ASSERT_TRUE(attached.pad_shear_sensed) << "models/sensors.toml: three_axis";
  TruthPd pd(*plant, 0.01);
  const TrunkPosture target{0.0, 0.0, 16.0};
  plant_testing::follow(pd, *plant, pad_map(), kNeutral, target, 5.0);
  pd.hold(pad_map().joints_deg(target), 1.0);
  const SensorFrame frame = plant->sense();
  const PlantTruth truth = plant->truth();
  double worst_under_read_N = 0.0;
  for (std::size_t p = 0; p < kPadCount; ++p) {
    const double normal = frame.pad_force_N[p] - attached.pad_force_N[p];
    const double felt = std::hypot(normal, frame.pad_shear_x_N[p] - attached.pad_shear_x_N[p],
                                   frame.pad_shear_y_N[p] - attached.pad_shear_y_N[p]);
    EXPECT_NEAR(felt, truth.pad_force_N[p], 1.5) << pad_name(p);
    worst_under_read_N = std::max(worst_under_read_N, truth.pad_force_N[p] - std::abs(normal));
    std::fprintf(stderr,
                 "rotation 16 deg, %-14s true %5.1f N, three-axis %5.1f N, normal %5.1f N\n",
                 std::string(pad_name(p)).c_str(), truth.pad_force_N[p], felt, std::abs(normal));
  }
  EXPECT_GT(worst_under_read_N, 2.0) << "the case the three-axis cells are for";
}

}  // namespace
}  // namespace dorsa::engine
