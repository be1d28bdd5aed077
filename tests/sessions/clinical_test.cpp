// The clinical figures of a session with known answers (range reached per repetition,
// repetitions done, forces, holds), and the compressed telemetry format: lossless, crash-tolerant
// block by block, and version 1 files still read.
#include "sessions/clinical.hpp"

#include <algorithm>
#include <cmath>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "sessions/metrics.hpp"
#include "sessions/report_keys.hpp"
#include "sessions/session_reader.hpp"
#include "sessions/telemetry_file.hpp"
#include "tests/sessions/synthetic_session.hpp"

namespace dorsa::sessions {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

/// repeat 2 { flexion 30 deg in 4 s; hold 1 s; neutral in 4 s }, written on lines 2–4.
Plan two_flexions() {
  Plan plan;
  plan.name = "test";
  double t = 0.0;
  for (int rep = 0; rep < 2; ++rep) {
    const auto add = [&](SegmentKind kind, double duration, double from, double to,
                         std::uint32_t line) {
      Segment s;
      s.kind = kind;
      s.start_s = t;
      s.duration_s = duration;
      s.from.flexion_deg = from;
      s.to.flexion_deg = to;
      s.force_limit_N = uniform_pad_forces(45.0);
      s.source = {line, 3};
      plan.segments.push_back(s);
      t += duration;
    };
    add(SegmentKind::movement, 4.0, 0.0, 30.0, 2);
    add(SegmentKind::hold, 1.0, 30.0, 30.0, 3);
    add(SegmentKind::movement, 4.0, 30.0, 0.0, 4);
  }
  return plan;
}

/// The plan's flexion at t (linear: the report takes the plan as recorded), and the segment.
std::pair<double, int> plan_at(const Plan& plan, double t) {
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    const Segment& s = plan.segments[i];
    if (t < s.end_s() || i + 1 == plan.segments.size()) {
      const double u = std::clamp((t - s.start_s) / s.duration_s, 0.0, 1.0);
      return {s.from.flexion_deg + u * (s.to.flexion_deg - s.from.flexion_deg),
              static_cast<int>(i)};
    }
  }
  return {0.0, -1};
}

fs::path known_session(const fs::path& root, std::size_t ticks, SessionEnd end = {},
                       RecorderOptions options = {}) {
  const Plan plan = two_flexions();
  return testing::write_session(
      root, ticks,
      [&](Record& r, const StandardColumnIds& ids, std::size_t k) {
        const double t = 0.01 * static_cast<double>(k);
        testing::fill_at_rest(r, ids, t);
        const auto [flexion, segment] = plan_at(plan, t);
        r.set(*ids.segment, segment);
        r.set(*ids.plan_deg[0], flexion);
        // The patient reaches 90 % of the plan in the first repetition, 80 % in the second.
        r.set(*ids.trunk_deg[0], (t < 9.0 ? 0.9 : 0.8) * flexion);
        // Pad 3 peaks at 42.5 N at t = 4.5 s; pad 6 pushes to −12 N (a magnitude of 12).
        r.set(*ids.pad_N[2], std::max(0.0, 42.5 - 10.0 * std::abs(t - 4.5)));
        r.set(*ids.pad_N[5], -12.0);
      },
      {true}, end, options);
}

