// The real console in a real terminal: tmux runs `dorsa console`, send-keys types, capture-pane
// reads the screen, as a physiotherapist would use it. Therapies are short and paced in real
// time (the console always is), so each test takes seconds.
#include <charconv>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/process.hpp"

namespace dorsa {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::run_process;

/// One tmux server of the test's own (its own socket), one session, one pane running the console.
class Tmux {
 public:
  Tmux(fs::path dir, std::string socket) : dir_(std::move(dir)), socket_(std::move(socket)) {}
  ~Tmux() { tmux({"kill-server"}); }

  /// Starts `command` (a shell line) at width × height, with `environment` set for it.
  void start(const std::string& command, int width, int height) {
    tmux({"-f", "/dev/null", "new-session", "-d", "-s", "console", "-x", std::to_string(width),
          "-y", std::to_string(height), command});
    tmux({"set-option", "-t", "console", "remain-on-exit", "off"});
  }
  std::string screen() const { return tmux({"capture-pane", "-p", "-t", "console"}).out; }
  void keys(const std::vector<std::string>& keys) const {
    std::vector<std::string> args{"send-keys", "-t", "console"};
    args.insert(args.end(), keys.begin(), keys.end());
    tmux(args);
  }
  void resize(int width, int height) const {
    tmux({"resize-window", "-t", "console", "-x", std::to_string(width), "-y",
          std::to_string(height)});
  }
  int pane_pid() const {
    const std::string out = tmux({"display-message", "-p", "-t", "console", "#{pane_pid}"}).out;
    // While the pane goes, tmux may answer with nothing or with words: only a number is a pid.
    int pid = -1;
    const auto [end, error] = std::from_chars(out.data(), out.data() + out.size(), pid);
    return error == std::errc{} && pid > 0 ? pid : -1;
  }
  void kill_session() const { tmux({"kill-session", "-t", "console"}); }

  /// Waits until the screen matches; the last screen is kept for the failure message.
  bool wait_for(const std::string& pattern, std::chrono::milliseconds timeout = 15s) {
    const std::regex re(pattern);
    const auto until = std::chrono::steady_clock::now() + timeout;
    do {
      last_ = screen();
      if (std::regex_search(last_, re)) return true;
      std::this_thread::sleep_for(50ms);
    } while (std::chrono::steady_clock::now() < until);
    return false;
  }
  const std::string& last() const { return last_; }

 private:
  testing::ProcessResult tmux(std::vector<std::string> args) const {
    args.insert(args.begin(), {"/usr/bin/tmux", "-u", "-L", socket_});
    return run_process(args, dir_ / "tmux-io");
  }
  fs::path dir_;
  std::string socket_;
  std::string last_;
};

class Console : public ::testing::Test {
 protected:
  void SetUp() override {
    name_ = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = fs::temp_directory_path() /
           ("dorsa-console-test-" + std::to_string(::getpid()) + "-" + name_);
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "tmux-io");
    fs::create_directories(dir_ / "therapies");
    sessions_ = dir_ / "sessions";
    tmux_ = std::make_unique<Tmux>(dir_, "dorsa-" + std::to_string(::getpid()) + "-" + name_);
  }
  void TearDown() override {
    tmux_.reset();
    master_.reset();
    if (!HasFailure()) fs::remove_all(dir_);
  }

