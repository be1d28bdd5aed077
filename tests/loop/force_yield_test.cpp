// The hybrid force part through the real MuJoCo plant (engine::Simulation with the files of
// models/): on the firm dummy, a load that the supervisor's hold alone cannot relieve is yielded
// to and the therapy completes with every tared pad force within 10 % of its limit; a yield that
// cannot give way abandons the movement, returns to neutral smoothly and the plan goes on; with
// forces well inside the limits the yield changes nothing.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

#include "engine/force/force_settings.hpp"
#include "engine/loop/simulation.hpp"
#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "tests/loop/loop_test_support.hpp"
#include "tests/loop/trace_sink.hpp"

namespace dorsa::engine::testing {
namespace {

ForceSettings shipped_force_settings() {
  return require(load_force_settings(models_dir() / std::string(kForceSettingsFile)),
                 "models/force.toml");
}

struct YieldRun {
  LoopResult result;
  std::unique_ptr<TraceSink> trace;
  Plan plan;
  /// The largest |reading − tare| / F⁺ over every powered tick (tare: the first tick's reading,
  /// which the attach check takes).
  double worst_share = 0.0;
  double worst_share_t_s = 0.0;
};

/// What a test does to the run beside the plan: the operator's commands at set times.
using Operator = std::function<void(TraceSink&, OperatorCommands&)>;

YieldRun run(std::string_view body, std::string_view script, const ForceSettings& force,
             bool guarding = false, std::uint64_t seed = 1, const Operator& at = {},
             const LoopSettings& settings = LoopSettings{}) {
  YieldRun r;
  r.plan = plan_of(script, pad_map());
  SimulationSpec spec;
  spec.models_dir = models_dir();
  spec.body = std::string(body);
  spec.plant.seed = seed;
  spec.plant.guarding = guarding;
  spec.force = force;
  auto simulation = require(Simulation::prepare(r.plan, pad_map(), spec), "simulation");
  r.trace = std::make_unique<TraceSink>();
  OperatorCommands commands;
  if (at) at(*r.trace, commands);
  r.result = simulation->run(*r.trace, commands, settings);
  const PadForces tare = r.trace->ticks().front().pad_force_N;
  for (const TickTelemetry& tick : r.trace->ticks()) {
    if (tick.mode == LoopMode::stopped) continue;
    const std::size_t s = tick.segment >= 0         ? static_cast<std::size_t>(tick.segment)
                          : tick.plan_time_s <= 0.0 ? 0
                                                    : r.plan.segments.size() - 1;
    for (std::size_t p = 0; p < kPadCount; ++p) {
      const double share =
          std::abs(tick.pad_force_N[p] - tare[p]) / r.plan.segments[s].force_limit_N[p];
      if (share > r.worst_share) r.worst_share = share, r.worst_share_t_s = tick.t_s;
    }
  }
  std::fprintf(stderr,
               "%-10s yield %-3s %-11s after %.1f s: worst pad %.3f x its limit at %.2f s, %u "
               "yield episodes (up to %.1f deg), %u abandoned, max settled error %.3f deg\n",
               std::string(body).c_str(), force.yield ? "on" : "off",
               std::string(outcome_name(r.result.outcome)).c_str(), r.result.duration_s,
               r.worst_share, r.worst_share_t_s, r.result.yield_episodes, r.result.max_yield_deg,
               r.result.abandoned, r.trace->figures().max_error_deg());
  for (const RecordingSink::Event& e : r.trace->figures().events())
    if (e.kind != LoopEventKind::segment && e.kind != LoopEventKind::attach)
      std::fprintf(stderr, "  %7.2f s %s: %s\n", e.t_s, std::string(event_name(e.kind)).c_str(),
                   e.message.c_str());
  return r;
}

/// One repetition of examples/combined-movements.dorsa's first block, the load that ended it in
/// a force-hold safety stop on the firm dummy before the yield (43.0 N against 40 N).
constexpr std::string_view kFirmLoad =
    "therapy \"combined flexion, firm load\"\n"
    "speed limit 8 deg/s\n"
    "combined in 15 s {\n"
    "  flexion 30 deg\n"
    "  rotation left 10 deg\n"
    "} force limit 40 N\n"
    "hold 3 s force limit 40 N\n"
    "neutral in 15 s force limit 40 N\n";

TEST(ForceYield, OnTheFirmDummyTheReferenceYieldsAndTheTherapyCompletesWithinTheLimit) {
  const YieldRun yielding = run("firm", kFirmLoad, shipped_force_settings());
  EXPECT_EQ(yielding.result.outcome, LoopOutcome::completed);
  EXPECT_GE(yielding.result.yield_episodes, 1u) << "the load never reached the yield threshold";
  EXPECT_GT(yielding.result.max_yield_deg, 0.5);
  EXPECT_LE(yielding.worst_share, 1.10) << "at " << yielding.worst_share_t_s << " s";
  EXPECT_EQ(yielding.result.abandoned, 0u);
  // The yield released: the episode ended and the plan ran to its end at full rate.
  EXPECT_TRUE(yielding.trace->figures().has_event(LoopEventKind::force_yield_end));
  EXPECT_GE(yielding.result.plan_time_s, yielding.plan.duration_s() - 1e-6);

  // The same load without the yield: the pads pass the yield's band (the test would see it).
  ForceSettings off = shipped_force_settings();
  off.yield = false;
  const YieldRun holding = run("firm", kFirmLoad, off);
  EXPECT_GT(holding.worst_share, yielding.worst_share);
  EXPECT_EQ(holding.result.yield_episodes, 0u);
}

/// A flexion the firm dummy resists beyond a 20 N limit, with a yield allowed only 2° of give:
/// yielding cannot help, so the movement is abandoned, the orthosis goes back to neutral and the
/// plan goes on with the next movement that starts there.
constexpr std::string_view kTooFar =
    "therapy \"flexion too far for the limit\"\n"
    "force limit 20 N\n"
    "flexion 35 deg in 12 s\n"
    "hold 2 s\n"
    "neutral in 12 s\n"
    "side flexion left 5 deg in 5 s\n"
    "neutral in 5 s\n";

TEST(ForceYield, HeldAtTheLimitTheMovementIsAbandonedBackToNeutralAndThePlanGoesOn) {
  ForceSettings force = shipped_force_settings();
  force.max_yield_deg = 2.0;
  force.abandon_after_s = 2.0;
  const YieldRun r = run("firm", kTooFar, force);
  EXPECT_EQ(r.result.outcome, LoopOutcome::completed);
  ASSERT_EQ(r.result.abandoned, 1u);
  const auto& events = r.trace->figures().events();
  const auto abandoned = std::find_if(events.begin(), events.end(), [](const auto& e) {
    return e.kind == LoopEventKind::movement_abandoned;
  });
  const auto back = std::find_if(events.begin(), events.end(), [](const auto& e) {
    return e.kind == LoopEventKind::returned_to_neutral;
  });
  ASSERT_NE(abandoned, events.end());
  ASSERT_NE(back, events.end());
  EXPECT_NE(abandoned->message.find("segment 1 (line 3, repetition 1 of 1) not completed"),
            std::string::npos)
      << abandoned->message;
  EXPECT_NE(back->message.find("goes on with segment 4"), std::string::npos) << back->message;

  // The return: from the abandon to neutral, no reference jump (every tick's step within what
  // the reference's own speed allows), and the plan's next movement starts from neutral.
  const auto& ticks = r.trace->ticks();
  double worst_step_ratio = 0.0;
  double return_s = 0.0;
  bool seen_return = false;
  for (std::size_t k = 1; k < ticks.size(); ++k) {
    const TickTelemetry& a = ticks[k - 1];
    const TickTelemetry& b = ticks[k];
    if (a.mode == LoopMode::stopped || b.mode == LoopMode::stopped) continue;
    if (b.mode == LoopMode::returning) return_s += 0.01, seen_return = true;
    const double step = (b.reference_deg - a.reference_deg).cwiseAbs().maxCoeff();
    const double allowed = 0.01 * std::max(a.reference_velocity_deg_s.cwiseAbs().maxCoeff(),
                                           b.reference_velocity_deg_s.cwiseAbs().maxCoeff());
    worst_step_ratio = std::max(worst_step_ratio, step / std::max(allowed, 1e-3));
  }
  std::fprintf(stderr, "return to neutral %.2f s, worst reference step %.2f x its speed's\n",
               return_s, worst_step_ratio);
  EXPECT_TRUE(seen_return);
  EXPECT_LT(worst_step_ratio, 1.25);  // 1.05 measured; a jump is many times its speed
  EXPECT_GT(return_s, force.min_return_s - 0.02);
  EXPECT_LE(r.worst_share, 1.10) << "at " << r.worst_share_t_s << " s";
}

TEST(ForceYield, WithForcesWellInsideTheLimitTrackingIsUnchanged) {
  constexpr std::string_view kFlexion =
      "therapy \"flexion and return\"\n"
      "flexion 20 deg in 8 s\n"
      "hold 2 s\n"
      "neutral in 8 s\n"
      "hold 2 s\n";
  const YieldRun with = run("medium", kFlexion, shipped_force_settings());
  ForceSettings off = shipped_force_settings();
  off.yield = false;
  const YieldRun without = run("medium", kFlexion, off);
  ASSERT_EQ(with.result.outcome, LoopOutcome::completed);
  EXPECT_LT(with.worst_share, shipped_force_settings().yield_fraction)
      << "the forces are not well inside the limit: the test no longer tests this";
  EXPECT_EQ(with.result.yield_episodes, 0u);
  EXPECT_NEAR(with.trace->figures().max_error_deg(), without.trace->figures().max_error_deg(),
              0.05);
}

}  // namespace
}  // namespace dorsa::engine::testing

