// Closed loops on the simulated orthosis (engine::Simulation with the files of models/): short
// therapies on every body with the default controller, asserting the tracking target
// (≤ 0.5° max settled error on every joint), pad forces inside the default limit and no
// saturation storm; the other controller variants on one case; a guarding volunteer, where only
// safety is asserted. The figures are printed so that a run shows what the gains achieve.
//
// Settled (tests/loop/recording_sink.hpp): from 5 s on, ticks in mode `run`, |measured −
// reference| of every joint — the measured angle is what the potentiometer chain delivers, so
// its 10-bit steps (0.29°) are in the figure.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

#include "engine/control/controller_settings.hpp"
#include "engine/loop/simulation.hpp"
#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "engine/safety/safety_settings.hpp"
#include "tests/loop/loop_test_support.hpp"
#include "tests/loop/trace_sink.hpp"

namespace dorsa::engine::testing {
namespace {

/// The therapies, 20–25 s each: every axis, both directions, and a combined movement held.
struct Movement {
  std::string_view name;
  std::string_view script;
};
constexpr Movement kFlexion{"flexion",
                            "therapy \"flexion and return\"\n"
                            "flexion 20 deg in 8 s\n"
                            "hold 2 s\n"
                            "neutral in 8 s\n"
                            "hold 2 s\n"};
constexpr Movement kRotation{"rotation",
                             "therapy \"rotation to 18 deg each side\"\n"
                             "rotation left 18 deg in 6 s\n"
                             "hold 1 s\n"
                             "rotation right 18 deg in 12 s\n"
                             "hold 1 s\n"
                             "neutral in 6 s\n"};
constexpr Movement kSideFlexion{"side_flexion",
                                "therapy \"side flexion\"\n"
                                "side flexion left 15 deg in 6 s\n"
                                "hold 2 s\n"
                                "side flexion right 15 deg in 10 s\n"
                                "neutral in 6 s\n"};
constexpr Movement kCombined{"combined",
                             "therapy \"combined with a hold\"\n"
                             "combined in 10 s {\n"
                             "  flexion 25 deg\n"
                             "  rotation left 10 deg\n"
                             "}\n"
                             "hold 5 s\n"
                             "neutral in 10 s\n"};

double worst_rms(const RecordingSink& sink) {
  double worst = 0.0;
  for (std::size_t j = 0; j < kJointCount; ++j)
    worst = std::max(worst, sink.rms_error_deg(j));
  return worst;
}

struct Figures {
  LoopResult result;
  std::unique_ptr<TraceSink> trace;     ///< every tick and event
  const RecordingSink* sink = nullptr;  ///< the settled figures
  double wall_s = 0.0;
  std::size_t guarding_episodes = 0;
};

Figures run(std::string_view body, const Movement& movement, std::string_view controller_name,
            const PlantOptions& options, std::optional<SafetySettings> safety = std::nullopt) {
  const Plan plan = plan_of(movement.script, pad_map());
  SimulationSpec spec;
  spec.models_dir = models_dir();
  spec.body = std::string(body);
  spec.controller = std::string(controller_name);
  spec.plant = options;
  spec.safety = std::move(safety);
  auto simulation = require(Simulation::prepare(plan, pad_map(), spec), "simulation");
  Figures f;
  f.trace = std::make_unique<TraceSink>();
  f.sink = &f.trace->figures();
  OperatorCommands commands;
  const auto start = std::chrono::steady_clock::now();
  LoopSettings settings;
  settings.attach_check = body != "none";  // the free orthosis's pads touch nothing
  f.result = simulation->run(*f.trace, commands, settings);
  f.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  f.guarding_episodes = simulation->plant().guarding_episodes().size();
  std::fprintf(
      stderr,
      "%-10s %-12s %-17s %-11s max settled error %.3f deg (%s; true %.3f), rms worst %.3f, "
      "pad %.1f N, saturated %llu/%llu ticks, %.0fx real time\n",
      std::string(body).c_str(), std::string(movement.name).c_str(),
      std::string(controller_name).c_str(), std::string(outcome_name(f.result.outcome)).c_str(),
      f.sink->max_error_deg(), std::string(kJointNames[f.sink->worst_joint()]).c_str(),
      f.sink->max_true_error_deg(), worst_rms(*f.sink), f.sink->max_pad_force_N(),
      static_cast<unsigned long long>(f.result.saturated_ticks),
      static_cast<unsigned long long>(f.result.ticks), f.result.duration_s / f.wall_s);
  // What went on, when it did not simply complete.
  if (f.result.outcome != LoopOutcome::completed || f.sink->has_event(LoopEventKind::force_hold))
    for (const RecordingSink::Event& e : f.sink->events())
      if (e.kind != LoopEventKind::segment)
        std::fprintf(stderr, "  %7.2f s %s: %s\n", e.t_s, std::string(event_name(e.kind)).c_str(),
                     e.message.c_str());
  return f;
}

PlantOptions steady_resistance(std::uint64_t seed = 1) {
  PlantOptions options;  // perturbed masses, friction and motors; noisy sensors
  options.seed = seed;
  options.guarding = false;
  return options;
}

// ---- the default controller on every body ----------------------------------------------------

struct TrackingCase {
  std::string_view body;
  Movement movement;
  /// Bound on the max settled |δ_a|, deg: the target 0.5° where the gains meet it, else
  /// just above what they achieve (the measured figure and the target in a comment).
  double max_error_deg;
  std::uint64_t seed = 1;  ///< the plant's perturbation and noise
};

void PrintTo(const TrackingCase& c, std::ostream* out) {
  *out << c.body << ' ' << c.movement.name << " seed " << c.seed << ", bound " << c.max_error_deg
       << " deg";
}

class Tracking : public ::testing::TestWithParam<TrackingCase> {};

TEST_P(Tracking, TheDefaultControllerTracksWithinItsBoundAndTheForceLimit) {
  const TrackingCase& c = GetParam();
  const Figures f = run(c.body, c.movement, kDefaultController, steady_resistance(c.seed));
  EXPECT_EQ(f.result.outcome, LoopOutcome::completed)
      << describe(f.result.safety) << " at " << f.result.duration_s << " s";
  EXPECT_GT(f.sink->settled_ticks(), 1000u);
  EXPECT_LE(f.sink->max_error_deg(), c.max_error_deg);
  EXPECT_LT(f.sink->max_pad_force_N(), kDefaultForceLimit_N);
  EXPECT_FALSE(f.sink->has_event(LoopEventKind::force_hold));
  // No saturation storm: the supply may limit a motor now and then, not for long.
  EXPECT_LE(f.result.saturated_ticks, f.result.ticks / 100);
}

std::string case_name(const ::testing::TestParamInfo<TrackingCase>& info) {
  return std::string(info.param.body) + "_" + std::string(info.param.movement.name) +
         (info.param.seed == 1 ? "" : "_seed" + std::to_string(info.param.seed));
}

constexpr double kTarget_deg = 0.5;  // issue 3: ≤ 0.5° max settled error, every joint, every body

INSTANTIATE_TEST_SUITE_P(
    EveryBody, Tracking,
    ::testing::Values(
        // Every case meets the target with models/controllers/twisting.toml as of this commit
        // (perturbed plant, noisy sensors, guarding off). Measured, seed 1 unless said: the worst
        // joint is a shoulder arm's (theta12/22: its potentiometer's ADC step is 0.146 deg, and
        // 0.22-0.30 deg is one to two of them on top of 0.12-0.26 deg of true error).
        TrackingCase{"none", kFlexion, kTarget_deg},            // 0.261
        TrackingCase{"none", kRotation, kTarget_deg},           // 0.234
        TrackingCase{"none", kSideFlexion, kTarget_deg},        // 0.225
        TrackingCase{"none", kCombined, kTarget_deg},           // 0.291
        TrackingCase{"soft", kFlexion, kTarget_deg},            // 0.216
        TrackingCase{"soft", kRotation, kTarget_deg},           // 0.242
        TrackingCase{"soft", kSideFlexion, kTarget_deg},        // 0.225
        TrackingCase{"soft", kCombined, kTarget_deg},           // 0.235
        TrackingCase{"medium", kFlexion, kTarget_deg},          // 0.261
        TrackingCase{"medium", kRotation, kTarget_deg},         // 0.242
        TrackingCase{"medium", kSideFlexion, kTarget_deg},      // 0.225
        TrackingCase{"medium", kCombined, kTarget_deg},         // 0.235
        TrackingCase{"firm", kFlexion, kTarget_deg},            // 0.261
        TrackingCase{"firm", kRotation, kTarget_deg},           // 0.264, pads 42 N
        TrackingCase{"firm", kSideFlexion, kTarget_deg},        // 0.361
        TrackingCase{"firm", kCombined, kTarget_deg},           // 0.291, pads 43 N
        TrackingCase{"volunteer1", kFlexion, kTarget_deg},      // 0.273
        TrackingCase{"volunteer1", kRotation, kTarget_deg},     // 0.242
        TrackingCase{"volunteer1", kSideFlexion, kTarget_deg},  // 0.215
        TrackingCase{"volunteer1", kCombined, kTarget_deg},     // 0.297
        TrackingCase{"volunteer2", kFlexion, kTarget_deg},      // 0.261
        TrackingCase{"volunteer2", kRotation, kTarget_deg},     // 0.242
        TrackingCase{"volunteer2", kSideFlexion, kTarget_deg},  // 0.225
        TrackingCase{"volunteer2", kCombined, kTarget_deg},     // 0.257
        // The volunteers' flexions, where a stiff column once rang their trunks up on the straps,
        // on other perturbed plants as well.
        TrackingCase{"volunteer1", kFlexion, kTarget_deg, 2},
        TrackingCase{"volunteer1", kCombined, kTarget_deg, 3},
        TrackingCase{"volunteer2", kCombined, kTarget_deg, 2}),
    case_name);

// ---- the other controller variants ------------------------------------------------------------

/// The shipped thresholds without the joint and trunk speed rules: for studies of the published scheme,
/// whose limit cycle the rule stops within a second (the test below), not for therapies.
SafetySettings without_speed_rules() {
  SafetySettings s = shipped_safety_settings();
  s.joint_speed_margin_deg_s = 1e3;
  s.trunk_speed_factor = 1e3;
  return s;
}

bool published_scheme(std::string_view controller) {
  return controller.starts_with("twisting-paper");
}

// The published gains at T = 0.01 s put the joints the plan holds still into a limit cycle
// (alpha4: ±1.7 deg true, up to 97 deg/s, on the medium dummy): the supervisor's joint speed rule
// must end such a therapy in a protective stop, long before anything else would.
TEST(Controllers, TheSupervisorStopsThePublishedSchemesLimitCycle) {
  const Figures f = run("medium", kFlexion, "twisting-paper", steady_resistance());
  EXPECT_EQ(f.result.outcome, LoopOutcome::safety_stop) << describe(f.result.safety);
  EXPECT_EQ(f.result.safety.reason, SafetyReason::joint_speed) << describe(f.result.safety);
  EXPECT_LT(f.result.stop_decided_s, 1.0);
  EXPECT_EQ(f.trace->figures().last().mode, LoopMode::stopped);
}

TEST(Controllers, EveryVariantRunsTheMediumDummysFlexionAndTwistingBeatsPd) {
  std::map<std::string, const Figures> runs;
  for (const std::string& name : controller_names(models_dir())) {
    const Figures& f =
        runs.emplace(name, run("medium", kFlexion, name, steady_resistance(),
                               published_scheme(name) ? std::optional(without_speed_rules())
                                                      : std::nullopt))
            .first->second;
    EXPECT_EQ(f.result.outcome, LoopOutcome::completed)
        << name << ": " << describe(f.result.safety);
    EXPECT_LT(f.sink->max_pad_force_N(), kDefaultForceLimit_N) << name;
  }
  for (const char* name : {"twisting", "twisting-implicit", "twisting-paper",
                           "twisting-paper-implicit", "pd", "linear"})
    ASSERT_EQ(runs.count(name), 1u) << name << " missing from models/controllers/";
  // Fig. 11: twisting clearly better than PD, in the worst error and in every joint's RMS.
  const RecordingSink& twisting = *runs.at("twisting").sink;
  const RecordingSink& pd = *runs.at("pd").sink;
  EXPECT_LT(twisting.max_error_deg(), 0.75 * pd.max_error_deg());
  EXPECT_LT(worst_rms(twisting), 0.5 * worst_rms(pd));
}

// ---- implicit against explicit discretization (the target 2) ------------------------

constexpr Movement kRotationHeld{"rotation_held",
                                 "therapy \"rotation, held on each side\"\n"
                                 "rotation left 18 deg in 6 s\n"
                                 "hold 4 s\n"
                                 "rotation right 18 deg in 12 s\n"
                                 "hold 4 s\n"
                                 "neutral in 6 s\n"};

/// The largest peak-to-peak of a joint's true error (true angle − reference) inside the holds,
/// each hold from its second second on (as sessions/metrics' hold chattering): what the control
/// law does, not what the ADC shows.
double hold_chattering_true_deg(const TraceSink& trace) {
  double worst = 0.0;
  const std::vector<TickTelemetry>& ticks = trace.ticks();
  for (std::size_t i = 0; i < ticks.size();) {
    if (!ticks[i].hold || !ticks[i].has_truth) {
      ++i;
      continue;
    }
    const std::int32_t segment = ticks[i].segment;
    const double start_s = ticks[i].t_s;
    JointVector low = JointVector::Constant(1e9), high = JointVector::Constant(-1e9);
    for (; i < ticks.size() && ticks[i].hold && ticks[i].segment == segment; ++i) {
      if (ticks[i].t_s < start_s + 1.0) continue;
      const JointVector e = ticks[i].truth.angle_deg - ticks[i].reference_deg;
      low = low.cwiseMin(e);
      high = high.cwiseMax(e);
    }
    if ((high - low).minCoeff() >= 0.0) worst = std::max(worst, (high - low).maxCoeff());
  }
  return worst;
}

// The paper's claim: the implicit twisting and differentiator remove the explicit forms' numerical
// chattering. It shows on the published scheme, whose switching term moves the joints: with the
// same gains the implicit forms at most halve the holds' dither. (On the default, with switching
// gains 33 times smaller, both dither at the ADC's and the PI action's floor: docs/results.md.)
TEST(Controllers, TheImplicitFormsHalveThePublishedSchemesHoldChattering) {
  const Figures explicit_run = run("medium", kRotationHeld, "twisting-paper", steady_resistance(),
                                   without_speed_rules());
  const Figures implicit_run = run("medium", kRotationHeld, "twisting-paper-implicit",
                                   steady_resistance(), without_speed_rules());
  ASSERT_EQ(explicit_run.result.outcome, LoopOutcome::completed);
  ASSERT_EQ(implicit_run.result.outcome, LoopOutcome::completed);
  const double explicit_deg = hold_chattering_true_deg(*explicit_run.trace);
  const double implicit_deg = hold_chattering_true_deg(*implicit_run.trace);
  std::fprintf(stderr, "hold chattering (true p-p): explicit %.3f deg, implicit %.3f deg, %.2f\n",
               explicit_deg, implicit_deg, implicit_deg / explicit_deg);
  EXPECT_GT(explicit_deg, 1.0);  // the published explicit scheme dithers by degrees
  EXPECT_LE(implicit_deg, 0.5 * explicit_deg);
}

// ---- what carries the command, and a start off the reference (issue 9) ------------------------

/// Each term's Σ_j |duty| over the settled ticks, as the loop reports it (kControlTerms order),
/// over the sum of all of them.
PerControlTerm term_shares(const TraceSink& trace, double settle_s = 5.0) {
  PerControlTerm sums{};
  for (const TickTelemetry& t : trace.ticks())
    if (t.t_s >= settle_s && t.mode == LoopMode::run)
      for (std::size_t k = 0; k < kControlTermCount; ++k)
        sums[k] += std::abs(t.term_duty[k]);
  double total = 0.0;
  for (const double v : sums)
    total += v;
  for (double& v : sums)
    v = total > 0.0 ? v / total : 0.0;
  return sums;
}

constexpr std::size_t kSliding = static_cast<std::size_t>(ControlTerm::sliding);
constexpr std::size_t kObserver = static_cast<std::size_t>(ControlTerm::observer);
constexpr std::size_t kIntegral = static_cast<std::size_t>(ControlTerm::integral);

// The term shares come from the laws themselves: on the default the twisting terms are a top
// layer over PI and the model (no observer); with the disturbance observer in place of the
// integral the sliding mode carries several times more of the command and the observer a part.
TEST(Controllers, TheTermSharesSayWhichPartOfTheLawDoesTheWork) {
  const Figures twisting = run("medium", kFlexion, "twisting", steady_resistance());
  const Figures dob = run("medium", kFlexion, "twisting-dob", steady_resistance());
  ASSERT_EQ(twisting.result.outcome, LoopOutcome::completed);
  ASSERT_EQ(dob.result.outcome, LoopOutcome::completed);
  const PerControlTerm tw = term_shares(*twisting.trace);
  const PerControlTerm ob = term_shares(*dob.trace);
  for (const ControlTermInfo& t : kControlTerms)
    std::fprintf(stderr, "share %-8s twisting %5.1f %%, twisting-dob %5.1f %%\n",
                 std::string(t.name).c_str(), 100.0 * tw[static_cast<std::size_t>(t.value)],
                 100.0 * ob[static_cast<std::size_t>(t.value)]);
  EXPECT_EQ(tw[kObserver], 0.0);  // no observer in the default
  EXPECT_GT(tw[kIntegral], 0.05);
  EXPECT_EQ(ob[kIntegral], 0.0);  // twisting-dob has no integral
  EXPECT_GT(ob[kObserver], 0.01);
  EXPECT_GT(ob[kSliding], 2.0 * tw[kSliding]);
  double sum = 0.0;
  for (const double v : ob)
    sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-9);
}

// `--initial-error`: every joint starts DEG off its reference, signs alternating in kJointNames
// order, at rest, the sensors settled on the displaced joints; the controllers bring it back.
// On the body `none` (no straps to stretch: docs/control.md, "Convergence from an initial
// error") the default reaches the 0.25° band, measured, within a few seconds.
TEST(Controllers, ADisplacedStartConvergesToTheReference) {
  const Plan plan = plan_of(kFlexion.script, pad_map());
  SimulationSpec spec;
  spec.models_dir = models_dir();
  spec.body = "none";
  spec.plant = steady_resistance();
  spec.initial_error_deg = 3.0;
  // A study of the controller: from 3° off it overshoots by about 1.3° within 0.2 s (21.5 deg/s
  // on theta21, the trunk's flexion at 20.5 deg/s), which the speed rules stop as a runaway.
  spec.safety = without_speed_rules();
  auto simulation = require(Simulation::prepare(plan, pad_map(), spec), "simulation");
  TraceSink trace;
  OperatorCommands commands;
  LoopSettings settings;
  settings.attach_check = false;  // the free orthosis's pads touch nothing
  const LoopResult result = simulation->run(trace, commands, settings);
  ASSERT_EQ(result.outcome, LoopOutcome::completed) << describe(result.safety);
  ASSERT_FALSE(trace.ticks().empty());
  const TickTelemetry& first = trace.ticks().front();
  ASSERT_TRUE(first.has_truth);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const double sign = j % 2 == 0 ? 1.0 : -1.0;
    EXPECT_NEAR(first.truth.angle_deg[j] - first.reference_deg[j], sign * 3.0, 0.05)
        << kJointNames[j];
    EXPECT_NEAR(first.measured_deg[j] - first.reference_deg[j], sign * 3.0, 0.2)
        << kJointNames[j];  // the sensors start settled on the displaced joint
  }
  // The first tick from which every joint's measured error stays within 0.25° for 1 s.
  double band_s = -1.0;
  std::size_t inside = 0;
  for (const TickTelemetry& t : trace.ticks()) {
    const double worst = (t.measured_deg - t.reference_deg).cwiseAbs().maxCoeff();
    inside = worst <= 0.25 ? inside + 1 : 0;
    if (inside == 100) {
      band_s = t.t_s - 0.99;
      break;
    }
  }
  std::fprintf(stderr, "displaced start 3 deg, body none: in the 0.25 deg band from %.2f s\n",
               band_s);
  EXPECT_GE(band_s, 0.1);  // it did start outside
  EXPECT_LE(band_s, 4.0);
}