  /// `dorsa master-sim` on a pseudo-terminal of its own (the emulated orthosis's master), with
  /// extra options (its faults); waits for its link.
  void start_master(const std::vector<std::string>& extra = {}) {
    link_ = dir_ / "ttyDORSA";
    fs::create_directories(dir_ / "master");
    std::vector<std::string> argv{DORSA_EXECUTABLE, "master-sim", "--link", link_.string(),
                                  "--body",         "medium",     "--seed", "3"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    master_ = std::make_unique<testing::Process>(
        argv, dir_ / "master",
        std::vector<std::string>{"DORSA_MODELS=" + std::string(DORSA_SOURCE_DIR) + "/models"});
    ASSERT_TRUE(master_->wait_for_output("listening", 20s)) << master_->out() << master_->err();
    ASSERT_TRUE(fs::is_symlink(link_));
  }
  /// Ends the emulator as an operator would (SIGTERM): it leaves cleanly and takes its link.
  void stop_master() {
    master_->signal(SIGTERM);
    EXPECT_EQ(master_->wait(), 0) << master_->err();
    EXPECT_FALSE(fs::exists(fs::symlink_status(link_))) << "the link outlived master-sim";
  }

  fs::path therapy(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / "therapies" / name;
    std::ofstream(path) << text;
    return path;
  }
  /// A therapy of 4·n + 2 s: n/2 times "flexion 10 deg in 4 s / neutral in 4 s", then a hold.
  fs::path short_therapy(int moves) {
    std::ostringstream text;
    text << "therapy \"console test\"\n";
    for (int i = 0; i < moves; ++i)
      text << (i % 2 == 0 ? "flexion 10 deg in 4 s\n" : "neutral in 4 s\n");
    text << "hold 2 s\n";
    return therapy("short.dorsa", text.str());
  }

  /// The shell line tmux runs: the console with its environment, exec'd so the pane's pid is it.
  std::string console(const std::string& args, const std::string& environment = "LANG=C.UTF-8") {
    return "exec env " + environment + " DORSA_MODELS=" + std::string(DORSA_SOURCE_DIR) +
           "/models " + DORSA_EXECUTABLE + " console --sessions " + sessions_.string() +
           " --therapies " + (dir_ / "therapies").string() + " " + args + " 2>" +
           (dir_ / "console.err").string();
  }

  std::vector<fs::path> session_folders() const {
    std::vector<fs::path> out;
    if (!fs::exists(sessions_)) return out;
    for (const auto& patient : fs::directory_iterator(sessions_))
      for (const auto& s : fs::directory_iterator(patient.path()))
        out.push_back(s.path());
    return out;
  }
  static nlohmann::json json_file(const fs::path& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in, nullptr, false);
  }
  static std::vector<std::string> event_kinds(const fs::path& folder) {
    std::vector<std::string> kinds;
    std::ifstream in(folder / "events.jsonl");
    for (std::string line; std::getline(in, line);)
      kinds.push_back(nlohmann::json::parse(line, nullptr, false).value("kind", ""));
    return kinds;
  }
  static bool has(const std::vector<std::string>& v, const std::string& s) {
    return std::find(v.begin(), v.end(), s) != v.end();
  }
  nlohmann::json report(const fs::path& folder) const {
    const auto r =
        run_process({DORSA_EXECUTABLE, "report", folder.string(), "--json"}, dir_ / "tmux-io");
    return nlohmann::json::parse(r.out, nullptr, false);
  }
  /// Waits until the session's manifest says it ended (its writer closed it).
  bool wait_closed(const fs::path& folder, std::chrono::milliseconds timeout = 20s) const {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      const nlohmann::json m = json_file(folder / "manifest.json");
      if (m.is_object() && m.value("outcome", "running") != "running") return true;
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }
  static std::string clock_of(const std::string& screen) {  // "t 0:03  left 0:21"
    std::smatch m;
    return std::regex_search(screen, m, std::regex(R"(t (\d+:\d\d)  left (\d+:\d\d))")) ? m[0].str()
                                                                                        : "";
  }
  static std::string joints_of(const std::string& screen) {  // the rows of the joint table
    std::string out;
    std::istringstream in(screen);
    for (std::string line; std::getline(in, line);)
      if (line.rfind("t11", 0) == 0 || line.rfind("t12", 0) == 0 || line.rfind("t13", 0) == 0)
        out += line;
    return out;
  }

  std::string name_;
  fs::path dir_, sessions_, link_;
  std::unique_ptr<Tmux> tmux_;
  std::unique_ptr<testing::Process> master_;
};

TEST_F(Console, At80x24ATherapyRunsPausesResumesAndEmergencyStopsAndTheSessionSaysSo) {
  const fs::path script = short_therapy(6);  // 26 s
  tmux_->start(console(script.string() + " --sim --body medium"), 80, 24);
  ASSERT_TRUE(tmux_->wait_for("Enter starts the therapy")) << tmux_->last();
  EXPECT_NE(tmux_->last().find("EMERGENCY STOP"), std::string::npos);
  EXPECT_NE(tmux_->last().find("serial device: none given"), std::string::npos);  // said plainly
  tmux_->keys({"Enter"});
  ASSERT_TRUE(tmux_->wait_for(R"(● RUN .*t 0:01)")) << tmux_->last();
  const std::string first = tmux_->last();
  ASSERT_TRUE(tmux_->wait_for(R"(t 0:03)")) << tmux_->last();
  const std::string later = tmux_->last();
  EXPECT_NE(clock_of(first), clock_of(later));
  EXPECT_NE(joints_of(first), joints_of(later)) << first << later;  // the orthosis moves
  EXPECT_NE(later.find("e/Esc"), std::string::npos);
  EXPECT_NE(later.find("space"), std::string::npos);

  tmux_->keys({"Space"});
  ASSERT_TRUE(tmux_->wait_for(R"(● PAUSED)")) << tmux_->last();
  std::this_thread::sleep_for(1500ms);  // the pause ramps plan time to a halt within 1 s
  ASSERT_TRUE(tmux_->wait_for(R"(● PAUSED)"));
  const std::smatch::string_type left1 =
      clock_of(tmux_->last()).substr(clock_of(tmux_->last()).find("left"));
  std::this_thread::sleep_for(1200ms);
  ASSERT_TRUE(tmux_->wait_for(R"(● PAUSED)"));
  const std::string left2 = clock_of(tmux_->last()).substr(clock_of(tmux_->last()).find("left"));
  EXPECT_EQ(left1, left2) << "plan time went on while paused";
  tmux_->keys({"Space"});
  ASSERT_TRUE(tmux_->wait_for(R"(● RUN )")) << tmux_->last();
  // q asks first while a therapy runs; n stays, and the therapy goes on.
  tmux_->keys({"q"});
  ASSERT_TRUE(tmux_->wait_for("Leave the console\\?")) << tmux_->last();
  tmux_->keys({"n"});
  ASSERT_TRUE(tmux_->wait_for(R"(● RUN )")) << tmux_->last();
  EXPECT_EQ(tmux_->last().find("Leave the console?"), std::string::npos);
  // The emergency stop works inside the dialog too.
  tmux_->keys({"q"});
  ASSERT_TRUE(tmux_->wait_for("Leave the console\\?")) << tmux_->last();
  tmux_->keys({"Escape"});
  ASSERT_TRUE(tmux_->wait_for(R"(● STOPPED)")) << tmux_->last();
  ASSERT_TRUE(tmux_->wait_for(R"(session stopped: )")) << tmux_->last();
  EXPECT_NE(tmux_->last().find("emergency stop (category 0): drive cut"), std::string::npos)
      << tmux_->last();

  const std::vector<fs::path> folders = session_folders();
  ASSERT_EQ(folders.size(), 1u);
  const nlohmann::json manifest = json_file(folders[0] / "manifest.json");
  EXPECT_EQ(manifest.value("outcome", ""), "stopped");
  EXPECT_TRUE(manifest["summary"].value("emergency_stop", false));
  const auto kinds = event_kinds(folders[0]);
  EXPECT_TRUE(has(kinds, "pause") && has(kinds, "resume") && has(kinds, "emergency_stop"));
  tmux_->keys({"q"});  // nothing runs now: it leaves without asking
}

