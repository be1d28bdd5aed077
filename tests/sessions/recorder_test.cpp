// The recorder: folder naming and privacy, the manifest, the event log, and a ring that drops
// rather than blocks.
#include <chrono>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "sessions/session_paths.hpp"
#include "sessions/session_reader.hpp"
#include "tests/sessions/synthetic_session.hpp"

namespace dorsa::sessions {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::TempDir;

// 2026-12-12T14:30:05Z
const auto kStart = std::chrono::system_clock::time_point{std::chrono::seconds{1797085805}};

unsigned mode_of(const fs::path& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0) << path;
  return st.st_mode & 07777;
}

json read_json(const fs::path& path) {
  std::ifstream in{path};
  return json::parse(in);
}

std::unique_ptr<SessionRecorder> start(const fs::path& root, RecorderOptions options = {},
                                       SessionInfo info = testing::test_info()) {
  std::unique_ptr<SessionRecorder> recorder;
  const Status s = SessionRecorder::create(root, info, standard_columns({true}), options, recorder);
  EXPECT_TRUE(s.ok()) << s.error;
  return recorder;
}

TEST(SessionPaths, SanitisesNames) {
  EXPECT_EQ(sanitize_name("lumbar mobilisation (B)", "x"), "lumbar-mobilisation-B");
  EXPECT_EQ(sanitize_name("../../etc/passwd", "x"), "etc-passwd");
  EXPECT_EQ(sanitize_name("..", "anonymous"), "anonymous");
  EXPECT_EQ(sanitize_name("", "anonymous"), "anonymous");
  EXPECT_EQ(sanitize_name("-rf", "x"), "rf");
  EXPECT_EQ(sanitize_name("Zoë Ünal", "x"), "Zo-nal");
  EXPECT_EQ(sanitize_name(std::string(100, 'a'), "x").size(), 64u);
  EXPECT_EQ(patient_folder_name(""), "anonymous");
  EXPECT_EQ(session_folder_name(kStart, "/home/pt/therapies/lumbar-mobilisation-b.dorsa"),
            "20261212-143005-lumbar-mobilisation-b");
}

TEST(SessionPaths, DefaultRootFollowsDorsaHome) {
  const char* saved = std::getenv("DORSA_HOME");
  const std::string saved_value = saved ? saved : "";
  ::setenv("DORSA_HOME", "/srv/dorsa", 1);
  EXPECT_EQ(default_sessions_root(), fs::path{"/srv/dorsa/sessions"});
  ::unsetenv("DORSA_HOME");
  if (const char* home = std::getenv("HOME")) {
    EXPECT_EQ(default_sessions_root(), fs::path{home} / ".local/share/dorsa/sessions");
  }
  if (saved) ::setenv("DORSA_HOME", saved_value.c_str(), 1);
}

TEST(Recorder, NamesTheFolderPatientDateScriptAndNeverOverwrites) {
  TempDir tmp;
  RecorderOptions options;
  options.start_time = kStart;
  auto first = start(tmp.path() / "sessions", options);
  auto second = start(tmp.path() / "sessions", options);
  SessionInfo anonymous = testing::test_info("lumbar-mobilisation-b.dorsa", "");
  auto third = start(tmp.path() / "sessions", options, anonymous);
  ASSERT_TRUE(first && second && third);
  EXPECT_EQ(first->folder(), tmp.path() / "sessions/p0042/20261212-143005-lumbar-mobilisation-B");
  EXPECT_EQ(second->folder(),
            tmp.path() / "sessions/p0042/20261212-143005-lumbar-mobilisation-B-2");
  EXPECT_EQ(third->folder(),
            tmp.path() / "sessions/anonymous/20261212-143005-lumbar-mobilisation-b");
  for (auto* r : {first.get(), second.get(), third.get()})
    EXPECT_TRUE(r->finish({}).ok());
  EXPECT_EQ(read_json(first->folder() / "manifest.json")["start_utc"], "2026-12-12T14:30:05.000Z");
}