namespace dorsa::engine::testing {
namespace {

/// A stop during a return to neutral, then the operator's restart: the abandoned movement stays
/// abandoned. The restart ramps from the measured posture onto the return's path, the return
/// goes on to neutral, and the plan goes on with the next movement from neutral — the reference
/// never heads back toward the flexion the patient resisted.
TEST(ForceYield, ARestartDuringAReturnToNeutralResumesTheReturnNotThePlan) {
  ForceSettings force = shipped_force_settings();
  force.max_yield_deg = 2.0;
  force.abandon_after_s = 2.0;
  const YieldRun free = run("firm", kTooFar, force);
  const auto abandons = free.trace->events(LoopEventKind::movement_abandoned);
  const auto backs = free.trace->events(LoopEventKind::returned_to_neutral);
  ASSERT_EQ(abandons.size(), 1u);
  ASSERT_EQ(backs.size(), 1u);
  const double abandon_s = abandons[0].t_s;
  const double stop_s = abandon_s + 0.4 * (backs[0].t_s - abandon_s);
  constexpr double kRestartAfter_s = 2.0;

  LoopSettings settings;
  settings.await_restart_s = 5.0;
  const YieldRun r = run(
      "firm", kTooFar, force, false, 1,
      [&](TraceSink& sink, OperatorCommands& commands) {
        sink.at(stop_s, [&commands] { commands.stop(); });
        sink.at(stop_s + kRestartAfter_s, [&commands] { commands.resume(); });
      },
      settings);
  EXPECT_EQ(r.result.outcome, LoopOutcome::completed);
  EXPECT_EQ(r.result.restarts, 1u);
  EXPECT_EQ(r.result.abandoned, 1u);
  const auto restarts = r.trace->events(LoopEventKind::restart);
  ASSERT_EQ(restarts.size(), 1u);
  EXPECT_NE(restarts[0].message.find("then on back to neutral"), std::string::npos)
      << restarts[0].message;
  const auto back = r.trace->events(LoopEventKind::returned_to_neutral);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_NE(back[0].message.find("goes on with segment 4"), std::string::npos) << back[0].message;
  EXPECT_GT(back[0].t_s, stop_s + kRestartAfter_s);

  const auto& ticks = r.trace->ticks();
  const std::size_t restart = r.trace->tick_at(restarts[0].t_s);
  ASSERT_LT(restart, ticks.size());
  // From where the orthosis is (the restart's own rule) ...
  EXPECT_EQ(ticks[restart].mode, LoopMode::restarting);
  EXPECT_EQ((ticks[restart].reference_deg - ticks[restart].measured_deg).cwiseAbs().maxCoeff(),
            0.0);
  // ... then back on the return, never on the abandoned flexion: from the stop on, the column's
  // reference flexion only falls until the plan's next segment (a side flexion) starts.
  const auto column_flexion = [](const TickTelemetry& k) {
    return k.reference_deg[static_cast<Eigen::Index>(kJointCount - 5)];  // alpha1, sagittal
  };
  const std::size_t stop = r.trace->tick_at(stop_s);
  const std::size_t next = r.trace->tick_at(back[0].t_s);
  double highest_after_restart = -1e9;
  bool returned_after_restart = false;
  for (std::size_t k = restart; k < next; ++k) {
    highest_after_restart = std::max(highest_after_restart, column_flexion(ticks[k]));
    returned_after_restart = returned_after_restart || ticks[k].mode == LoopMode::returning;
    EXPECT_NE(ticks[k].mode, LoopMode::run) << "on the plan at " << ticks[k].t_s << " s";
  }
  EXPECT_TRUE(returned_after_restart);
  EXPECT_LE(highest_after_restart, column_flexion(ticks[stop]) + 0.05);
  EXPECT_LT(std::abs(column_flexion(ticks[next])), 0.05);  // at neutral

  // No reference jump across the stop, the restart and the return (powered ticks).
  double worst_step_ratio = 0.0;
  for (std::size_t k = stop; k + 1 < ticks.size(); ++k) {
    const TickTelemetry& a = ticks[k];
    const TickTelemetry& b = ticks[k + 1];
    if (a.mode == LoopMode::stopped || b.mode == LoopMode::stopped) continue;
    const double step = (b.reference_deg - a.reference_deg).cwiseAbs().maxCoeff();
    const double allowed = 0.01 * std::max(a.reference_velocity_deg_s.cwiseAbs().maxCoeff(),
                                           b.reference_velocity_deg_s.cwiseAbs().maxCoeff());
    worst_step_ratio = std::max(worst_step_ratio, step / std::max(allowed, 1e-3));
  }
  EXPECT_LT(worst_step_ratio, 1.25);
  EXPECT_LE(r.worst_share, 1.10) << "at " << r.worst_share_t_s << " s";
}

}  // namespace
}  // namespace dorsa::engine::testing