TEST_F(Console, AtALargeSizeItUsesTheRoomAndSurvivesResizingMidSession) {
  const fs::path script = short_therapy(2);  // 10 s
  tmux_->start(console(script.string() + " --sim", "LANG=C.UTF-8 NO_COLOR=1"), 200, 60);
  ASSERT_TRUE(tmux_->wait_for("Enter starts the therapy")) << tmux_->last();
  tmux_->keys({"Enter"});
  ASSERT_TRUE(tmux_->wait_for(R"(● RUN )")) << tmux_->last();
  // One joint a line, with their full names, when there is room.
  EXPECT_NE(tmux_->last().find("theta11"), std::string::npos) << tmux_->last();
  EXPECT_NE(tmux_->last().find("alpha5"), std::string::npos);
  tmux_->resize(80, 24);
  ASSERT_TRUE(tmux_->wait_for(R"(t11 )")) << tmux_->last();
  tmux_->resize(60, 20);
  ASSERT_TRUE(tmux_->wait_for("The terminal is too small: 60x20")) << tmux_->last();
  EXPECT_NE(tmux_->last().find("emergency stop"), std::string::npos);
  tmux_->resize(120, 40);
  ASSERT_TRUE(tmux_->wait_for(R"(session completed: )", 30s)) << tmux_->last();
  const std::vector<fs::path> folders = session_folders();
  ASSERT_EQ(folders.size(), 1u);
  EXPECT_EQ(json_file(folders[0] / "manifest.json").value("outcome", ""), "completed");
  tmux_->keys({"q"});
}

TEST_F(Console, WithoutAUtf8LocaleEverythingIsAscii) {
  short_therapy(2);
  tmux_->start(console("", "LANG=C LC_ALL=C"), 80, 24);
  ASSERT_TRUE(tmux_->wait_for("Patient profiles in")) << tmux_->last();
  tmux_->keys({"2"});
  ASSERT_TRUE(tmux_->wait_for("ok, 3 segments")) << tmux_->last();
  for (const char c : tmux_->last())
    EXPECT_LT(static_cast<unsigned char>(c), 0x80) << tmux_->last();
  EXPECT_NE(tmux_->last().find("flexion 0 -> 10 deg"), std::string::npos) << tmux_->last();
  tmux_->keys({"q"});
}

TEST_F(Console, AScriptWithAnErrorShowsItsDiagnosticInPlace) {
  therapy("a-bad.dorsa",
          "therapy \"bad\"\nflexion 40 deg in 16 s\nflexon 10 deg in 4 s\nneutral in 16 s\n");
  short_therapy(2);
  tmux_->start(console(""), 80, 24);
  ASSERT_TRUE(tmux_->wait_for("Patient profiles in")) << tmux_->last();
  tmux_->keys({"2"});
  ASSERT_TRUE(tmux_->wait_for(R"(a-bad\.dorsa:3:1: error: )")) << tmux_->last();
  EXPECT_NE(tmux_->last().find("flexon 10 deg in 4 s"), std::string::npos);
  EXPECT_TRUE(std::regex_search(tmux_->last(), std::regex(R"(\n *\^)"))) << tmux_->last();
  tmux_->keys({"Down"});  // the valid one: its plan preview
  ASSERT_TRUE(tmux_->wait_for(R"(short\.dorsa: ok, 3 segments)")) << tmux_->last();
  EXPECT_NE(tmux_->last().find("peak"), std::string::npos);
  tmux_->keys({"q"});
}