TEST(Recorder, FilesArePrivateWhateverTheUmask) {
  for (const mode_t mask : {mode_t{0}, mode_t{022}, mode_t{0277}}) {
    TempDir tmp;
    const mode_t saved = ::umask(mask);
    auto recorder = start(tmp.path() / "home/sessions");
    ::umask(saved);
    ASSERT_TRUE(recorder);
    Record record = recorder->make_record();
    testing::fill_at_rest(record, StandardColumnIds::resolve(recorder->schema()), 0.0);
    recorder->push(record);
    ASSERT_TRUE(recorder->finish({}).ok());
    const fs::path folder = recorder->folder();
    EXPECT_EQ(mode_of(tmp.path() / "home"), 0700u) << "umask " << mask;
    EXPECT_EQ(mode_of(tmp.path() / "home/sessions"), 0700u);
    EXPECT_EQ(mode_of(folder.parent_path()), 0700u);
    EXPECT_EQ(mode_of(folder), 0700u);
    for (const char* file : {"manifest.json", "telemetry.dtlm", "events.jsonl", "lock"})
      EXPECT_EQ(mode_of(folder / file), 0600u) << file << " umask " << mask;
  }
}

TEST(Recorder, ManifestSaysWhatRanAndHowItEnded) {
  TempDir tmp;
  const fs::path folder = testing::write_session(
      tmp.path(), 250,
      [](Record& r, const StandardColumnIds& ids, std::size_t k) {
        testing::fill_at_rest(r, ids, 0.01 * static_cast<double>(k));
      },
      {true}, SessionEnd{Outcome::stopped, 3, json{{"note", "operator pressed stop"}}});
  const json m = read_json(folder / "manifest.json");
  EXPECT_EQ(m["format"], "dorsa-session");
  EXPECT_EQ(m["format_version"], 1);
  EXPECT_EQ(m["outcome"], "stopped");
  EXPECT_EQ(m["therapy"], "Lumbar mobilisation B");
  EXPECT_EQ(m["script"]["text"], testing::test_info().script_text);
  EXPECT_EQ(m["script"]["sha256"], sha256_hex(testing::test_info().script_text));
  EXPECT_EQ(m["patient"], (json{{"id", "p0042"}}));  // an id, never a name
  EXPECT_EQ(m["plant"]["kind"], "sim");
  EXPECT_EQ(m["plant"]["model"], "medium");
  EXPECT_EQ(m["controller"]["name"], "twisting-implicit");
  EXPECT_EQ(m["controller"]["settings"]["r1"], 70.0);
  EXPECT_EQ(m["seed"], 7);
  EXPECT_EQ(m["control_period_s"], 0.01);
  EXPECT_TRUE(m["end_utc"].is_string());
  EXPECT_EQ(m["counts"]["ticks"], 250);
  EXPECT_EQ(m["counts"]["written_records"], 250);
  EXPECT_EQ(m["counts"]["dropped_records"], 0);
  EXPECT_EQ(m["counts"]["overruns"], 3);
  EXPECT_EQ(m["summary"]["note"], "operator pressed stop");
  EXPECT_EQ(m["metrics"]["samples"], 250);
  EXPECT_FALSE(validate_manifest(m).has_value());
  EXPECT_FALSE(fs::exists(folder / "manifest.json.tmp"));
}

TEST(Recorder, Sha256IsTheStandardOne) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Recorder, RunningSessionIsSeenAliveAndNotMarked) {
  TempDir tmp;
  auto recorder = start(tmp.path());
  Session session;
  ASSERT_TRUE(Session::open(recorder->folder(), session).ok());
  EXPECT_TRUE(session.writer_alive());
  EXPECT_EQ(session.outcome(), Outcome::running);
  EXPECT_FALSE(session.marked_interrupted());
  ASSERT_TRUE(recorder->finish({}).ok());
  ASSERT_TRUE(Session::open(recorder->folder(), session).ok());
  EXPECT_FALSE(session.writer_alive());
  EXPECT_EQ(session.outcome(), Outcome::completed);
}

