// The typed manifest and its one (de)serializer: a recorded manifest reads back into the same
// JSON, every required field that is missing or of the wrong type is named, a newer format
// version is refused, and keys this version does not know are kept, not dropped.
#include "sessions/manifest.hpp"

#include <fstream>

#include <gtest/gtest.h>

#include "sessions/session_reader.hpp"
#include "tests/sessions/synthetic_session.hpp"

namespace dorsa::sessions {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::TempDir;

/// A finished session of 120 records at rest; its folder.
fs::path recorded_session(const fs::path& root) {
  return testing::write_session(
      root, 120,
      [](Record& r, const StandardColumnIds& ids, std::size_t k) {
        testing::fill_at_rest(r, ids, 0.01 * static_cast<double>(k));
      },
      {true}, SessionEnd{Outcome::completed, 0, json{{"note", "done"}}});
}

json recorded_manifest(const fs::path& root) {
  std::ifstream in{recorded_session(root) / "manifest.json"};
  return json::parse(in);
}

TEST(Manifest, ARecordedManifestReadsBackIntoTheSameJson) {
  TempDir tmp;
  const json written = recorded_manifest(tmp.path());
  Manifest m;
  ASSERT_FALSE(parse_manifest(written, m).has_value());
  EXPECT_EQ(m.outcome, Outcome::completed);
  EXPECT_EQ(m.patient_id, "p0042");
  EXPECT_EQ(m.controller, "twisting-implicit");
  EXPECT_EQ(m.seed, 7u);
  EXPECT_EQ(m.counts.ticks, 120u);
  EXPECT_EQ(m.telemetry.file, "telemetry.dtlm");
  EXPECT_TRUE(m.telemetry.stored_bytes.has_value());
  EXPECT_TRUE(m.metrics.is_object());
  EXPECT_TRUE(m.extra.empty());
  EXPECT_EQ(to_json(m), written);
}

TEST(Manifest, EveryRequiredFieldIsNamedWhenMissingOrOfTheWrongType) {
  TempDir tmp;
  const json good = recorded_manifest(tmp.path());
  struct Case {
    json::json_pointer at;
    json value;  // null: remove the field
    std::string expected;
  };
  const std::vector<Case> cases{
      {json::json_pointer{"/therapy"}, nullptr, "\"therapy\" is missing or not a string"},
      {json::json_pointer{"/script/sha256"}, 5, "\"script.sha256\" is missing or not a string"},
      {json::json_pointer{"/patient"}, "p1", "\"patient\" is missing or not an object"},
      {json::json_pointer{"/counts/ticks"}, -3, "\"counts.ticks\" is missing or not a count"},
      {json::json_pointer{"/counts/overruns"}, 1.5,
       "\"counts.overruns\" is missing or not a count"},
      {json::json_pointer{"/telemetry/file"}, nullptr,
       "\"telemetry.file\" is missing or not a string"},
      {json::json_pointer{"/control_period_s"}, 0.0, "\"control_period_s\" is not positive"},
      {json::json_pointer{"/outcome"}, "won", "unknown outcome \"won\""},
      {json::json_pointer{"/seed"}, "seven", "\"seed\" is not a count"},
      {json::json_pointer{"/end_utc_estimated"}, "yes",
       "\"end_utc_estimated\" is not true or false"},
      {json::json_pointer{"/format"}, "other", "\"format\" is not \"dorsa-session\""},
      {json::json_pointer{"/format_version"}, 0, "format version 0 is not a version dorsa"},
  };
  for (const Case& c : cases) {
    json bad = good;
    if (c.value.is_null())
      bad[c.at.parent_pointer()].erase(c.at.back());
    else
      bad[c.at] = c.value;
    Manifest m;
    const std::optional<std::string> problem = parse_manifest(bad, m);
    ASSERT_TRUE(problem.has_value()) << c.at.to_string();
    EXPECT_NE(problem->find(c.expected), std::string::npos) << *problem;
  }
  Manifest m;
  EXPECT_EQ(parse_manifest(json::array(), m), "it is not a JSON object");
}

TEST(Manifest, ANewerFormatVersionIsRefusedWithAClearError) {
  TempDir tmp;
  json newer = recorded_manifest(tmp.path());
  newer["format_version"] = kManifestFormatVersion + 1;
  Manifest m;
  const std::optional<std::string> problem = parse_manifest(newer, m);
  ASSERT_TRUE(problem.has_value());
  EXPECT_NE(problem->find("is newer than this dorsa reads"), std::string::npos) << *problem;
}

TEST(Manifest, ANewerDorsasSessionFolderIsRefusedByTheReaderNamingTheFile) {
  TempDir tmp;
  const fs::path folder = recorded_session(tmp.path());
  std::ifstream in{folder / "manifest.json"};
  json newer = json::parse(in);
  in.close();
  newer["format_version"] = kManifestFormatVersion + 1;
  std::ofstream{folder / "manifest.json", std::ios::trunc} << newer.dump(2);
  Session session;
  const Status s = Session::open(folder, session);
  EXPECT_NE(s.error.find((folder / "manifest.json").string()), std::string::npos) << s.error;
  EXPECT_NE(s.error.find("newer than this dorsa reads"), std::string::npos) << s.error;
}

TEST(Manifest, KeysThisVersionDoesNotKnowAreKeptWhenItIsRewritten) {
  TempDir tmp;
  json with_extra = recorded_manifest(tmp.path());
  with_extra["site"] = {{"ward", "B2"}};
  Manifest m;
  ASSERT_FALSE(parse_manifest(with_extra, m).has_value());
  EXPECT_EQ(m.extra["site"]["ward"], "B2");
  EXPECT_EQ(to_json(m), with_extra);
}

TEST(Manifest, FiguresAreReadByTheirReportKeyAndMissingOnesAreNotZero) {
  const json metrics{{"duration_s", 12.5}, {"rms_error_deg", nullptr}};
  EXPECT_EQ(figure(metrics, "duration_s"), 12.5);
  EXPECT_EQ(figure(metrics, "rms_error_deg"), std::nullopt);
  EXPECT_EQ(figure(metrics, "max_abs_error_deg"), std::nullopt);
  EXPECT_EQ(figure(json(nullptr), "duration_s"), std::nullopt);
}

}  // namespace
}  // namespace dorsa::sessions
