// The patient registry, the clinical report and progress end to end: the real dorsa binary as a
// process, real files under a DORSA_HOME of the test's, concurrent editors as real processes, and
// the HTML rendered by headless Chromium (--dump-dom for the figures, a screenshot to look at).
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>

#include "dsl/dsl.hpp"
#include "sessions/columns.hpp"
#include "sessions/recorder.hpp"
#include "tests/support/process.hpp"

namespace dorsa {
namespace {

namespace fs = std::filesystem;
using testing::Process;
using testing::ProcessResult;
using testing::run_process;

constexpr const char* kScript =
    "therapy \"Report test\"\n"
    "repeat 2 {\n"
    "  flexion 30 deg in 10 s\n"
    "  hold 1 s\n"
    "  neutral in 10 s\n"
    "}\n";

std::string find_program(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  std::size_t at = 0;
  while (at <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', at), dirs.size());
    const fs::path candidate = fs::path{dirs.substr(at, end - at)} / name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
    at = end + 1;
  }
  return {};
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

unsigned mode_of(const fs::path& path) {
  struct stat st {};
  ::stat(path.c_str(), &st);
  return st.st_mode & 07777;
}

/// The text of the element with data-key="KEY" (the first one), tags stripped.
std::string keyed(const std::string& html, const std::string& key) {
  const std::string marker = "data-key=\"" + key + "\"";
  const std::size_t at = html.find(marker);
  if (at == std::string::npos) return "<no " + key + ">";
  const std::size_t open = html.find('>', at);
  std::string out;
  int depth = 0;
  for (std::size_t i = open + 1; i < html.size(); ++i) {
    if (html[i] == '<') {
      if (html.compare(i, 2, "</") == 0 && depth == 0) break;
      depth += html.compare(i, 2, "</") == 0 ? -1 : 1;
      i = html.find('>', i);
      continue;
    }
    out += html[i];
  }
  return out;
}

class PatientsAndReports : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("dorsa-reports-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "home");
    home_ = dir_ / "home";
  }
  void TearDown() override { fs::remove_all(dir_); }

  ProcessResult dorsa(std::vector<std::string> args, std::vector<std::string> env = {},
                      const std::string& run = "run") const {
    args.insert(args.begin(), DORSA_EXECUTABLE);
    env.push_back("DORSA_HOME=" + home_.string());
    const fs::path out = dir_ / run;
    fs::create_directories(out);
    return run_process(std::move(args), out, env, dir_);
  }

  fs::path editor(const std::string& name, const std::string& body) const {
    const fs::path path = dir_ / name;
    std::ofstream(path) << "#!/bin/sh\n" << body << "\n";
    fs::permissions(path, fs::perms::owner_all);
    return path;
  }

  /// A session of kScript recorded with the real recorder: the plan as checked, the patient's
  /// trunk at 90 % of it in the first repetition (0–21 s) and 80 % in the second (27.0° and 24.0°),
  /// pad 3 peaking at 42.5 N at 4.5 s, one force hold from 4.4 s to 4.9 s.
  fs::path known_session(std::size_t ticks, sessions::Outcome outcome,
                         const std::string& patient = "p0042") const {
    Result<Plan> checked = dsl::check_script(kScript, "report-test.dorsa");
    EXPECT_TRUE(checked.ok());
    if (!checked.ok()) return {};
    const Plan plan = *checked.value;
    sessions::SessionInfo info;
    info.software_version = "test";
    info.therapy = plan.name;
    info.script_path = "report-test.dorsa";
    info.script_text = kScript;
    info.patient_id = patient;
    info.plant = "sim";
    info.plant_model = "medium";
    info.controller = "twisting";
    info.seed = 1;
    sessions::RecorderOptions options;
    options.ring_records = ticks + 1;
    std::unique_ptr<sessions::SessionRecorder> recorder;
    const sessions::Status created = sessions::SessionRecorder::create(
        home_ / "sessions", info, sessions::standard_columns({true}), options, recorder);
    EXPECT_TRUE(created.ok()) << created.error;
    if (!created.ok()) return {};
    sessions::Record r = recorder->make_record();
    const auto ids = sessions::StandardColumnIds::resolve(recorder->schema());
    for (std::size_t k = 0; k < ticks; ++k) {
      const double t = 0.01 * static_cast<double>(k);
      std::size_t seg = 0;
      while (seg + 1 < plan.segments.size() && t >= plan.segments[seg].end_s())
        ++seg;
      const Segment& s = plan.segments[seg];
      const double u = std::clamp((t - s.start_s) / s.duration_s, 0.0, 1.0);
      const double flexion = s.from.flexion_deg + u * (s.to.flexion_deg - s.from.flexion_deg);
      for (std::size_t c = 0; c < recorder->schema().size(); ++c)
        r.set(c, 0.0);
      r.set(*ids.t_s, t);
      r.set(*ids.segment, static_cast<double>(seg));
      r.set(*ids.hold, s.kind == SegmentKind::hold ? 1 : 0);
      r.set(*ids.plan_deg[0], flexion);
      r.set(*ids.trunk_deg[0], (t < 21.0 ? 0.9 : 0.8) * flexion);
      r.set(*ids.pad_N[2], std::max(0.0, 42.5 - 10.0 * std::abs(t - 4.5)));
      r.set(*ids.pad_N[0], 8.0);
      recorder->push(r);
    }
    if (ticks > 490) {
      recorder->event(4.4, "force_hold", "pad 3 (abdomen left) at 41.5 N, limit 40 N");
      recorder->event(4.9, "force_release", "pad forces back within limits");
      // The eq. 5 figures as app/session_sink.cpp writes them: flexion identified, the others
      // with their reasons.
      recorder->event(
          4.95, "stiffness_identified", "flexion 0.221 N·m/deg, side_flexion none, rotation none",
          R"({"flexion": 0.2209, "side_flexion": null, "rotation": null, "unit": "N·m/deg",
              "reasons": {"side_flexion": "not excited: side_flexion spanned 0.0 deg",
                          "rotation": "not excited: rotation spanned 0.0 deg"},
              "damping_N_m_s_per_deg": {"flexion": 0.0066, "side_flexion": null,
                                        "rotation": null}})");
    }
    const sessions::Status finished = recorder->finish(sessions::SessionEnd{outcome});
    EXPECT_TRUE(finished.ok()) << finished.error;
    return recorder->folder();
  }