// ---- a guarding volunteer: safety only ----------------------------------------------------------

/// 42 s of rotation to each side: long enough for a guarding episode (one every 45 s on average).
constexpr Movement kLongRotation{"long_rotation",
                                 "therapy \"rotation, three sweeps\"\n"
                                 "rotation left 18 deg in 6 s\n"
                                 "hold 2 s\n"
                                 "rotation right 18 deg in 12 s\n"
                                 "hold 2 s\n"
                                 "rotation left 18 deg in 12 s\n"
                                 "hold 2 s\n"
                                 "neutral in 6 s\n"};

struct GuardingCase {
  std::string_view body;
  std::uint64_t seed;  ///< chosen so that an episode starts during the therapy
};

void PrintTo(const GuardingCase& c, std::ostream* out) {
  *out << c.body << ", seed " << c.seed;
}

class Guarding : public ::testing::TestWithParam<GuardingCase> {};

/// Holding a force limit while a patient guards is a later issue's; here the supervisor must see
/// to it that guarding cannot hurt: no pad beyond the stop threshold while the drive is on, a hold
/// in the very tick a pad passes its limit, the drive cut after any stop, no fault. The therapy
/// completes or ends in a safety stop (docs: a guarding patient may stop a therapy).
TEST_P(Guarding, TheSupervisorHandlesAGuardingVolunteer) {
  const GuardingCase& c = GetParam();
  PlantOptions options;
  options.seed = c.seed;
  options.guarding = true;
  const Figures f = run(c.body, kLongRotation, kDefaultController, options);
  ASSERT_GE(f.guarding_episodes, 1u) << "the seed gives no guarding during the therapy";
  EXPECT_TRUE(f.result.outcome == LoopOutcome::completed ||
              f.result.outcome == LoopOutcome::safety_stop)
      << outcome_name(f.result.outcome) << ": " << describe(f.result.safety);

  const SafetySettings safety = shipped_safety_settings();
  const double limit_N = kDefaultForceLimit_N;  // the script sets none
  // The supervisor judges the interaction force: the reading less the attach check's tare (the
  // straps' preload, docs/safety.md), which is the first tick's reading.
  ASSERT_FALSE(f.trace->ticks().empty());
  const PadForces tare_N = f.trace->ticks().front().pad_force_N;
  for (const TickTelemetry& tick : f.trace->ticks()) {
    if (tick.mode == LoopMode::stopped) {
      ASSERT_EQ(tick.duty.cwiseAbs().maxCoeff(), 0.0) << "t = " << tick.t_s;
      continue;
    }
    double worst_N = 0.0;
    for (std::size_t p = 0; p < kPadCount; ++p)
      worst_N = std::max(worst_N, std::abs(tick.pad_force_N[p] - tare_N[p]));
    ASSERT_LE(worst_N, safety.force_stop_fraction * limit_N) << "t = " << tick.t_s;
    if (worst_N > safety.force_hold_fraction * limit_N) {
      ASSERT_EQ(tick.mode, LoopMode::paused) << "t = " << tick.t_s << ": " << worst_N << " N";
    }
  }
  EXPECT_EQ(f.trace->figures().last().mode, LoopMode::stopped);
}

INSTANTIATE_TEST_SUITE_P(Volunteers, Guarding,
                         ::testing::Values(GuardingCase{"volunteer1", 2},
                                           GuardingCase{"volunteer2", 1}),
                         [](const ::testing::TestParamInfo<GuardingCase>& info) {
                           return std::string(info.param.body) + "_seed" +
                                  std::to_string(info.param.seed);
                         });

}  // namespace
}  // namespace dorsa::engine::testing