TEST_F(Console, ASessionsReviewShowsTheFiguresOfDorsaReport) {
  const fs::path script = short_therapy(2);
  const auto r = run_process(
      {DORSA_EXECUTABLE, "run", script.string(), "--sim", "--sessions", sessions_.string()},
      dir_ / "tmux-io", {"DORSA_MODELS=" + std::string(DORSA_SOURCE_DIR) + "/models"});
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path folder = testing::last_line(r.out);
  const nlohmann::json json = report(folder);
  ASSERT_TRUE(json.is_object());

  tmux_->start(console(""), 80, 24);
  ASSERT_TRUE(tmux_->wait_for("Patient profiles in")) << tmux_->last();
  tmux_->keys({"5"});
  ASSERT_TRUE(tmux_->wait_for("console test")) << tmux_->last();
  EXPECT_NE(tmux_->last().find("completed"), std::string::npos);
  tmux_->keys({"Enter"});
  ASSERT_TRUE(tmux_->wait_for("eq. 31 max, settled")) << tmux_->last();
  const std::string screen = tmux_->last();
  const auto shown = [&](const std::string& label) {
    std::smatch m;
    std::regex_search(screen, m, std::regex(label + R"( +(-?[0-9.]+))"));
    return m.size() > 1 ? m[1].str() : std::string("(not on screen)");
  };
  const auto fixed = [](double v, int digits) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(digits);
    s << v;
    return s.str();
  };
  EXPECT_EQ(shown("eq\\. 31 max, settled"), fixed(json["mse_eq31_max_settled"].get<double>(), 4))
      << screen;
  EXPECT_EQ(shown("RMS error, settled"), fixed(json["rms_error_deg"].get<double>(), 4)) << screen;
  EXPECT_EQ(shown("max error, settled"), fixed(json["max_abs_error_deg"].get<double>(), 4))
      << screen;
  EXPECT_EQ(shown("duration"), fixed(json["duration_s"].get<double>(), 2)) << screen;
  tmux_->keys({"Tab"});
  ASSERT_TRUE(tmux_->wait_for("RMS vel deg/s")) << tmux_->last();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(tmux_->last(), m, std::regex(R"(theta11 +([0-9.]+) +([0-9.]+))")));
  EXPECT_EQ(m[1].str(), fixed(json["joints"][0]["rms_error_deg"].get<double>(), 4));
  EXPECT_EQ(m[2].str(), fixed(json["joints"][0]["max_abs_error_deg"].get<double>(), 4));
  tmux_->keys({"Tab"});
  ASSERT_TRUE(tmux_->wait_for("max pad force")) << tmux_->last();
  tmux_->keys({"Tab"});
  ASSERT_TRUE(tmux_->wait_for("session_end")) << tmux_->last();
  tmux_->keys({"q"});
}