  /// Headless Chromium as the issue gives it; empty when it is not installed.
  ProcessResult chromium(std::vector<std::string> args, const std::string& run) const {
    const std::string program = find_program("chromium");
    if (program.empty()) return {-1, "", "no chromium"};
    const fs::path profile = dir_ / ("profile-" + run);
    fs::create_directories(profile);
    std::vector<std::string> argv{program,
                                  "--headless",
                                  "--no-sandbox",
                                  "--disable-gpu",
                                  "--disable-background-networking",
                                  "--disable-component-update",
                                  "--disable-sync",
                                  "--no-first-run",
                                  "--user-data-dir=" + profile.string()};
    argv.insert(argv.end(), args.begin(), args.end());
    const fs::path out = dir_ / run;
    fs::create_directories(out);
    return run_process(argv, out, {}, dir_);
  }

  fs::path dir_, home_;
};

TEST_F(PatientsAndReports, HostileIdsAreRefusedWithAReasonAndNothingIsWritten) {
  const std::vector<std::pair<std::string, std::string>> hostile{
      {"..", "`..`"},
      {"../../etc/passwd", "`/`"},
      {"a\\b", "`\\`"},
      {".hidden", "`.`"},
      {"--", "`-`"},
      {"-x", "`-`"},
      {std::string(65, 'x'), "at most 64"},
      {"line\nbreak", "control character"},
      {"bell\x07", "control character"},
      {"\xe2\x80\xae"
       "evil",
       "non-ASCII"}};
  for (const auto& [id, why] : hostile) {
    const ProcessResult r = dorsa({"patient", "add", "--name", "X", "--", id});
    EXPECT_EQ(r.status, 1) << id << ": " << r.err;
    EXPECT_NE(r.err.find(why), std::string::npos) << id << ": " << r.err;
  }
  std::size_t files = 0;
  std::error_code ec;
  for (fs::recursive_directory_iterator it{home_, ec}, end; !ec && it != end; it.increment(ec))
    files += it->is_regular_file() && it->path().extension() == ".toml" ? 1 : 0;
  EXPECT_EQ(files, 0u);
  EXPECT_FALSE(fs::exists(dir_ / "etc"));

  ASSERT_EQ(dorsa({"patient", "add", "P7", "--name", "Seven"}).status, 0);
  const ProcessResult dup = dorsa({"patient", "add", "p7", "--name", "Other"});
  EXPECT_EQ(dup.status, 1);
  EXPECT_NE(dup.err.find("differs only by case"), std::string::npos) << dup.err;
}

TEST_F(PatientsAndReports, AddShowListArchiveAndPatientById) {
  const fs::path from = dir_ / "limits.toml";
  std::ofstream(from) << "id = \"old\"\nspeed_limit_deg_s = 5\n[maxima]\nflexion_deg = 20\n";
  ProcessResult r = dorsa({"patient", "add", "p0042", "--name", "Ana Example", "--born", "1961",
                           "--notes", "LBP \"week\" 2", "--from", from.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path file = home_ / "patients" / "p0042.toml";
  EXPECT_EQ(mode_of(file), 0600u);
  EXPECT_EQ(mode_of(home_ / "patients"), 0700u);
  const std::string text = slurp(file);
  EXPECT_NE(text.find("born_year = 1961"), std::string::npos) << text;
  EXPECT_NE(text.find("flexion_deg = 20"), std::string::npos) << text;
  EXPECT_EQ(text.find("\"old\""), std::string::npos) << text;

  r = dorsa({"patient", "show", "p0042"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("Ana Example"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Born      1961"), std::string::npos) << r.out;
  r = dorsa({"patient", "list", "--json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto listed = nlohmann::json::parse(r.out);
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0]["name"], "Ana Example");

  // --patient by id: the registry's limits apply (flexion 20° here).
  const fs::path script = dir_ / "deep.dorsa";
  std::ofstream(script) << "flexion 30 deg in 10 s\nneutral in 10 s\n";
  r = dorsa({"check", script.string(), "--patient", "p0042"});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("p0042.toml"), std::string::npos) << r.err;
  r = dorsa({"check", script.string(), "--patient", "nobody"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no patient 'nobody'"), std::string::npos) << r.err;

  ASSERT_EQ(dorsa({"patient", "archive", "p0042"}).status, 0);
  r = dorsa({"check", script.string(), "--patient", "p0042"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("archived"), std::string::npos) << r.err;
  r = dorsa({"patient", "list"});
  EXPECT_NE(r.out.find("archived"), std::string::npos) << r.out;
}

TEST_F(PatientsAndReports, ConcurrentEditsLoseNoWrite) {
  ASSERT_EQ(dorsa({"patient", "add", "p1", "--name", "One"}).status, 0);
  // Each editor reads the file, thinks a while, and writes back its own line: without the lock
  // the last to save would drop the others' lines.
  const fs::path slow = editor("slow-editor",
                               "text=$(cat \"$1\")\nsleep 0.4\n"
                               "printf '%s\\n# edited by %s\\n' \"$text\" \"$TAG\" > \"$1\"");
  std::vector<std::unique_ptr<Process>> editors;
  for (const std::string tag : {"A", "B", "C", "D"}) {
    const fs::path out = dir_ / ("edit-" + tag);
    fs::create_directories(out);
    editors.push_back(std::make_unique<Process>(
        std::vector<std::string>{DORSA_EXECUTABLE, "patient", "edit", "p1"}, out,
        std::vector<std::string>{"DORSA_HOME=" + home_.string(), "EDITOR=" + slow.string(),
                                 "VISUAL=", "TAG=" + tag},
        dir_));
  }
  for (auto& e : editors)
    EXPECT_EQ(e->wait(), 0) << e->err();
  const std::string text = slurp(home_ / "patients" / "p1.toml");
  for (const std::string tag : {"A", "B", "C", "D"})
    EXPECT_NE(text.find("# edited by " + tag), std::string::npos) << text;
  EXPECT_EQ(mode_of(home_ / "patients" / "p1.toml"), 0600u);
}

TEST_F(PatientsAndReports, AnInvalidEditKeepsTheOldFile) {
  ASSERT_EQ(dorsa({"patient", "add", "p2", "--name", "Two"}).status, 0);
  const fs::path file = home_ / "patients" / "p2.toml";
  const std::string before = slurp(file);
  const fs::path bad = editor("bad-editor", "echo 'speed_limit_deg_s = 99' >> \"$1\"");
  ProcessResult r = dorsa({"patient", "edit", "p2"}, {"EDITOR=" + bad.string(), "VISUAL="});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("`speed_limit_deg_s` = 99 deg/s is outside"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("is unchanged"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(file), before);
  const fs::path renamed = editor("id-editor", "sed -i 's/^id = .*/id = \"p3\"/' \"$1\"");
  r = dorsa({"patient", "edit", "p2"}, {"EDITOR=" + renamed.string(), "VISUAL="});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("cannot change"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(file), before);
  const fs::path good = editor("good-editor", "echo 'force_limit_N = 30' >> \"$1\"");
  r = dorsa({"patient", "edit", "p2"}, {"EDITOR=" + good.string(), "VISUAL="});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(slurp(file).find("force_limit_N = 30"), std::string::npos);
}

TEST_F(PatientsAndReports, HtmlReportOfAKnownSessionRendersItsFigures) {
  ASSERT_EQ(dorsa({"patient", "add", "p0042", "--name", "Ana Example", "--born", "1961"}).status,
            0);
  const fs::path session = known_session(4200, sessions::Outcome::completed);
  const fs::path html = dir_ / "report.html";
  const fs::path pdf = dir_ / "report.pdf";
  const ProcessResult r =
      dorsa({"report", session.string(), "--html", html.string(), "--pdf", pdf.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(mode_of(html), 0600u);
  const std::string page = slurp(html);
  EXPECT_EQ(keyed(page, "planned-flexion"), "30.0");
  EXPECT_EQ(keyed(page, "reached-flexion"), "27.0");
  EXPECT_EQ(keyed(page, "reps-0"), "2 / 2");
  EXPECT_EQ(keyed(page, "best-0"), "27.0");
  EXPECT_EQ(keyed(page, "force-3"), "42.5");
  EXPECT_EQ(keyed(page, "force-holds"), "1");
  EXPECT_NE(keyed(page, "patient").find("Ana Example"), std::string::npos);
  EXPECT_EQ(keyed(page, "outcome"), "completed");
  EXPECT_NE(page.find("Reached per repetition"), std::string::npos);
  EXPECT_NE(page.find("27.0, 24.0"), std::string::npos);
  EXPECT_NE(page.find("Paused: a pad pressed harder than its limit"), std::string::npos);
  EXPECT_EQ(keyed(page, "stiffness-flexion"), "0.221");
  EXPECT_EQ(keyed(page, "stiffness-rotation"), "n/a");
  EXPECT_NE(page.find("not excited: rotation spanned 0.0 deg"), std::string::npos);
  for (const std::string raw : {"{&quot;", "{\"rotation", "{\"flexion", "\"reasons\""})
    EXPECT_EQ(page.find(raw), std::string::npos) << "raw JSON on a clinician's page: " << raw;
  // Self-contained: inline SVG plots drawn by gnuplot, nothing to fetch.
  EXPECT_GE(std::count(page.begin(), page.end(), '<'), 100);
  EXPECT_NE(page.find("<svg"), std::string::npos);
  EXPECT_NE(page.find("Gnuplot"), std::string::npos);
  // (xmlns="http://www.w3.org/…" names a namespace; it is never fetched.)
  for (const std::string fetch :
       {"href=\"http", "xlink:href=\"http", "src=", "<link", "<script", "url(http", "@import"})
    EXPECT_EQ(page.find(fetch), std::string::npos) << fetch;
  // The clinician's figures come before the engineer's.
  EXPECT_LT(page.find("Range of motion"), page.find("For the engineer"));

  // The text report: the same clinical summary first.
  const ProcessResult text = dorsa({"report", session.string()});
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_LT(text.out.find("Range of motion"), text.out.find("RMS error"));
  EXPECT_NE(text.out.find("2/2  27.0 24.0"), std::string::npos) << text.out;

  // The PDF printed by Chromium.
  const std::string pdf_bytes = slurp(pdf);
  ASSERT_GE(pdf_bytes.size(), 1000u);
  EXPECT_EQ(pdf_bytes.substr(0, 5), "%PDF-");
  EXPECT_EQ(mode_of(pdf), 0600u);
  // Read back by poppler as a person's viewer would: A4 pages, the figures in its text, and the
  // first page rendered to a picture to look at (kept in the build folder).
  const ProcessResult info = run_process({find_program("pdfinfo"), pdf.string()}, dir_);
  ASSERT_EQ(info.status, 0) << info.err << " (pdfinfo: Debian package poppler-utils)";
  EXPECT_NE(info.out.find("(A4)"), std::string::npos) << info.out;
  const ProcessResult words =
      run_process({find_program("pdftotext"), "-layout", pdf.string(), "-"}, dir_);
  ASSERT_EQ(words.status, 0) << words.err;
  EXPECT_NE(words.out.find("Ana Example"), std::string::npos) << words.out;
  EXPECT_NE(words.out.find("Range of motion"), std::string::npos);
  EXPECT_NE(words.out.find("27.0, 24.0"), std::string::npos);
  EXPECT_NE(words.out.find("42.5"), std::string::npos);
  EXPECT_LT(words.out.find("Range of motion"), words.out.find("For the engineer"));
  const fs::path page_png = fs::path{DORSA_BINARY_DIR} / "report-pdf";
  const ProcessResult rendered = run_process({find_program("pdftoppm"), "-png", "-r", "60", "-f",
                                              "1", "-l", "1", pdf.string(), page_png.string()},
                                             dir_);
  ASSERT_EQ(rendered.status, 0) << rendered.err;
  EXPECT_GT(fs::file_size(page_png.string() + "-1.png"), 10000u);

  if (find_program("chromium").empty())
    GTEST_SKIP() << "chromium is not installed (Debian package chromium): the page was checked "
                    "as text only";
  const ProcessResult dom = chromium({"--dump-dom", "file://" + html.string()}, "dom");
  ASSERT_EQ(dom.status, 0) << dom.err;
  EXPECT_EQ(keyed(dom.out, "reached-flexion"), "27.0");
  EXPECT_EQ(keyed(dom.out, "reps-0"), "2 / 2");
  EXPECT_EQ(keyed(dom.out, "force-3"), "42.5");
  EXPECT_EQ(keyed(dom.out, "stiffness-flexion"), "0.221");
  EXPECT_NE(dom.out.find("<svg"), std::string::npos);
  // A screenshot for a person to look at (kept in the build folder).
  const fs::path shot = fs::path{DORSA_BINARY_DIR} / "report-screenshot.png";
  const ProcessResult png = chromium(
      {"--screenshot=" + shot.string(), "--window-size=1100,2600", "file://" + html.string()},
      "shot");
  ASSERT_EQ(png.status, 0) << png.err;
  EXPECT_GT(fs::file_size(shot), 20000u);
}

TEST_F(PatientsAndReports, ProgressShowsEverySessionStoppedOrNot) {
  ASSERT_EQ(dorsa({"patient", "add", "p0042", "--name", "Ana Example"}).status, 0);
  known_session(4200, sessions::Outcome::completed);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // distinct start seconds
  known_session(1200, sessions::Outcome::stopped);  // through the first flexion and its hold
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  known_session(1500, sessions::Outcome::safety_stop);
  known_session(500, sessions::Outcome::completed, "someone-else");
  ProcessResult r = dorsa({"progress", "p0042", "--json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["sessions"].size(), 3u) << r.out;
  EXPECT_EQ(j["name"], "Ana Example");
  EXPECT_EQ(j["sessions"][0]["outcome"], "completed");
  EXPECT_EQ(j["sessions"][1]["outcome"], "stopped");
  EXPECT_EQ(j["sessions"][2]["outcome"], "safety_stop");
  EXPECT_NEAR(j["sessions"][0]["range_of_motion"]["flexion"]["achieved_deg"].get<double>(), 27.0,
              1e-3);
  EXPECT_NEAR(j["sessions"][1]["range_of_motion"]["flexion"]["achieved_deg"].get<double>(), 27.0,
              1e-3);
  EXPECT_NEAR(j["sessions"][0]["max_force_N"].get<double>(), 42.5, 1e-3);
  EXPECT_EQ(j["sessions"][0]["force_holds"], 1);
  EXPECT_EQ(j["sessions"][1]["force_holds"], 1);

  r = dorsa({"progress", "p0042"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("stopped"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("safety_stop"), std::string::npos) << r.out;

  const fs::path html = dir_ / "progress.html";
  r = dorsa({"progress", "p0042", "--html", html.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string page = slurp(html);
  EXPECT_EQ(keyed(page, "outcome-2"), "stopped");
  EXPECT_EQ(keyed(page, "reached-1-flexion"), "27.0");
  EXPECT_EQ(keyed(page, "force-1"), "42.5");
  EXPECT_NE(page.find("<svg"), std::string::npos);

  r = dorsa({"progress", "nobody"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no patient 'nobody'"), std::string::npos) << r.err;

  if (find_program("chromium").empty())
    GTEST_SKIP() << "chromium is not installed (Debian package chromium)";
  const ProcessResult dom = chromium({"--dump-dom", "file://" + html.string()}, "dom");
  ASSERT_EQ(dom.status, 0) << dom.err;
  EXPECT_EQ(keyed(dom.out, "outcome-3"), "safety_stop");
  const fs::path shot = fs::path{DORSA_BINARY_DIR} / "progress-screenshot.png";
  ASSERT_EQ(chromium({"--screenshot=" + shot.string(), "--window-size=1100,1800",
                      "file://" + html.string()},
                     "shot")
                .status,
            0);
}

}  // namespace
}  // namespace dorsa
