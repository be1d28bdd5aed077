// Opening sessions: a dead writer's session is marked interrupted once; damaged folders give
// clear errors.
#include <chrono>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "sessions/session_reader.hpp"
#include "tests/sessions/synthetic_session.hpp"

namespace dorsa::sessions {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::TempDir;

TEST(SessionReader, MarksADeadWritersSessionInterruptedOnce) {
  TempDir tmp;
  const fs::path folder = testing::record_and_die(tmp.path(), 300);
  ASSERT_FALSE(folder.empty());
  std::ifstream before{folder / "manifest.json"};
  EXPECT_EQ(json::parse(before)["outcome"], "running");

  Session session;
  ASSERT_TRUE(Session::open(folder, session).ok());
  EXPECT_TRUE(session.marked_interrupted());
  EXPECT_FALSE(session.writer_alive());
  EXPECT_EQ(session.outcome(), Outcome::interrupted);
  const Manifest& m = session.manifest();
  ASSERT_TRUE(m.interrupted.has_value());
  EXPECT_EQ(m.interrupted->ticks_recovered, 300u);
  EXPECT_EQ(m.interrupted->last_t_s, 2.99);
  EXPECT_FALSE(m.interrupted->found_utc.empty());
  EXPECT_EQ(m.counts.ticks, 300u);
  EXPECT_EQ(m.metrics["samples"], 300);
  EXPECT_TRUE(m.end_utc.has_value());
  EXPECT_TRUE(m.end_utc_estimated);

  std::vector<json> events;
  std::uint64_t bad = 0;
  ASSERT_TRUE(session.read_events(events, bad).ok());
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0]["kind"], "note");
  EXPECT_EQ(events[1]["kind"], "interrupted");

  Session again;
  ASSERT_TRUE(Session::open(folder, again).ok());
  EXPECT_FALSE(again.marked_interrupted());
  EXPECT_EQ(again.outcome(), Outcome::interrupted);
  ASSERT_TRUE(again.read_events(events, bad).ok());
  EXPECT_EQ(events.size(), 2u);
}

TEST(SessionReader, ReadOnlyOpenLeavesItAlone) {
  TempDir tmp;
  const fs::path folder = testing::record_and_die(tmp.path(), 10);
  Session session;
  ASSERT_TRUE(Session::open(folder, session, OpenOptions{false}).ok());
  EXPECT_EQ(session.outcome(), Outcome::running);
  EXPECT_FALSE(session.marked_interrupted());
}

TEST(SessionReader, DamagedFoldersGiveClearErrors) {
  TempDir tmp;
  const fs::path good = testing::write_session(
      tmp.path(), 10, [](Record& r, const StandardColumnIds& ids, std::size_t k) {
        testing::fill_at_rest(r, ids, 0.01 * static_cast<double>(k));
      });
  Session session;
  Status s = Session::open(tmp.path() / "nope", session);
  EXPECT_NE(s.error.find("no such session folder"), std::string::npos) << s.error;

  fs::create_directories(tmp.path() / "empty");
  s = Session::open(tmp.path() / "empty", session);
  EXPECT_NE(s.error.find("no manifest.json"), std::string::npos) << s.error;

  fs::remove(good / "telemetry.dtlm");
  s = Session::open(good, session);
  EXPECT_NE(s.error.find("telemetry.dtlm is missing"), std::string::npos) << s.error;

  std::ofstream{good / "manifest.json", std::ios::trunc} << "{\"format\": \"dorsa-session\", ";
  s = Session::open(good, session);
  EXPECT_NE(s.error.find("damaged manifest: not valid JSON"), std::string::npos) << s.error;

  std::ofstream{good / "manifest.json", std::ios::trunc}
      << R"({"format": "dorsa-session", "format_version": 1, "therapy": "x", "outcome": "won"})";
  s = Session::open(good, session);
  EXPECT_NE(s.error.find("damaged manifest"), std::string::npos) << s.error;
  EXPECT_NE(s.error.find("\"software\" is missing"), std::string::npos) << s.error;
}

}  // namespace
}  // namespace dorsa::sessions