TEST(Clinical, KnownRangesRepetitionsAndForces) {
  TempDir tmp;
  const fs::path folder = known_session(tmp.path(), 1800);
  Session session;
  ASSERT_TRUE(Session::open(folder, session).ok());
  const Plan plan = two_flexions();
  const ClinicalSummary c = clinical_summary(session, &plan);
  ASSERT_TRUE(c.range.trunk_recorded);
  EXPECT_NEAR(*c.range.directions[0].planned_deg, 30.0, 1e-4);
  EXPECT_NEAR(*c.range.directions[0].achieved_deg, 27.0, 1e-4);
  EXPECT_NEAR(*c.range.max_pad_force_N[2], 42.5, 1e-4);
  EXPECT_NEAR(*c.range.max_pad_force_N[5], 12.0, 1e-4);
  EXPECT_NEAR(*c.range.max_force_N, 42.5, 1e-4);
  ASSERT_EQ(c.movements.size(), 1u);  // one excursion written once, repeated twice
  EXPECT_EQ(c.movements[0].planned_reps, 2u);
  EXPECT_EQ(c.movements[0].done_reps, 2u);
  ASSERT_EQ(c.movements[0].achieved_deg.size(), 2u);
  EXPECT_NEAR(c.movements[0].achieved_deg[0], 27.0, 1e-4);
  EXPECT_NEAR(c.movements[0].achieved_deg[1], 24.0, 1e-4);
  EXPECT_EQ(c.movements[0].direction, "flexion");
  EXPECT_EQ(*c.force_limit_N[0], 45.0);
  // The recorder kept the same range figures in the manifest.
  const auto kept = parse_range_json(session.manifest().clinical);
  ASSERT_TRUE(kept);
  EXPECT_NEAR(*kept->directions[0].achieved_deg, 27.0, 1e-4);
  EXPECT_NEAR(*kept->max_force_N, 42.5, 1e-4);
}

TEST(Clinical, OnTheOrthosisTheRangeIsTheMeasuredColumns) {
  // A device records no trunk: the range reached is the kinematic map's ψ of the measured column
  // joints (posture_*), said so, and the simulation's trunk wins where both are recorded.
  TempDir tmp;
  const Plan plan = two_flexions();
  const auto fill = [&](bool trunk) {
    return [&, trunk](Record& r, const StandardColumnIds& ids, std::size_t k) {
      const double t = 0.01 * static_cast<double>(k);
      testing::fill_at_rest(r, ids, t);
      const auto [flexion, segment] = plan_at(plan, t);
      r.set(*ids.segment, segment);
      r.set(*ids.plan_deg[0], flexion);
      // The column goes 95 % of the way, then 85 %; the trunk lags it (90 %, 80 %).
      r.set(*ids.posture_deg[0], (t < 9.0 ? 0.95 : 0.85) * flexion);
      r.set(*ids.posture_deg[2], -0.3);  // rotation: sensor noise to the right
      if (trunk) r.set(*ids.trunk_deg[0], (t < 9.0 ? 0.9 : 0.8) * flexion);
    };
  };
  Session device;
  ASSERT_TRUE(Session::open(
                  testing::write_session(tmp.path() / "device", 1800, fill(false), {false}), device)
                  .ok());
  const ClinicalSummary c = clinical_summary(device, &plan);
  EXPECT_FALSE(c.range.trunk_recorded);
  ASSERT_EQ(c.range.reached_by, ReachSource::orthosis);
  EXPECT_NEAR(*c.range.directions[0].achieved_deg, 28.5, 1e-4);
  EXPECT_NEAR(*c.range.directions[0].orthosis_deg, 28.5, 1e-4);
  ASSERT_EQ(c.movements.size(), 1u);
  ASSERT_EQ(c.movements[0].achieved_deg.size(), 2u);
  EXPECT_NEAR(c.movements[0].achieved_deg[0], 28.5, 1e-4);
  EXPECT_NEAR(c.movements[0].achieved_deg[1], 25.5, 1e-4);
  EXPECT_NEAR(*std::max_element(c.series.reached_deg[0].begin(), c.series.reached_deg[0].end()),
              28.5, 1e-4);
  const std::string text = clinical_text(c);
  EXPECT_NE(text.find("28.5"), std::string::npos) << text;
  EXPECT_NE(text.find("the orthosis's column as its sensors measured it"), std::string::npos)
      << text;
  EXPECT_EQ(text.find("not measured on this plant"), std::string::npos) << text;
  // Kept in the manifest for `dorsa progress`, with what measured it.
  const auto kept = parse_range_json(device.manifest().clinical);
  ASSERT_TRUE(kept);
  EXPECT_EQ(kept->reached_by, ReachSource::orthosis);
  EXPECT_NEAR(*kept->directions[0].achieved_deg, 28.5, 1e-4);
  EXPECT_EQ(range_json(*kept), range_json(c.range));

  Session sim;
  ASSERT_TRUE(
      Session::open(testing::write_session(tmp.path() / "sim", 1800, fill(true), {true}), sim)
          .ok());
  const ClinicalSummary s = clinical_summary(sim, &plan);
  ASSERT_EQ(s.range.reached_by, ReachSource::trunk);
  EXPECT_NEAR(*s.range.directions[0].achieved_deg, 27.0, 1e-4);
  EXPECT_NEAR(*s.range.directions[0].orthosis_deg, 28.5, 1e-4);
  EXPECT_NEAR(s.movements[0].achieved_deg[1], 24.0, 1e-4);
}