namespace dorsa::engine::testing {
namespace {

/// The last movement of examples/lumbar-mobilisation-b.dorsa (45° flexion with 10° of rotation
/// against 40 N), which ended that example on the firm dummy in a force stop: 61.2 N on
/// shoulder_left against the 60 N stop. The yield's linearized Δ (12–30°) put the shoulder arms
/// 0.6–3° off the pad-keeping path, the strap shear grew as the yield gave way, and the yield
/// answered with more Δ (docs/force.md). Along the map the yield relieves the pads.
constexpr std::string_view kFirmCombined45 =
    "therapy \"combined 45, firm\"\n"
    "speed limit 8 deg/s\n"
    "combined in 20 s {\n"
    "  flexion 45 deg\n"
    "  rotation left 10 deg\n"
    "} force limit 40 N\n"
    "hold 5 s force limit 40 N\n"
    "neutral in 20 s force limit 40 N\n";

TEST(ForceYield, ALargeYieldStaysOnThePadKeepingPathAndRelievesThePads) {
  const YieldRun r = run("firm", kFirmCombined45, shipped_force_settings());
  EXPECT_EQ(r.result.outcome, LoopOutcome::completed);
  EXPECT_EQ(r.result.abandoned, 0u);
  EXPECT_GE(r.result.yield_episodes, 1u) << "the load never reached the yield threshold";
  EXPECT_GT(r.result.max_yield_deg, 5.0) << "a Δ this small does not test the path";
  EXPECT_LE(r.worst_share, 1.0) << "at " << r.worst_share_t_s << " s";
  // The shear the straps pass while the yield gives way stays the body's, not a slide: under a
  // half the 40 N limit on every pad (13.7 N measured) (it reached 44 N on shoulder_left,
  // linearized).
  const PadForces& tare_x = r.trace->ticks().front().pad_shear_x_N;
  const PadForces& tare_y = r.trace->ticks().front().pad_shear_y_N;
  double worst_shear = 0.0;
  for (const TickTelemetry& tick : r.trace->ticks()) {
    if (tick.mode == LoopMode::stopped || !tick.pad_shear_sensed) continue;
    for (std::size_t p = 0; p < kPadCount; ++p)
      worst_shear = std::max(worst_shear, std::hypot(tick.pad_shear_x_N[p] - tare_x[p],
                                                     tick.pad_shear_y_N[p] - tare_y[p]));
  }
  std::fprintf(stderr, "worst tared shear %.1f N\n", worst_shear);
  EXPECT_LT(worst_shear, 0.5 * 40.0);
}

}  // namespace
}  // namespace dorsa::engine::testing