TEST(Recorder, EventsAreLoggedInOrderAsJsonLines) {
  TempDir tmp;
  auto recorder = start(tmp.path());
  EXPECT_TRUE(recorder->event(0.0, "segment", "segment 1 starts", R"({"segment": 1})"));
  EXPECT_TRUE(recorder->event_json(1.5, "operator", "pause", json{{"by", "console"}}));
  EXPECT_TRUE(recorder->event(2.0, "note", std::string(400, 'm'), "not json"));
  EXPECT_TRUE(
      recorder->event(2.5, "note", "long details", "{\"x\": \"" + std::string(2000, 'x') + "\"}"));
  ASSERT_TRUE(recorder->finish({}).ok());
  Session session;
  ASSERT_TRUE(Session::open(recorder->folder(), session).ok());
  std::vector<json> events;
  std::uint64_t bad = 0;
  ASSERT_TRUE(session.read_events(events, bad).ok());
  EXPECT_EQ(bad, 0u);
  ASSERT_EQ(events.size(), 5u);  // + session_end
  EXPECT_EQ(events[0]["kind"], "segment");
  EXPECT_EQ(events[0]["details"]["segment"], 1);
  EXPECT_EQ(events[0]["t"], 0.0);
  EXPECT_EQ(events[1]["details"]["by"], "console");
  EXPECT_EQ(events[1]["t"], 1.5);
  EXPECT_EQ(events[2]["message"].get<std::string>().size(), 255u);
  EXPECT_EQ(events[2]["details"]["text"], "not json");
  EXPECT_EQ(events[2]["details"]["truncated"], true);
  EXPECT_EQ(events[3]["details"]["truncated"], true);
  EXPECT_EQ(events[4]["kind"], "session_end");
  EXPECT_EQ(events[4]["details"]["outcome"], "completed");
  for (const json& e : events)
    for (const char* key : {"t", "kind", "message", "details", "wall_utc"})
      EXPECT_TRUE(e.contains(key)) << key;
}

TEST(Recorder, FullRingDropsAndCountsNeverBlocks) {
  TempDir tmp;
  RecorderOptions options;
  options.ring_records = 4;
  options.poll_interval = std::chrono::milliseconds{300};  // a recorder that is far behind
  auto recorder = start(tmp.path(), options);
  // Let the recorder thread go to sleep on an empty ring.
  std::this_thread::sleep_for(std::chrono::milliseconds{50});
  Record record = recorder->make_record();
  const StandardColumnIds ids = StandardColumnIds::resolve(recorder->schema());
  std::uint64_t refused = 0;
  for (std::size_t k = 0; k < 1000; ++k) {
    testing::fill_at_rest(record, ids, 0.01 * static_cast<double>(k));
    if (!recorder->push(record)) ++refused;
  }
  EXPECT_GE(refused, 990u);  // four fit; the thread may wake once and take a few
  EXPECT_EQ(recorder->dropped(), refused);
  EXPECT_EQ(recorder->pushed(), 1000u);
  ASSERT_TRUE(recorder->finish({}).ok());

  Session session;
  ASSERT_TRUE(Session::open(recorder->folder(), session).ok());
  const SessionCounts& counts = session.manifest().counts;
  EXPECT_EQ(counts.dropped_records, refused);
  EXPECT_EQ(counts.written_records, 1000 - refused);
  EXPECT_EQ(session.telemetry().scan().frames, 1000 - refused);
  std::vector<json> events;
  std::uint64_t bad = 0;
  ASSERT_TRUE(session.read_events(events, bad).ok());
  std::uint64_t reported = 0;
  for (const json& e : events)
    if (e["kind"] == "records_dropped") reported += e["details"]["dropped"].get<std::uint64_t>();
  EXPECT_EQ(reported, refused);
}

TEST(Recorder, DestroyedWithoutFinishRecordsFailure) {
  TempDir tmp;
  fs::path folder;
  {
    auto recorder = start(tmp.path());
    folder = recorder->folder();
  }
  EXPECT_EQ(read_json(folder / "manifest.json")["outcome"], "failed");
}

TEST(Recorder, BadSetupsGiveClearErrors) {
  TempDir tmp;
  std::unique_ptr<SessionRecorder> recorder;
  std::ofstream{tmp.path() / "file"} << "x";
  Status s = SessionRecorder::create(tmp.path() / "file/sessions", testing::test_info(),
                                     standard_columns(), {}, recorder);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.error.find("file"), std::string::npos) << s.error;
  std::vector<Column> twice{{"t_s", ColumnType::f64, "s"}, {"t_s", ColumnType::f64, "s"}};
  s = SessionRecorder::create(tmp.path(), testing::test_info(), twice, {}, recorder);
  EXPECT_NE(s.error.find("twice"), std::string::npos) << s.error;
  s = SessionRecorder::create(tmp.path(), testing::test_info(), {}, {}, recorder);
  EXPECT_FALSE(s.ok());
  EXPECT_FALSE(recorder);
}

}  // namespace
}  // namespace dorsa::sessions
