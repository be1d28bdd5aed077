// The console's screen models: what an operator would read, without a terminal.
#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "app/console/catalog.hpp"
#include "app/console/live_sink.hpp"
#include "app/console/live_view.hpp"
#include "app/console/plot.hpp"
#include "app/console/text_fit.hpp"
#include "dsl/dsl.hpp"

namespace dorsa::app::console {
namespace {

namespace fs = std::filesystem;

Segment movement(double start_s, double duration_s, double from, double to, SourceLocation at) {
  Segment s;
  s.kind = SegmentKind::movement;
  s.start_s = start_s;
  s.duration_s = duration_s;
  s.from.flexion_deg = from;
  s.to.flexion_deg = to;
  s.force_limit_N.fill(40.0);
  s.source = at;
  return s;
}

/// Two repetitions of "flexion 40 deg in 10 s / hold 2 s / neutral in 10 s".
Plan two_repetitions() {
  Plan plan;
  plan.name = "test";
  double t = 0.0;
  for (int r = 0; r < 2; ++r) {
    plan.segments.push_back(movement(t, 10.0, 0.0, 40.0, {3, 3}));
    t += 10.0;
    Segment hold = movement(t, 2.0, 40.0, 40.0, {4, 3});
    hold.kind = SegmentKind::hold;
    plan.segments.push_back(hold);
    t += 2.0;
    plan.segments.push_back(movement(t, 10.0, 40.0, 0.0, {5, 3}));
    t += 10.0;
  }
  return plan;
}

engine::TickTelemetry tick_at(double t_s) {
  engine::TickTelemetry tick;
  tick.t_s = t_s;
  tick.plan_time_s = t_s;
  return tick;
}

TEST(LiveSink, Eq31IsTheInstantaneousSquaredNormOfBothErrors) {
  engine::TickTelemetry tick = tick_at(0.0);
  tick.reference_deg.setConstant(1.0);
  tick.measured_deg.setConstant(1.5);  // δ_a = 0.5 on every joint
  tick.measured_deg[4] = 3.0;          // δ_a = 2 on theta22
  tick.reference_velocity_deg_s.setConstant(2.0);
  tick.velocity_estimate_deg_s.setConstant(1.0);  // δ_b = −1
  const TickErrors e = tick_errors(tick);
  EXPECT_NEAR(e.eq31, 22 * 0.25 + 4.0 + 23 * 1.0, 1e-12);  // eq. 31: Σ δ_a² + δ_b², no mean
  EXPECT_DOUBLE_EQ(e.max_error_deg, 2.0);
  EXPECT_EQ(e.max_error_joint, 4);
}

TEST(LiveSink, PublishesTheLatestTickAndThePeaksOfEveryTenthOfASecond) {
  auto sink = std::make_unique<LiveSink>();
  EXPECT_EQ(sink->latest().ticks, 0u);
  for (int k = 0; k < 25; ++k) {
    engine::TickTelemetry tick = tick_at(0.01 * k);
    tick.measured_deg[0] = k == 3 ? 0.7 : k == 14 ? 0.3 : 0.0;  // one peak in each bucket
    tick.pad_force_N[2] = -k;  // a pulling strap counts by its magnitude
    sink->record(tick);
  }
  const LiveFrame& frame = sink->latest();
  EXPECT_EQ(frame.ticks, 25u);
  EXPECT_DOUBLE_EQ(frame.tick.t_s, 0.24);
  ASSERT_EQ(frame.buckets, 2u);  // [0, 0.1) and [0.1, 0.2) closed; [0.2, 0.3) still open
  EXPECT_NEAR(frame.recent[0].error_max_deg, 0.7, 1e-12);
  EXPECT_NEAR(frame.recent[0].eq31_max, 0.49, 1e-12);
  EXPECT_NEAR(frame.recent[1].error_max_deg, 0.3, 1e-12);
  EXPECT_NEAR(frame.recent[1].t_s, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(frame.recent[1].pad_max_N, 19.0);

  LiveHistory history;
  history.absorb(frame);
  history.absorb(frame);  // the same frame twice adds nothing
  ASSERT_EQ(history.buckets().size(), 2u);
  EXPECT_EQ(history.missed(), 0u);
}

TEST(LiveSink, AReaderTooSlowForTheRingCountsWhatItMissed) {
  auto sink = std::make_unique<LiveSink>();
  const int ticks = static_cast<int>(LiveFrame::kRecentBuckets) * 10 + 105;  // ring + 10 buckets
  for (int k = 0; k < ticks; ++k)
    sink->record(tick_at(0.01 * k));
  LiveHistory history;
  history.absorb(sink->latest());
  EXPECT_EQ(history.buckets().size(), LiveFrame::kRecentBuckets);
  EXPECT_EQ(history.missed(), 10u);
  EXPECT_NEAR(history.buckets().back().t_s, 0.1 * (ticks / 10 - 1), 1e-9);
}

TEST(LiveSink, EventsArriveInOrderCutToTheirSlot) {
  auto sink = std::make_unique<LiveSink>();
  sink->event(1.0, engine::LoopEventKind::pause, "paused by the operator");
  sink->event(2.0, engine::LoopEventKind::resume, std::string(500, 'x'));
  LiveEvent e;
  ASSERT_TRUE(sink->next_event(e));
  EXPECT_EQ(e.kind, engine::LoopEventKind::pause);
  EXPECT_EQ(e.message(), "paused by the operator");
  ASSERT_TRUE(sink->next_event(e));
  EXPECT_EQ(e.message().size(), e.text.size() - 1);
  EXPECT_FALSE(sink->next_event(e));
}

TEST(LiveView, ShowsMovementRepetitionTimeLeftAndState) {
  const Plan plan = two_repetitions();
  auto sink = std::make_unique<LiveSink>();
  engine::TickTelemetry tick = tick_at(27.0);
  tick.segment = 3;  // the second repetition's first movement
  tick.planned.flexion_deg = 20.0;
  tick.has_truth = true;
  tick.truth.trunk.flexion_deg = 18.5;
  tick.pad_force_N = {10.0, -35.0, 41.0, 0.0, 0.0, 31.0};  // limit 40 N: ok, near, over, …
  sink->record(tick);
  std::deque<LiveEvent> events;
  const LiveView v = live_view(sink->latest(), plan, engine::SafetySettings{}, events, false, true);
  EXPECT_TRUE(v.started);
  EXPECT_EQ(v.state, "RUN");
  EXPECT_EQ(v.state_level, Level::ok);
  EXPECT_EQ(v.movement, "flexion 0 \u2192 40\u00b0, 10.0 s");
  EXPECT_EQ(v.repetition, 2);
  EXPECT_EQ(v.repetitions, 2);
  EXPECT_EQ(v.segment, 4);
  EXPECT_EQ(v.segments, 6);
  EXPECT_DOUBLE_EQ(v.time_left_s, 44.0 - 27.0);
  EXPECT_DOUBLE_EQ(v.axes[0].plan_deg, 20.0);
  ASSERT_TRUE(v.axes[0].actual_deg);
  EXPECT_DOUBLE_EQ(*v.axes[0].actual_deg, 18.5);
  EXPECT_EQ(v.pads[0].level, Level::ok);
  EXPECT_EQ(v.pads[1].level, Level::near);  // 35 of 40 N: above the resume share (0.8)
  EXPECT_EQ(v.pads[2].level, Level::over);
  EXPECT_DOUBLE_EQ(v.pads[1].force_N, 35.0);
  EXPECT_EQ(v.pads[0].name, "shoulder left");
  ASSERT_EQ(v.joints.size(), kJointCount);

  const LiveView ascii =
      live_view(sink->latest(), plan, engine::SafetySettings{}, events, false, false);
  EXPECT_EQ(ascii.movement, "flexion 0 -> 40 deg, 10.0 s");
  EXPECT_EQ(describe_segment(plan.segments[1], false), "hold 2.0 s at flexion 40 deg");
}

TEST(LiveView, TheStateAndItsReasonFollowTheLoopsModeAndEvents) {
  const Plan plan = two_repetitions();
  auto sink = std::make_unique<LiveSink>();
  engine::TickTelemetry tick = tick_at(5.0);
  tick.segment = 0;
  tick.mode = engine::LoopMode::paused;
  sink->record(tick);
  std::deque<LiveEvent> events;
  const auto add = [&](engine::LoopEventKind kind, const char* text) {
    sink->event(tick.t_s, kind, text);
    LiveEvent e;
    while (sink->next_event(e))
      events.push_back(e);
  };
  add(engine::LoopEventKind::segment, "segment 1");
  add(engine::LoopEventKind::force_hold, "pad 3 (abdomen_left) 41.0 N, limit 40.0 N");
  add(engine::LoopEventKind::segment, "segment 2");
  LiveView v = live_view(sink->latest(), plan, engine::SafetySettings{}, events, false, true);
  EXPECT_EQ(v.state, "PAUSED");
  EXPECT_EQ(v.state_level, Level::near);
  EXPECT_EQ(v.reason, "pad 3 (abdomen_left) 41.0 N, limit 40.0 N");  // segments are progress
  ASSERT_EQ(v.events.size(), 3u);
  EXPECT_EQ(v.events.back().kind, "segment");

  tick.mode = engine::LoopMode::stopped;
  sink->record(tick);
  add(engine::LoopEventKind::emergency_stop, "emergency stop: drive cut");
  v = live_view(sink->latest(), plan, engine::SafetySettings{}, events, true, true);
  EXPECT_EQ(v.state, "STOPPED");
  EXPECT_EQ(v.state_level, Level::over);
  EXPECT_EQ(v.reason, "emergency stop: drive cut");

  events.clear();
  add(engine::LoopEventKind::complete, "therapy completed after 44.00 s");
  v = live_view(sink->latest(), plan, engine::SafetySettings{}, events, true, true);
  EXPECT_EQ(v.state, "COMPLETED");
  EXPECT_EQ(v.state_level, Level::ok);
}

TEST(Plot, ALineClimbsFromBottomLeftToTopRightUnbroken) {
  const std::vector<std::vector<double>> series{{0.0, 1.0, 2.0, 3.0, 10.0}};
  const PlotGrid g = line_plot(series, 5, 4);
  EXPECT_DOUBLE_EQ(g.y_min, 0.0);
  EXPECT_DOUBLE_EQ(g.y_max, 10.0);
  EXPECT_EQ(g.at(0, 3), 1);  // bottom left
  EXPECT_EQ(g.at(4, 0), 1);  // top right
  for (int y = 0; y < 4; ++y)
    EXPECT_EQ(g.at(4, y), y <= 2 ? 1 : 0) << y;  // the jump is joined
  const std::vector<std::vector<double>> flat{{2.0, 2.0}};
  const PlotGrid f = line_plot(flat, 2, 3, 4.0);  // a flat line gets the minimum span, centred
  EXPECT_DOUBLE_EQ(f.y_min, 0.0);
  EXPECT_DOUBLE_EQ(f.y_max, 4.0);
  EXPECT_EQ(f.at(0, 1), 1);
}

TEST(Plot, ColumnsFillInEighthsAndPeaksSurviveShrinking) {
  const std::vector<double> v{0.0, 0.5, 1.0, std::nan("")};
  const ColumnPlot c = column_plot(v, 2, 1.0);
  EXPECT_EQ(c.eighths, (std::vector<int>{0, 8, 16, 0}));
  const std::vector<double> many{1, 9, 2, 3, 4, 5, 8, 1};
  EXPECT_EQ(peaks_to_width(many, 2), (std::vector<double>{9, 8}));
  EXPECT_EQ(peaks_to_width(many, 4), (std::vector<double>{9, 3, 5, 8}));
}

class Catalog : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("dorsa-console-model-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

TEST_F(Catalog, AScriptWithAnErrorShowsItsDiagnosticAsDorsaCheckDoes) {
  const fs::path bad =
      write("bad.dorsa", "therapy \"bad\"\nflexion 40 deg in 16 s\nflexon 10 deg in 4 s\n");
  const TherapyCheck check = check_therapy(bad, nullptr, nullptr);
  EXPECT_TRUE(check.readable);
  EXPECT_FALSE(check.ok);
  EXPECT_NE(check.diagnostics.find("bad.dorsa:3:1: error:"), std::string::npos)
      << check.diagnostics;
  EXPECT_NE(check.diagnostics.find("flexon 10 deg in 4 s\n"), std::string::npos);
  EXPECT_NE(check.diagnostics.find("^"), std::string::npos);

  const TherapyCheck missing = check_therapy(dir_ / "none.dorsa", nullptr, nullptr);
  EXPECT_FALSE(missing.readable);
  EXPECT_NE(missing.diagnostics.find("cannot read"), std::string::npos);
}

TEST_F(Catalog, APlanPreviewFollowsTheSigmoidsWithTheirPeakSpeeds) {
  const fs::path good =
      write("good.dorsa", "therapy \"good\"\nflexion 30 deg in 10 s\nhold 2 s\nneutral in 10 s\n");
  const TherapyCheck check = check_therapy(good, nullptr, nullptr);
  ASSERT_TRUE(check.ok) << check.diagnostics;
  const Plan& plan = *check.plan;
  EXPECT_NEAR(planned_posture(plan, 5.0).flexion_deg, 15.0, 1e-9);   // the midpoint
  EXPECT_NEAR(planned_posture(plan, 11.0).flexion_deg, 30.0, 1e-9);  // the hold
  EXPECT_NEAR(planned_posture(plan, 22.0).flexion_deg, 0.0, 1e-9);
  const PlanPreview p = preview_plan(plan, 45, true);
  EXPECT_DOUBLE_EQ(p.duration_s, 22.0);
  ASSERT_EQ(p.axes_deg[0].size(), 45u);
  EXPECT_NEAR(*std::max_element(p.axes_deg[0].begin(), p.axes_deg[0].end()), 30.0, 1e-6);
  ASSERT_EQ(p.segments.size(), 3u);
  EXPECT_NEAR(p.segments[0].peak_speed_deg_s, sigmoid_peak_speed(30.0, 10.0), 1e-12);
  EXPECT_DOUBLE_EQ(p.segments[1].peak_speed_deg_s, 0.0);
  EXPECT_NEAR(p.peak_speed_deg_s, dsl::peak_speed_deg_s(plan), 1e-12);
  EXPECT_NE(check.summary.find("ok, 3 segments"), std::string::npos) << check.summary;
}

TEST_F(Catalog, PatientsAreListedWithTheirLimitsAndErrors) {
  write("a.toml",
        "id = \"p-1\"\nname = \"A\"\nspeed_limit_deg_s = 5\nforce_limit_N = 35\n"
        "[maxima]\nflexion_deg = 30\n");
  write("b.toml", "id = \"p-2\"\nnme = \"B\"\n");
  write("c.txt", "not a profile");
  const std::vector<PatientEntry> patients = load_patients(dir_, false);
  ASSERT_EQ(patients.size(), 2u);
  ASSERT_TRUE(patients[0].profile);
  EXPECT_EQ(patients[0].profile->id, "p-1");
  EXPECT_EQ(patients[0].limits[0], "flexion <= 30 deg, extension <= 35 deg");
  EXPECT_EQ(patients[0].limits[3], "speed <= 5 deg/s");
  EXPECT_EQ(patients[0].limits[4], "pad force <= 35 N");
  EXPECT_FALSE(patients[1].profile);
  EXPECT_NE(patients[1].problem.find("b.toml:2:1: error:"), std::string::npos)
      << patients[1].problem;
}

TEST(TextFit, KeepEndKeepsTheEndOfAPathThatDoesNotFit) {
  EXPECT_EQ(keep_end("/dev/ttyUSB0", 20, "…"), "/dev/ttyUSB0");
  EXPECT_EQ(keep_end("/tmp/a-long-folder/ttyDORSA", 12, "…"), "…er/ttyDORSA");
  EXPECT_EQ(keep_end("/tmp/a-long-folder/ttyDORSA", 12, "..."), ".../ttyDORSA");
  EXPECT_EQ(keep_end("/tmp/é/ñ", 4, "…"), "…é/ñ");  // never half a code point
  EXPECT_EQ(keep_end("abcdef", 0, "..."), "");
}

TEST(TextFit, WrapBreaksAtSpacesAndInsideAWordTooLongForALine) {
  EXPECT_EQ(wrap("dorsa: the port is busy", 12),
            (std::vector<std::string>{"dorsa: the", "port is busy"}));
  EXPECT_EQ(wrap("dorsa: '/tmp/abcdefghij' missing", 10),
            (std::vector<std::string>{"dorsa:", "'/tmp/abcd", "efghij'", "missing"}));
  EXPECT_EQ(wrap("one\n\ntwo\n", 10), (std::vector<std::string>{"one", "", "two"}));
  EXPECT_TRUE(wrap("", 10).empty());
}

TEST(TextFit, WrapNeverExceedsTheWidthAndLosesNoCharacterSeeded) {
  std::mt19937 random(20261218);
  const std::vector<std::string> pieces{"a", "bc", " ", "  ", "°", "→", "/dev/tty", "x"};
  for (int trial = 0; trial < 500; ++trial) {
    std::string text;
    const int n = std::uniform_int_distribution<int>(0, 40)(random);
    for (int i = 0; i < n; ++i)
      text += pieces[std::uniform_int_distribution<std::size_t>(0, pieces.size() - 1)(random)];
    const int width = std::uniform_int_distribution<int>(1, 12)(random);
    std::string joined, original;
    for (const std::string& line : wrap(text, width)) {
      int columns = 0;
      for (const char c : line)
        columns += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
      EXPECT_LE(columns, width) << "'" << text << "' at " << width;
      joined += line;
    }
    for (const char c : text)
      if (c != ' ') original += c;
    joined.erase(std::remove(joined.begin(), joined.end(), ' '), joined.end());
    EXPECT_EQ(joined, original) << "'" << text << "' at " << width;
  }
}

}  // namespace
}  // namespace dorsa::app::console