TEST(Clinical, ARangeRecordedBeforeReachedByReadsAsTheTrunk) {
  nlohmann::json old = range_json(RangeFigures{});
  old.erase(std::string{key::reached_by});
  old[std::string{key::trunk_recorded}] = true;
  ASSERT_TRUE(parse_range_json(old));
  EXPECT_EQ(parse_range_json(old)->reached_by, ReachSource::trunk);
  old[std::string{key::trunk_recorded}] = false;
  EXPECT_EQ(parse_range_json(old)->reached_by, ReachSource::none);
}

TEST(Clinical, OnePassGivesTheSameMetricsAsTheirOwnRead) {
  TempDir tmp;
  const fs::path folder = known_session(tmp.path(), 1800);
  Session session;
  ASSERT_TRUE(Session::open(folder, session).ok());
  const Metrics alone = compute_metrics(session.telemetry(), MetricsOptions{});
  MetricsAccumulator accumulator{session.telemetry().schema(),
                                 session.telemetry().control_period_s(), MetricsOptions{}};
  ClinicalOptions options;
  options.metrics = &accumulator;
  const Plan plan = two_flexions();
  const ClinicalSummary c = clinical_summary(session, &plan, options);
  const Metrics shared = accumulator.result();
  EXPECT_EQ(shared.samples, 1800u);
  EXPECT_EQ(metrics_json(shared), metrics_json(alone));
  EXPECT_NEAR(*c.range.max_force_N, 42.5, 1e-4);
}

TEST(Clinical, AStoppedSessionCountsOnlyTheRepetitionsItGotThrough) {
  TempDir tmp;
  // 7 s: the first flexion and its hold are through, the return is not.
  const fs::path folder = known_session(tmp.path(), 700, SessionEnd{Outcome::stopped});
  Session session;
  ASSERT_TRUE(Session::open(folder, session).ok());
  const Plan plan = two_flexions();
  const ClinicalSummary c = clinical_summary(session, &plan);
  ASSERT_EQ(c.movements.size(), 1u);
  EXPECT_EQ(c.movements[0].planned_reps, 2u);
  EXPECT_EQ(c.movements[0].done_reps, 1u);
  EXPECT_EQ(c.reached_segments, 2u);
}

TEST(Clinical, DecimatedSeriesKeepThePeaks) {
  TempDir tmp;
  const fs::path folder = known_session(tmp.path(), 1800);
  Session session;
  ASSERT_TRUE(Session::open(folder, session).ok());
  const ClinicalSummary c = clinical_summary(session, nullptr, ClinicalOptions{100});
  EXPECT_LE(c.series.t_s.size(), 100u);
  EXPECT_GE(c.series.t_s.size(), 25u);
  EXPECT_NEAR(*std::max_element(c.series.pad_N[2].begin(), c.series.pad_N[2].end()), 42.5, 1e-4);
  EXPECT_FALSE(c.plan_known);
}