TEST_F(Console, ClosingTheTerminalMidTherapyStopsItSafelyAndRecordsWhy) {
  const fs::path script = short_therapy(8);  // 34 s: it is still moving when the terminal goes
  tmux_->start(console(script.string() + " --sim"), 80, 24);
  ASSERT_TRUE(tmux_->wait_for("Enter starts the therapy")) << tmux_->last();
  const int pid = tmux_->pane_pid();
  ASSERT_GT(pid, 0);
  tmux_->keys({"Enter"});
  ASSERT_TRUE(tmux_->wait_for(R"(● RUN .*t 0:02)")) << tmux_->last();
  tmux_->kill_session();  // the terminal closes: SIGHUP
  const auto until = std::chrono::steady_clock::now() + 20s;
  while (::kill(pid, 0) == 0 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(50ms);
  ASSERT_NE(::kill(pid, 0), 0) << "the console did not leave after its terminal closed";

  const std::vector<fs::path> folders = session_folders();
  ASSERT_EQ(folders.size(), 1u);
  ASSERT_TRUE(wait_closed(folders[0]));
  const nlohmann::json json = report(folders[0]);
  EXPECT_EQ(json.value("outcome", ""), "stopped");  // closed by its writer, not found dead
  EXPECT_FALSE(json["summary"].value("emergency_stop", true));  // a protective, controlled stop
  // Why it ended is the hangup, logged before the stop it caused, in the report's plain words.
  ASSERT_TRUE(json["end_reason"].is_object()) << json.dump(2);
  EXPECT_EQ(json["end_reason"].value("kind", ""), "hangup") << json["end_reason"];
  EXPECT_EQ(json["event_counts"].value("hangup", 0), 1) << json["event_counts"];
  const auto kinds = event_kinds(folders[0]);
  ASSERT_TRUE(has(kinds, "hangup") && has(kinds, "stop"));
  EXPECT_LT(std::find(kinds.begin(), kinds.end(), "hangup"),
            std::find(kinds.begin(), kinds.end(), "stop"));
  std::string words;
  for (const nlohmann::json& e : json["clinical"]["events"])
    if (e.value("kind", "") == "hangup") words = e.value("words", "");
  EXPECT_NE(words.find("the console's screen was closed"), std::string::npos)
      << json["clinical"]["events"].dump(2);
  EXPECT_LT(json["summary"].value("plan_time_s", 99.0), 10.0);  // it did not run on to the end
}

TEST_F(Console, DrawingFlatOutTheLoopKeepsItsTicks) {
  const fs::path script = short_therapy(2);  // 10 s
  const fs::path frames = dir_ / "frames.txt";
  tmux_->start(
      console(script.string() + " --sim --frame-wait-ms 0 --frame-times " + frames.string()), 120,
      40);
  ASSERT_TRUE(tmux_->wait_for("Enter starts the therapy")) << tmux_->last();
  tmux_->keys({"Enter"});
  ASSERT_TRUE(tmux_->wait_for(R"(session completed: )", 40s)) << tmux_->last();
  tmux_->keys({"q"});
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (!fs::exists(frames) && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(50ms);
  std::this_thread::sleep_for(200ms);

  // The baseline: the same therapy by `dorsa run --realtime`, no screen at all.
  const auto baseline =
      run_process({DORSA_EXECUTABLE, "run", script.string(), "--sim", "--realtime", "--sessions",
                   (dir_ / "baseline").string()},
                  dir_ / "tmux-io", {"DORSA_MODELS=" + std::string(DORSA_SOURCE_DIR) + "/models"});
  ASSERT_EQ(baseline.status, 0) << baseline.err;
  const nlohmann::json without =
      json_file(fs::path(testing::last_line(baseline.out)) / "manifest.json");
  const std::vector<fs::path> folders = session_folders();
  ASSERT_EQ(folders.size(), 1u);
  const nlohmann::json with = json_file(folders[0] / "manifest.json");
  const nlohmann::json& pace = with["summary"]["pace"];
  const nlohmann::json& base = without["summary"]["pace"];
  EXPECT_EQ(with["counts"].value("overruns", -1), 0);
  EXPECT_EQ(with["counts"].value("dropped_records", -1), 0);
  EXPECT_EQ(with["summary"].value("ticks", 0), without["summary"].value("ticks", 1));
  // Same tick timing: the wake-up lateness with the screen drawing flat out is within a
  // millisecond of the one without (both are tens of microseconds on an idle machine).
  EXPECT_NEAR(pace.value("mean_jitter_s", 1.0), base.value("mean_jitter_s", 0.0), 1e-3)
      << pace << base;
  EXPECT_LT(pace.value("max_work_s", 1.0), 0.01) << pace;

  std::ifstream in(frames);
  std::size_t n = 0;
  for (double ms; in >> ms;)
    ++n;
  EXPECT_GT(n, 10u * 12u) << "fewer than 10 frames a second";  // 12 s of session at least
  std::cout << "frames drawn: " << n << "; pace with the console " << pace << ", without " << base
            << '\n';
}

TEST_F(Console, OnTheDeviceTheRunScreenDrivesTheMasterAndTheSessionRecordsTheDevice) {
  const fs::path script = short_therapy(6);  // 26 s
  start_master();
  tmux_->start(console(script.string() + " --device " + link_.string()), 80, 24);
  ASSERT_TRUE(tmux_->wait_for(R"(\(x\) serial device, 115200 baud)")) << tmux_->last();
  EXPECT_NE(tmux_->last().find("ttyDORSA"), std::string::npos) << tmux_->last();
  tmux_->keys({"Enter"});
  ASSERT_TRUE(tmux_->wait_for(R"(● RUN .*t 0:01)")) << tmux_->last();
  const std::string first = tmux_->last();
  EXPECT_NE(first.find("every pad attached"), std::string::npos) << first;  // the master's pads
  ASSERT_TRUE(tmux_->wait_for(R"(t 0:03)")) << tmux_->last();
  const std::string later = tmux_->last();
  EXPECT_NE(clock_of(first), clock_of(later));
  EXPECT_NE(joints_of(first), joints_of(later)) << first << later;  // the master moves it
  EXPECT_TRUE(master_->wait_for_output("started: following the reference stream", 1s))
      << master_->out();

  tmux_->keys({"s"});  // a protective stop, as on the simulator
  ASSERT_TRUE(tmux_->wait_for(R"(session stopped: )")) << tmux_->last();
  EXPECT_TRUE(master_->wait_for_output("stop (category 1)", 2s)) << master_->out();
  const std::vector<fs::path> folders = session_folders();
  ASSERT_EQ(folders.size(), 1u);
  const nlohmann::json manifest = json_file(folders[0] / "manifest.json");
  EXPECT_EQ(manifest.value("outcome", ""), "stopped") << manifest.dump(2);
  EXPECT_EQ(manifest["plant"].value("kind", ""), "device");
  EXPECT_EQ(manifest["plant"].value("model", ""), "master firmware 1");
  const nlohmann::json& device = manifest["summary"]["device"];
  EXPECT_EQ(device.value("path", ""), link_.string());
  EXPECT_EQ(device.value("baud", 0), 115200);
  EXPECT_EQ(device.value("protocol_version", 0), 1);
  EXPECT_GT(device["link"].value("telemetry_frames", 0), 250) << device.dump();
  EXPECT_EQ(device["link"].value("crc_errors", -1), 0) << device.dump();
  EXPECT_FALSE(manifest["summary"].value("emergency_stop", true));
  const nlohmann::json json = report(folders[0]);
  EXPECT_EQ(json.value("outcome", ""), "stopped");
  ASSERT_TRUE(json["end_reason"].is_object()) << json.dump(2);
  EXPECT_EQ(json["end_reason"].value("kind", ""), "stop");

  // The port was let go: a second therapy on the same master connects again.
  tmux_->keys({"3"});
  ASSERT_TRUE(tmux_->wait_for("Enter starts the therapy")) << tmux_->last();
  tmux_->keys({"Enter"});
  ASSERT_TRUE(tmux_->wait_for(R"(● [A-Z]+ .*t 0:0)")) << tmux_->last();
  EXPECT_EQ(tmux_->last().find("busy"), std::string::npos) << tmux_->last();
  tmux_->keys({"e"});
  ASSERT_TRUE(tmux_->wait_for(R"(session [a-z_]+: )")) << tmux_->last();
  EXPECT_EQ(session_folders().size(), 2u);
  tmux_->keys({"q"});
  stop_master();
}

TEST_F(Console, TheMasterVanishingMidSessionEndsItAsLinkLostOnScreen) {
  const fs::path script = short_therapy(6);  // 26 s
  start_master({"--vanish-at", "2.5"});
  tmux_->start(console(script.string() + " --device " + link_.string()), 80, 24);
  ASSERT_TRUE(tmux_->wait_for("Enter starts the therapy")) << tmux_->last();
  tmux_->keys({"Enter"});
  ASSERT_TRUE(tmux_->wait_for(R"(● RUN .*t 0:01)")) << tmux_->last();
  ASSERT_TRUE(tmux_->wait_for(R"(session link_lost: )")) << tmux_->last();
  EXPECT_NE(tmux_->last().find("link_lost"), std::string::npos);
  EXPECT_NE(tmux_->last().find("STOPPED"), std::string::npos) << tmux_->last();
  EXPECT_EQ(master_->wait(), 0) << master_->err();  // it vanished as asked

  const std::vector<fs::path> folders = session_folders();
  ASSERT_EQ(folders.size(), 1u);
  const nlohmann::json json = report(folders[0]);
  EXPECT_EQ(json.value("outcome", ""), "link_lost") << json.dump(2);
  EXPECT_TRUE(has(event_kinds(folders[0]), "link_lost"));
  const nlohmann::json manifest = json_file(folders[0] / "manifest.json");
  EXPECT_EQ(manifest["counts"].value("dropped_records", -1), 0);
  EXPECT_GE(manifest["counts"].value("written_records", 0), 200);  // the 2.5 s before the loss
  EXPECT_LT(manifest["summary"].value("plan_time_s", 99.0), 4.0);
  tmux_->keys({"q"});  // nothing runs: it leaves without asking
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (tmux_->pane_pid() > 0 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(50ms);
  EXPECT_LE(tmux_->pane_pid(), 0) << "the console did not leave";
}

TEST_F(Console, ADeviceThatCannotBeOpenedIsSaidOnTheRunScreenAndNothingIsRecorded) {
  const fs::path script = short_therapy(2);
  tmux_->start(console(script.string() + " --device " + (dir_ / "no-such-tty").string()), 80, 24);
  ASSERT_TRUE(tmux_->wait_for("Enter starts the therapy")) << tmux_->last();
  tmux_->keys({"Enter"});
  ASSERT_TRUE(tmux_->wait_for("no such device")) << tmux_->last();  // wrapped to the screen
  EXPECT_NE(tmux_->last().find("dorsa:"), std::string::npos) << tmux_->last();
  EXPECT_NE(tmux_->last().find("Enter starts the therapy"), std::string::npos) << tmux_->last();
  EXPECT_TRUE(session_folders().empty()) << "nothing moved: nothing may be recorded";
  tmux_->keys({"Up"});  // the simulator instead: the same screen runs it
  tmux_->keys({"Enter"});
  ASSERT_TRUE(tmux_->wait_for(R"(● RUN )")) << tmux_->last();
  tmux_->keys({"e"});
  ASSERT_TRUE(tmux_->wait_for(R"(session stopped: )")) << tmux_->last();
  tmux_->keys({"q"});
}

TEST_F(Console, SOnTheLiveScreenIsAProtectiveStopAndTheReportSaysSo) {
  const fs::path script = short_therapy(6);  // 26 s
  tmux_->start(console(script.string() + " --sim"), 80, 24);
  ASSERT_TRUE(tmux_->wait_for("Enter starts the therapy")) << tmux_->last();
  tmux_->keys({"Enter"});
  ASSERT_TRUE(tmux_->wait_for(R"(● RUN .*t 0:01)")) << tmux_->last();
  tmux_->keys({"s"});
  ASSERT_TRUE(tmux_->wait_for(R"(\[protective stop\])")) << tmux_->last();
  ASSERT_TRUE(tmux_->wait_for(R"(session stopped: )")) << tmux_->last();
  EXPECT_NE(tmux_->last().find("r review it"), std::string::npos);  // the console stays open

  const std::vector<fs::path> folders = session_folders();
  ASSERT_EQ(folders.size(), 1u);
  const nlohmann::json json = report(folders[0]);
  ASSERT_TRUE(json.is_object());
  EXPECT_EQ(json.value("outcome", ""), "stopped");
  EXPECT_FALSE(json["summary"].value("emergency_stop", true));  // slowed to rest, then cut
  ASSERT_TRUE(json["end_reason"].is_object()) << json.dump(2);
  EXPECT_EQ(json["end_reason"].value("kind", ""), "stop");
  EXPECT_EQ(json["event_counts"].value("stop", 0), 1) << json["event_counts"];
  EXPECT_EQ(json["event_counts"].value("emergency_stop", -1), 0) << json["event_counts"];
  EXPECT_EQ(json["event_counts"].value("power_off", 0), 1) << json["event_counts"];
  EXPECT_LT(json["summary"].value("plan_time_s", 99.0), 6.0);  // it did not run on
  tmux_->keys({"q"});
}

TEST_F(Console, EOnTheLiveScreenIsAnEmergencyStopAndTheReportSaysSo) {
  const fs::path script = short_therapy(6);
  tmux_->start(console(script.string() + " --sim"), 80, 24);
  ASSERT_TRUE(tmux_->wait_for("Enter starts the therapy")) << tmux_->last();
  tmux_->keys({"Enter"});
  ASSERT_TRUE(tmux_->wait_for(R"(● RUN .*t 0:01)")) << tmux_->last();
  tmux_->keys({"e"});
  ASSERT_TRUE(tmux_->wait_for(R"(\[EMERGENCY STOP\])")) << tmux_->last();
  ASSERT_TRUE(tmux_->wait_for(R"(session stopped: )")) << tmux_->last();

  const std::vector<fs::path> folders = session_folders();
  ASSERT_EQ(folders.size(), 1u);
  const nlohmann::json json = report(folders[0]);
  ASSERT_TRUE(json.is_object());
  EXPECT_EQ(json.value("outcome", ""), "stopped");
  EXPECT_TRUE(json["summary"].value("emergency_stop", false));
  ASSERT_TRUE(json["end_reason"].is_object()) << json.dump(2);
  EXPECT_EQ(json["end_reason"].value("kind", ""), "emergency_stop");
  EXPECT_EQ(json["event_counts"].value("emergency_stop", 0), 1) << json["event_counts"];
  EXPECT_EQ(json["event_counts"].value("stop", -1), 0) << json["event_counts"];
  // Category 0: the drive is cut at the next tick, not after slowing down.
  ASSERT_TRUE(json["summary"]["stop_decided_s"].is_number()) << json["summary"];
  ASSERT_TRUE(json["summary"]["power_off_s"].is_number()) << json["summary"];
  EXPECT_LE(json["summary"]["power_off_s"].get<double>() -
                json["summary"]["stop_decided_s"].get<double>(),
            0.02)
      << json["summary"];
  tmux_->keys({"q"});
}

TEST_F(Console, EInsideTheQuitDialogOnAnotherScreenStopsAtOnceAndStaysOpen) {
  const fs::path script = short_therapy(6);
  tmux_->start(console(script.string() + " --sim"), 80, 24);
  ASSERT_TRUE(tmux_->wait_for("Enter starts the therapy")) << tmux_->last();
  tmux_->keys({"Enter"});
  ASSERT_TRUE(tmux_->wait_for(R"(● RUN .*t 0:01)")) << tmux_->last();
  tmux_->keys({"5"});  // the sessions screen, the therapy running on: its strip says so
  ASSERT_TRUE(tmux_->wait_for(R"(THERAPY run )")) << tmux_->last();
  tmux_->keys({"q"});
  ASSERT_TRUE(tmux_->wait_for("Leave the console\\?")) << tmux_->last();
  tmux_->keys({"e"});
  ASSERT_TRUE(tmux_->wait_for(R"(session stopped: )")) << tmux_->last();  // back on Live
  EXPECT_EQ(tmux_->last().find("Leave the console?"), std::string::npos) << tmux_->last();
  EXPECT_NE(tmux_->last().find("[EMERGENCY STOP]"), std::string::npos) << tmux_->last();

  const std::vector<fs::path> folders = session_folders();
  ASSERT_EQ(folders.size(), 1u);
  const nlohmann::json json = report(folders[0]);
  ASSERT_TRUE(json.is_object());
  EXPECT_EQ(json.value("outcome", ""), "stopped");
  EXPECT_TRUE(json["summary"].value("emergency_stop", false));
  ASSERT_TRUE(json["end_reason"].is_object()) << json.dump(2);
  EXPECT_EQ(json["end_reason"].value("kind", ""), "emergency_stop");
  // The e-stop did not leave: the console is still there, and now q leaves without asking.
  EXPECT_GT(tmux_->pane_pid(), 0);
  tmux_->keys({"q"});
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (tmux_->pane_pid() > 0 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(50ms);
  EXPECT_LE(tmux_->pane_pid(), 0) << "q did not leave once nothing ran";
}

TEST_F(Console, APatientGivenByRegistryIdIsSelectedInTheListNotAddedToIt) {
  // A registry of two patients ($DORSA_HOME/patients, as `dorsa patient add` makes it).
  const fs::path home = dir_ / "home";
  fs::create_directories(home / "patients");
  for (const char* id : {"p-0001", "p-0002"}) {
    const fs::path file = home / "patients" / (std::string(id) + ".toml");
    fs::copy_file(
        fs::path(DORSA_SOURCE_DIR) / "examples" / "patients" / (std::string(id) + ".toml"), file);
    fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write);
  }
  const fs::path script = short_therapy(2);
  tmux_->start(console(script.string() + " --sim --patient p-0002",
                       "LANG=C.UTF-8 DORSA_HOME=" + home.string()),
               80, 24);
  ASSERT_TRUE(tmux_->wait_for("Enter starts the therapy")) << tmux_->last();
  EXPECT_NE(tmux_->last().find("(p-0002)"), std::string::npos) << tmux_->last();
  tmux_->keys({"1"});
  ASSERT_TRUE(tmux_->wait_for("Patient profiles in ")) << tmux_->last();
  const std::string screen = tmux_->last();
  // The list: no profile, p-0001, p-0002, each once; p-0002 chosen.
  int rows = 0, chosen = 0;
  std::istringstream in(screen);
  for (std::string line; std::getline(in, line);) {
    if (std::regex_search(line, std::regex(R"(^ +(> )?p-0002 )"))) ++rows;
    if (std::regex_search(line, std::regex(R"(^ +> p-0002 )"))) ++chosen;
  }
  EXPECT_EQ(rows, 1) << screen;
  EXPECT_EQ(chosen, 1) << screen;
  EXPECT_EQ(screen.find("has errors"), std::string::npos) << screen;
  // Its profile, read from the registry's file.
  EXPECT_NE(screen.find("12 weeks after L4-L5 microdiscectomy (p-0002)"), std::string::npos)
      << screen;

  // The session it runs is the patient's.
  tmux_->keys({"3"});
  ASSERT_TRUE(tmux_->wait_for("Enter starts the therapy")) << tmux_->last();
  tmux_->keys({"Enter"});
  ASSERT_TRUE(tmux_->wait_for(R"(● RUN )")) << tmux_->last();
  tmux_->keys({"e"});
  ASSERT_TRUE(tmux_->wait_for(R"(session stopped: )")) << tmux_->last();
  const std::vector<fs::path> folders = session_folders();
  ASSERT_EQ(folders.size(), 1u);
  EXPECT_EQ(folders[0].parent_path().filename(), "p-0002");
  tmux_->keys({"q"});
}

TEST_F(Console, AnUnknownRegistryIdIsShownWithWhyAndCannotBeRun) {
  const fs::path home = dir_ / "home";
  fs::create_directories(home / "patients");
  const fs::path script = short_therapy(2);
  tmux_->start(console(script.string() + " --sim --patient p-0009",
                       "LANG=C.UTF-8 DORSA_HOME=" + home.string()),
               80, 24);
  ASSERT_TRUE(tmux_->wait_for("Enter starts the therapy")) << tmux_->last();
  tmux_->keys({"1"});
  ASSERT_TRUE(tmux_->wait_for("no patient 'p-0009'")) << tmux_->last();
  tmux_->keys({"3"});
  ASSERT_TRUE(tmux_->wait_for("Enter starts the therapy")) << tmux_->last();
  tmux_->keys({"Enter"});
  ASSERT_TRUE(tmux_->wait_for("the chosen patient's profile has errors")) << tmux_->last();
  EXPECT_TRUE(session_folders().empty());
  tmux_->keys({"q"});
}

}  // namespace
}  // namespace dorsa