TEST(CompressedTelemetry, ReadsBackEveryRecordExactlyAndIsSmaller) {
  TempDir tmp;
  const fs::path zstd = known_session(tmp.path() / "z", 3000);
  RecorderOptions plain_options;
  plain_options.compression = TelemetryCompression::none;
  const fs::path plain = known_session(tmp.path() / "p", 3000, {}, plain_options);
  TelemetryFile a, b;
  ASSERT_TRUE(TelemetryFile::open(zstd / "telemetry.dtlm", a).ok());
  ASSERT_TRUE(TelemetryFile::open(plain / "telemetry.dtlm", b).ok());
  EXPECT_EQ(a.format_version(), 2u);
  EXPECT_EQ(b.format_version(), 1u);  // version 1 is still written on request and read
  std::vector<std::vector<std::byte>> records;
  const std::size_t bytes = a.schema().record_bytes();
  const TelemetryScan sb =
      b.for_each([&](std::uint32_t, const std::byte* r) { records.emplace_back(r, r + bytes); });
  std::size_t k = 0;
  const TelemetryScan sa = a.for_each([&](std::uint32_t seq, const std::byte* r) {
    ASSERT_LT(k, records.size());
    EXPECT_EQ(seq, k);
    EXPECT_EQ(std::memcmp(r, records[k].data(), bytes), 0) << "record " << k;
    ++k;
  });
  EXPECT_EQ(sa.frames, 3000u);
  EXPECT_EQ(sb.frames, 3000u);
  EXPECT_EQ(sa.corrupt_blocks + sa.corrupt_frames + sa.torn_bytes + sa.missing_seq, 0u);
  EXPECT_LT(fs::file_size(zstd / "telemetry.dtlm") * 3, fs::file_size(plain / "telemetry.dtlm"));
  Session session;
  ASSERT_TRUE(Session::open(zstd, session).ok());
  EXPECT_EQ(session.manifest().telemetry.compression, "zstd");
  EXPECT_EQ(session.manifest().telemetry.format_version, 2);
}

TEST(CompressedTelemetry, ADamagedBlockCostsOnlyItselfAndATornTailIsIgnored) {
  TempDir tmp;
  const fs::path folder = known_session(tmp.path(), 1000);
  const fs::path path = folder / "telemetry.dtlm";
  TelemetryFile file;
  ASSERT_TRUE(TelemetryFile::open(path, file).ok());
  std::vector<std::uint32_t> before;
  file.for_each([&](std::uint32_t seq, const std::byte*) { before.push_back(seq); });
  ASSERT_EQ(before.size(), 1000u);
  const std::size_t size = fs::file_size(path);
  {
    // Flip a byte in the middle of the file (inside some block), then append half a block
    // header and a run of zeros, as a crash mid-write and a power loss can leave.
    const int fd = ::open(path.c_str(), O_RDWR);
    ASSERT_GE(fd, 0);
    char byte = 0;
    const off_t middle = static_cast<off_t>(size / 2);
    ASSERT_EQ(::pread(fd, &byte, 1, middle), 1);
    byte = static_cast<char>(byte ^ 0x5A);
    ASSERT_EQ(::pwrite(fd, &byte, 1, middle), 1);
    const std::string tail = std::string{"DTZB\x10\x00", 6} + std::string(300, '\0');
    ASSERT_EQ(::pwrite(fd, tail.data(), tail.size(), static_cast<off_t>(size)),
              static_cast<ssize_t>(tail.size()));
    ::close(fd);
  }
  ASSERT_TRUE(TelemetryFile::open(path, file).ok());
  std::vector<std::uint32_t> after;
  const TelemetryScan scan =
      file.for_each([&](std::uint32_t seq, const std::byte*) { after.push_back(seq); });
  EXPECT_EQ(scan.corrupt_blocks, 1u);
  // A block holds at most a quarter second (25 records at 100 Hz; fewer when the recorder
  // flushed on wall time): those records are missing, every other one is there.
  EXPECT_EQ(scan.frames + scan.missing_seq, 1000u);
  EXPECT_GE(scan.missing_seq, 1u);
  EXPECT_LE(scan.missing_seq, 25u);
  EXPECT_EQ(scan.torn_bytes, 306u);
  EXPECT_EQ(after.back(), 999u);
}

}  // namespace
}  // namespace dorsa::sessions
