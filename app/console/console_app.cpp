#include "app/console/console_app.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <clocale>
#include <cmath>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <sstream>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <pthread.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

// Functions, not macros: curses' clear(), erase(), timeout() … would rewrite member calls.
#define NCURSES_NOMACROS 1
#ifndef NCURSES_WIDECHAR
#define NCURSES_WIDECHAR 1
#endif
#include <ncursesw/curses.h>

#include "app/console/catalog.hpp"
#include "app/console/live_sink.hpp"
#include "app/console/live_view.hpp"
#include "app/console/plot.hpp"
#include "app/console/review_view.hpp"
#include "app/console/terminal.hpp"
#include "app/console/text_fit.hpp"
#include "app/exit_codes.hpp"
#include "app/inputs.hpp"
#include "app/prepared_run.hpp"
#include "dsl/text/text_file.hpp"
#include "engine/plant/body.hpp"
#include "engine/safety/safety_settings.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"
#include "sessions/columns.hpp"
#include "sessions/listing.hpp"
#include "sessions/session_paths.hpp"

namespace dorsa::app::console {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kMinWidth = 80, kMinHeight = 24;
constexpr int kEscape = 27;

enum class Screen { patients, therapies, run, live, sessions, review };

/// One therapy started from the console: its control thread and what the screen keeps of it.
/// The control thread connects (the device's handshake takes up to seconds: the screen must not
/// freeze meanwhile), starts the recording, then runs the loop.
struct ActiveRun {
  std::unique_ptr<PreparedRun> run;
  LiveSink sink;
  engine::OperatorCommands commands;
  std::thread control;
  std::atomic<bool> started{false};    ///< connected and recording: the loop runs (or ran)
  std::atomic<bool> loop_done{false};  ///< the control thread has ended, started or not
  std::string start_error;             ///< why it never started (set before loop_done)
  engine::LoopResult result;
  ActiveRun* before = nullptr;  ///< the run shown before this one, shown again if it never starts
  bool shown_live = false;      ///< the screen went to Live when the loop started
  bool closed = false;  ///< the session is finished and its recorder closed (or never started)
  std::string close_error;
  std::deque<LiveEvent> events;
  LiveHistory history;
  bool operator_paused = false;
  bool stop_asked = false;
  std::string last_key;  ///< what the operator did last, shown on the live screen
};

/// SIGHUP (the terminal closed), SIGTERM and SIGINT, taken by sigtimedwait on a thread of its own
/// with the signals blocked everywhere else: a hangup or the first SIGTERM/SIGINT makes a
/// protective stop of the running therapy at once (the screen may be gone), a second one an
/// emergency stop; the console then leaves once the orthosis is at rest. A hangup is logged
/// (`hangup`) before the stop it causes, so that the report's end reason says why.
class Signals {
 public:
  Signals() {
    sigemptyset(&set_);
    for (const int s : {SIGHUP, SIGTERM, SIGINT})
      sigaddset(&set_, s);
    pthread_sigmask(SIG_BLOCK, &set_, &previous_);  // before any other thread starts
    thread_ = std::thread([this] {
      const timespec poll{0, 50'000'000};
      while (!done_.load(std::memory_order_acquire)) {
        const int s = sigtimedwait(&set_, nullptr, &poll);
        if (s < 0) continue;
        if (s == SIGHUP) hangup_.store(true, std::memory_order_release);
        const int n = received_.fetch_add(1, std::memory_order_acq_rel) + 1;
        const std::lock_guard lock(mutex_);
        if (run_ == nullptr) continue;
        if (n > 1) {
          run_->commands.emergency_stop();
          continue;
        }
        if (s == SIGHUP && run_->started.load(std::memory_order_acquire))
          run_->run->note(run_->sink.last_t_s(), EventKind::hangup,
                          "the console's terminal closed (SIGHUP): protective stop, the orthosis "
                          "slows to rest before the drive is cut");
        run_->commands.stop();
      }
    });
  }
  ~Signals() {
    done_.store(true, std::memory_order_release);
    thread_.join();
    pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  }
  Signals(const Signals&) = delete;
  Signals& operator=(const Signals&) = delete;

  /// The therapy that runs now (null: none); it must outlive the console. Unwatched before its
  /// session is closed: the signal thread never writes to a closed recorder.
  void watch(ActiveRun* run) {
    const std::lock_guard lock(mutex_);
    run_ = run;
    if (run != nullptr && received_.load(std::memory_order_acquire) > 0) run->commands.stop();
  }
  bool hangup() const { return hangup_.load(std::memory_order_acquire); }
  int received() const { return received_.load(std::memory_order_acquire); }

 private:
  sigset_t set_{}, previous_{};
  std::atomic<bool> done_{false}, hangup_{false};
  std::atomic<int> received_{0};
  std::mutex mutex_;  ///< between the signal thread and watch(): never taken by the control thread
  ActiveRun* run_ = nullptr;
  std::thread thread_;
};

std::string format_time(double s) {
  const int total = static_cast<int>(std::max(0.0, std::floor(s + 1e-9)));
  return fmt::format("{}:{:02}", total / 60, total % 60);
}

Style style_of(Level level) {
  return level == Level::over ? Style::over : level == Level::near ? Style::near : Style::ok;
}

std::string short_joint(std::string_view name) {  // theta11 → t11, alpha3 → a3
  return std::string(1, name.front()) + std::string(name.substr(name.find_first_of("0123456789")));
}

std::string short_pad(std::string_view name) {  // "shoulder left" → "shoulder L"
  std::string out(name);
  if (const auto at = out.rfind(' '); at != std::string::npos)
    out = out.substr(0, at + 1) + static_cast<char>(std::toupper(out[at + 1]));
  return out;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    out.push_back(line);
  return out;
}

class Console {
 public:
  Console(const ConsoleOptions& options, const Context& context)
      : options_(options), context_(context) {}

  int run();

 private:
  // Screens.
  void draw();
  void draw_frame(std::string_view title);
  void draw_keys(const std::vector<std::pair<std::string, std::string>>& keys);
  void draw_too_small();
  void draw_patients();
  void draw_therapies();
  void draw_run();
  void draw_live();
  void draw_sessions();
  void draw_review();
  void draw_dialog();
  void draw_list(int top, int left, int height, int width, const std::vector<std::string>& lines,
                 int selected, int& scroll, int first_selectable = 0);
  void draw_column_plot(int top, int left, int height, int width, std::span<const double> values,
                        double min_top, Style style);
  void draw_line_plot(int top, int left, int height, int width,
                      std::span<const std::vector<double>> series, double min_span);

  // Keys.
  void on_key(int key);
  void on_list_key(int key, int& selected, int count);
  void emergency_stop();
  void start_therapy();
  void leave_when_at_rest();

  // Data.
  void load_catalog();
  const PatientProfile* patient() const;
  const TherapyCheck& checked(const fs::path& script);
  void refresh_sessions();
  void open_review(std::size_t index);
  void poll_run();
  void message(std::string text) {
    message_ = std::move(text), message_until_ = Clock::now() + std::chrono::seconds(6);
  }
  bool therapy_running() const { return active_ != nullptr && !active_->closed; }
  /// Started, but not yet connected and recording (the device's handshake).
  bool connecting() const {
    return therapy_running() && !active_->started.load(std::memory_order_acquire);
  }

  const ConsoleOptions& options_;
  const Context& context_;
  std::unique_ptr<Terminal> term_;
  Signals* signals_ = nullptr;
  Screen screen_ = Screen::patients;
  bool quit_ = false;
  bool leaving_ = false;  ///< leave as soon as the therapy is at rest
  bool confirm_quit_ = false;
  std::string message_;
  Clock::time_point message_until_{};

  std::vector<PatientEntry> patients_;
  int patient_choice_ = 0;  ///< 0: no profile (anonymous), i: patients_[i − 1]
  int patient_scroll_ = 0;
  std::optional<PatientEntry> given_patient_;  ///< --patient, outside the folder
  std::vector<fs::path> therapies_;
  int therapy_choice_ = 0, therapy_scroll_ = 0, segment_scroll_ = 0;
  std::optional<fs::path> given_script_;
  std::map<std::pair<std::string, int>, TherapyCheck> checks_;
  std::optional<engine::LinearKinematicMap> map_;
  std::vector<std::string> bodies_;
  int body_choice_ = 0;
  int plant_choice_ = 0;           ///< 0 simulator, 1 serial device
  engine::SafetySettings safety_;  ///< for the run screen's attach check, before any run
  std::string run_problem_;

  std::vector<std::unique_ptr<ActiveRun>> runs_;  ///< kept to the end: signals may point at them
  ActiveRun* active_ = nullptr;

  std::vector<sessions::ListedSession> sessions_;
  std::vector<std::string> session_lines_;
  int session_choice_ = 0, session_scroll_ = 0;
  std::optional<ReviewView> review_;
  std::string review_name_;
  int review_page_ = 0, review_scroll_ = 0;

  std::vector<float> frame_ms_;
  bool lowered_priority_ = false;
};

// ---------------------------------------------------------------------------------------------
// Data

void Console::load_catalog() {
  const bool unicode = term_->glyphs().unicode;
  patients_ = load_patients(options_.patients_dir, unicode);
  if (!options_.patient.empty()) {
    // A profile named on the command line (a path, or a registry id as `dorsa run --patient`
    // resolves it) is chosen: its entry in the folder when it is there, else one of its own.
    std::ostringstream problems;
    const std::optional<std::string> file = patient_file(options_.patient, problems);
    std::error_code ec;
    if (file) {
      const fs::path given = fs::weakly_canonical(*file, ec);
      for (std::size_t i = 0; i < patients_.size(); ++i)
        if (fs::weakly_canonical(patients_[i].path, ec) == given)
          patient_choice_ = static_cast<int>(i) + 1;
    }
    if (patient_choice_ == 0) {
      PatientEntry entry;
      entry.path = file.value_or(options_.patient);
      if (const Loaded<std::optional<PatientProfile>> p =
              file ? load_patient(*file, problems) : Loaded<std::optional<PatientProfile>>{};
          p && *p.value) {
        entry.profile = **p.value;
        entry.limits = patient_limits(*entry.profile, unicode);
      }
      entry.problem = problems.str();
      patients_.insert(patients_.begin(), std::move(entry));
      patient_choice_ = 1;
    }
  }
  therapies_ = list_therapies(options_.therapies_dir);
  if (!options_.script.empty()) {
    std::error_code ec;
    const fs::path given = fs::weakly_canonical(options_.script, ec);
    bool found = false;
    for (std::size_t i = 0; i < therapies_.size(); ++i)
      if (fs::weakly_canonical(therapies_[i], ec) == given)
        therapy_choice_ = static_cast<int>(i), found = true;
    if (!found) {
      therapies_.insert(therapies_.begin(), fs::path(options_.script));
      therapy_choice_ = 0;
    }
  }
  std::ostringstream ignored;
  if (Loaded<engine::LinearKinematicMap> map = load_linear_map("", context_.models_dir, ignored))
    map_ = std::move(*map.value);
  bodies_ = engine::body_names(context_.models_dir);
  for (std::size_t i = 0; i < bodies_.size(); ++i)
    if (bodies_[i] == options_.body) body_choice_ = static_cast<int>(i);
  if (!options_.device.empty()) plant_choice_ = 1;
  if (Result<engine::SafetySettings> safety = engine::load_safety_settings(
          context_.models_dir / std::string(engine::kSafetySettingsFile));
      safety.ok())
    safety_ = *safety.value;
}

const PatientProfile* Console::patient() const {
  if (patient_choice_ <= 0 || patient_choice_ > static_cast<int>(patients_.size())) return nullptr;
  const PatientEntry& e = patients_[static_cast<std::size_t>(patient_choice_ - 1)];
  return e.profile ? &*e.profile : nullptr;
}

const TherapyCheck& Console::checked(const fs::path& script) {
  const auto key = std::make_pair(script.string(), patient_choice_);
  auto it = checks_.find(key);
  if (it == checks_.end())
    it = checks_.emplace(key, check_therapy(script, patient(), map_ ? &*map_ : nullptr)).first;
  return it->second;
}

void Console::refresh_sessions() {
  sessions_.clear();
  const fs::path root = sessions_root(options_.sessions_root);
  if (const sessions::Status s = sessions::list_sessions(root, sessions_); !s.ok())
    message("cannot list the sessions: " + s.error);
  session_lines_ = listing_lines(sessions_);
  session_choice_ =
      std::clamp(session_choice_, 0, std::max(0, static_cast<int>(sessions_.size()) - 1));
}

void Console::open_review(std::size_t index) {
  if (index >= sessions_.size()) return;
  sessions::Session session;
  if (const sessions::Status s = sessions::Session::open(sessions_[index].folder, session);
      !s.ok()) {
    message("cannot open the session: " + s.error);
    return;
  }
  review_ = review_session(session, term_->glyphs().unicode);
  review_name_ = sessions_[index].relative;
  review_page_ = 0, review_scroll_ = 0;
  screen_ = Screen::review;
}

void Console::poll_run() {
  if (active_ == nullptr) return;
  ActiveRun& a = *active_;
  LiveEvent e;
  while (a.sink.next_event(e)) {
    a.events.push_back(e);
    if (a.events.size() > 200) a.events.pop_front();
  }
  a.history.absorb(a.sink.latest());
  if (!a.shown_live && a.started.load(std::memory_order_acquire)) {
    a.shown_live = true;
    if (screen_ == Screen::run) screen_ = Screen::live;
  }
  if (!a.closed && a.loop_done.load(std::memory_order_acquire)) {
    a.control.join();
    if (!a.started.load(std::memory_order_acquire)) {
      // Never connected or never recorded: nothing moved. Back to the run screen with why; the
      // port is closed now, so that the next try can open it.
      signals_->watch(nullptr);  // first: the signal thread may be using it
      run_problem_ = a.start_error;
      a.closed = true;
      a.run.reset();
      active_ = a.before;
      if (screen_ == Screen::live) screen_ = Screen::run;
      if (leaving_) quit_ = true;
      return;
    }
    signals_->watch(nullptr);  // before the session closes: see Signals::watch
    std::ostringstream err;
    if (!a.run->finish(a.result, err)) a.close_error = err.str();
    a.closed = true;
    if (leaving_) quit_ = true;
  }
}

// ---------------------------------------------------------------------------------------------
// Keys

void Console::emergency_stop() {
  if (connecting()) {
    // Latched: the control thread does not start the loop after the handshake.
    active_->commands.emergency_stop();
    confirm_quit_ = false;
    message("emergency stop: the therapy will not start; nothing has moved");
  } else if (therapy_running()) {
    active_->commands.emergency_stop();
    active_->last_key = "EMERGENCY STOP";
    screen_ = Screen::live;
    confirm_quit_ = false;
  } else {
    message("emergency stop: no therapy is running, nothing is driven");
  }
}

void Console::leave_when_at_rest() {
  if (!therapy_running()) {
    quit_ = true;
    return;
  }
  active_->commands.stop();
  active_->stop_asked = true;
  active_->last_key = "stop, then leave";
  leaving_ = true;
  if (!connecting()) screen_ = Screen::live;
}

void Console::start_therapy() {
  run_problem_.clear();
  if (therapy_running()) {
    run_problem_ = "a therapy is running: stop it first";
    return;
  }
  if (plant_choice_ == 1 && options_.device.empty()) {
    run_problem_ =
        "no serial device given: start the console with --device PATH [--baud N] (the "
        "orthosis's master controller, or the link of `dorsa master-sim`), or choose the "
        "simulator";
    return;
  }
  if (therapies_.empty()) {
    run_problem_ = "no therapy: put .dorsa scripts in " + options_.therapies_dir;
    return;
  }
  RunOptions run;
  run.script = therapies_[static_cast<std::size_t>(therapy_choice_)].string();
  if (patient_choice_ > 0) {
    const PatientEntry& e = patients_[static_cast<std::size_t>(patient_choice_ - 1)];
    if (!e.profile) {
      run_problem_ = "the chosen patient's profile has errors (see Patients)";
      return;
    }
    run.patient = e.path.string();
  }
  run.body = bodies_.empty() ? options_.body : bodies_[static_cast<std::size_t>(body_choice_)];
  run.controller = options_.controller;
  run.sessions_root = options_.sessions_root;
  run.seed = options_.seed;
  run.realtime = true;  // a live session moves at the pace of the patient, always
  if (plant_choice_ == 1) {
    run.device = options_.device;
    run.baud = options_.baud;
  }

  std::ostringstream err;
  int status = 0;
  auto prepared = PreparedRun::prepare(run, context_, err, status);
  if (!prepared) {
    run_problem_ = err.str();
    return;
  }
  auto active = std::make_unique<ActiveRun>();
  active->run = std::move(prepared);
  active->before = active_;
  ActiveRun* a = active.get();
  runs_.push_back(std::move(active));
  active_ = a;
  signals_->watch(a);
  a->control = std::thread([a] {
    std::ostringstream problem;
    int exit_code = 0;
    if (!a->run->connect(problem, exit_code)) {
      a->start_error = problem.str();
    } else if (a->commands.stop_requested() || a->commands.emergency_stop_requested()) {
      a->start_error = "stopped before it started: nothing moved, nothing was recorded";
    } else if (!a->run->start_recording(problem)) {
      a->start_error = problem.str();
    } else {
      a->started.store(true, std::memory_order_release);
      a->result = a->run->run(a->commands, &a->sink);
    }
    a->loop_done.store(true, std::memory_order_release);
  });
  // The screen yields to the control thread: drawing flat out must not take its core (created
  // before this, the control thread keeps the priority it was born with).
  if (!lowered_priority_) {
    ::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), 10);
    lowered_priority_ = true;
  }
  // The screen goes to Live once the loop runs (poll_run): the device connects first.
}

void Console::on_list_key(int key, int& selected, int count) {
  if (count <= 0) return;
  const int page = std::max(1, term_->height() - 10);
  if (key == KEY_UP || key == 'k') selected = std::max(0, selected - 1);
  if (key == KEY_DOWN || key == 'j') selected = std::min(count - 1, selected + 1);
  if (key == KEY_PPAGE) selected = std::max(0, selected - page);
  if (key == KEY_NPAGE) selected = std::min(count - 1, selected + page);
  if (key == KEY_HOME) selected = 0;
  if (key == KEY_END) selected = count - 1;
}

void Console::on_key(int key) {
  // The emergency stop first, whatever the screen and whatever dialog is open.
  if (key == kEscape || key == 'e' || key == 'E') {
    emergency_stop();
    return;
  }
  if (confirm_quit_) {
    if (key == 'y' || key == 'Y') {
      confirm_quit_ = false;
      leave_when_at_rest();
    } else if (key == 'n' || key == 'N' || key == 'q') {
      confirm_quit_ = false;
    }
    return;
  }
  if (key == 'q' || key == 'Q') {
    if (therapy_running())
      confirm_quit_ = true;
    else
      quit_ = true;
    return;
  }
  switch (key) {
    case '1':
      screen_ = Screen::patients;
      return;
    case '2':
      screen_ = Screen::therapies;
      return;
    case '3':
      screen_ = Screen::run;
      return;
    case '4':
      if (active_ != nullptr)
        screen_ = Screen::live;
      else
        message("no session has been started yet: choose a therapy and start it on Run (3)");
      return;
    case '5':
      refresh_sessions();
      screen_ = Screen::sessions;
      return;
    default:
      break;
  }
  // Space and s act on a running therapy from any screen: stopping must never need navigating.
  if (connecting() && (key == ' ' || key == 's' || key == 'S')) {
    if (key == ' ') {
      message("connecting to the orthosis: nothing moves yet; s or e cancels the start");
    } else {
      active_->commands.stop();  // latched: the loop does not start
      message("stop: the therapy will not start; nothing has moved");
    }
    return;
  }
  if (therapy_running() && (key == ' ' || key == 's' || key == 'S')) {
    ActiveRun& a = *active_;
    if (key == ' ') {
      a.operator_paused = !a.operator_paused;
      a.operator_paused ? a.commands.pause() : a.commands.resume();
      a.last_key = a.operator_paused ? "pause" : "resume";
    } else {
      a.commands.stop();
      a.stop_asked = true;
      a.last_key = "protective stop";
    }
    return;
  }
  switch (screen_) {
    case Screen::patients:
      on_list_key(key, patient_choice_, static_cast<int>(patients_.size()) + 1);
      if (key == '\n' || key == KEY_ENTER || key == '\r') screen_ = Screen::therapies;
      break;
    case Screen::therapies:
      on_list_key(key, therapy_choice_, static_cast<int>(therapies_.size()));
      if (key == KEY_UP || key == KEY_DOWN || key == 'j' || key == 'k') segment_scroll_ = 0;
      if (key == '+' || key == ']') ++segment_scroll_;
      if ((key == '-' || key == '[') && segment_scroll_ > 0) --segment_scroll_;
      if ((key == '\n' || key == KEY_ENTER || key == '\r') && !therapies_.empty())
        screen_ = Screen::run;
      break;
    case Screen::run:
      if (key == KEY_UP || key == KEY_DOWN) plant_choice_ = 1 - plant_choice_;
      if (plant_choice_ == 0 && !bodies_.empty()) {
        const int n = static_cast<int>(bodies_.size());
        if (key == KEY_LEFT) body_choice_ = (body_choice_ + n - 1) % n;
        if (key == KEY_RIGHT) body_choice_ = (body_choice_ + 1) % n;
      }
      if (key == '\n' || key == KEY_ENTER || key == '\r') start_therapy();
      break;
    case Screen::live:
      if ((key == 'r' || key == 'R') && active_ != nullptr && active_->closed) {
        refresh_sessions();
        for (std::size_t i = 0; i < sessions_.size(); ++i)
          if (std::error_code ec; fs::equivalent(sessions_[i].folder, active_->run->folder(), ec))
            open_review(i);
      }
      break;
    case Screen::sessions:
      on_list_key(key, session_choice_, static_cast<int>(sessions_.size()));
      if (key == '\n' || key == KEY_ENTER || key == '\r')
        open_review(static_cast<std::size_t>(session_choice_));
      if (key == 'u' || key == 'U') refresh_sessions();
      break;
    case Screen::review:
      if (key == '\t' || key == KEY_RIGHT)
        review_page_ = (review_page_ + 1) % 4, review_scroll_ = 0;
      if (key == KEY_BTAB || key == KEY_LEFT)
        review_page_ = (review_page_ + 3) % 4, review_scroll_ = 0;
      if (key == KEY_DOWN || key == KEY_NPAGE) review_scroll_ += key == KEY_DOWN ? 1 : 10;
      if (key == KEY_UP || key == KEY_PPAGE)
        review_scroll_ = std::max(0, review_scroll_ - (key == KEY_UP ? 1 : 10));
      if (key == KEY_BACKSPACE || key == 127 || key == 'b') screen_ = Screen::sessions;
      break;
  }
}

// ---------------------------------------------------------------------------------------------
// Drawing

void Console::draw_frame(std::string_view title) {
  Terminal& t = *term_;
  t.fill(0, 0, Style::title);
  (void)title;  // the tabs say where one is: the chosen one is highlighted
  int x = t.put(0, 0, " DORSA ", Style::title);
  const std::pair<Screen, const char*> tabs[] = {{Screen::patients, "1 Patients"},
                                                 {Screen::therapies, "2 Therapies"},
                                                 {Screen::run, "3 Run"},
                                                 {Screen::live, "4 Live"},
                                                 {Screen::sessions, "5 Sessions"}};
  for (const auto& [screen, label] : tabs) {
    const bool here =
        screen == screen_ || (screen == Screen::sessions && screen_ == Screen::review);
    x += t.put(0, x, " ", Style::title);
    x += t.put(0, x, label, here ? Style::selected : Style::title);
  }
  // The emergency stop is on every screen; while a therapy runs, its state is too.
  const std::string stop = " e/Esc EMERGENCY STOP ";
  t.put(0, t.width() - columns_of(stop), stop, Style::emergency);
  if (connecting()) {
    const std::string strip = fmt::format(" CONNECTING to the orthosis at {}   s cancels ",
                                          active_->run->options().device);
    t.fill(1, 0, Style::near);
    t.put(1, 0, strip, Style::near);
  } else if (therapy_running() && screen_ != Screen::live) {
    const LiveFrame& f = active_->sink.latest();
    const std::string strip = fmt::format(
        " THERAPY {}  {}  {} left   space pause/resume  s stop  4 live ",
        sessions::mode_name(static_cast<std::int32_t>(f.tick.mode)), active_->run->plan().name,
        format_time(active_->run->plan().duration_s() - f.tick.plan_time_s));
    t.fill(1, 0, Style::near);
    t.put(1, 0, strip, Style::near);
  }
}

void Console::draw_keys(const std::vector<std::pair<std::string, std::string>>& keys) {
  Terminal& t = *term_;
  const int row = t.height() - 1;
  t.fill(row, 0, Style::normal);
  int x = 0;
  std::vector<std::pair<std::string, std::string>> all = keys;
  all.emplace_back("q", therapy_running() ? "stop & quit" : "quit");
  for (const auto& [key, what] : all) {
    if (x + columns_of(key) + columns_of(what) + 2 > t.width() - 16) break;
    x += t.put(row, x, key, Style::key);
    x += t.put(row, x, " " + what + "  ");
  }
  t.put(row, t.width() - 15, "e/Esc", Style::emergency);
  t.put(row, t.width() - 10, " e-stop");
  if (!message_.empty() && Clock::now() < message_until_) {
    t.fill(row - 1, 0, Style::near);
    t.put(row - 1, 1, message_, Style::near);
  }
}

void Console::draw_too_small() {
  Terminal& t = *term_;
  const std::vector<std::string> lines{
      fmt::format("The terminal is too small: {}x{}.", t.width(), t.height()),
      fmt::format("The console needs at least {}x{}; enlarge the window.", kMinWidth, kMinHeight),
      therapy_running()
          ? "A therapy is running: e or Esc is an emergency stop, s a protective stop."
          : "e or Esc: emergency stop   q: quit"};
  for (int i = 0; i < static_cast<int>(lines.size()); ++i)
    t.put(i, 0, lines[static_cast<std::size_t>(i)], i == 2 ? Style::emergency : Style::normal);
}

void Console::draw_list(int top, int left, int height, int width,
                        const std::vector<std::string>& lines, int selected, int& scroll,
                        int first_selectable) {
  if (height <= 0) return;
  if (selected < scroll) scroll = selected;
  if (selected >= scroll + height) scroll = selected - height + 1;
  scroll = std::clamp(scroll, 0, std::max(0, static_cast<int>(lines.size()) - height));
  for (int i = 0; i < height && scroll + i < static_cast<int>(lines.size()); ++i) {
    const int index = scroll + i;
    const bool chosen = index == selected && index >= first_selectable;
    std::string line = (chosen ? "> " : "  ") + lines[static_cast<std::size_t>(index)];
    if (chosen)
      line.resize(static_cast<std::size_t>(std::max(width, 0)) + line.size() -
                      static_cast<std::size_t>(columns_of(line)),
                  ' ');
    term_->put(top + i, left, line, chosen ? Style::selected : Style::normal, width);
  }
}

void Console::draw_column_plot(int top, int left, int height, int width,
                               std::span<const double> values, double min_top, Style style) {
  if (height <= 0 || width <= 0) return;
  const std::span<const double> shown = values.size() > static_cast<std::size_t>(width)
                                            ? values.last(static_cast<std::size_t>(width))
                                            : values;
  const ColumnPlot plot = column_plot(shown, height, min_top);
  const Glyphs& g = term_->glyphs();
  for (int row = 0; row < height; ++row) {
    std::string line;
    const int floor_eighths = (height - 1 - row) * 8;
    for (int x = 0; x < plot.width; ++x) {
      const int fill = std::clamp(plot.eighths[static_cast<std::size_t>(x)] - floor_eighths, 0, 8);
      line += g.blocks[fill];
    }
    term_->put(top + row, left, line, style, width);
  }
}

void Console::draw_line_plot(int top, int left, int height, int width,
                             std::span<const std::vector<double>> series, double min_span) {
  if (height <= 0 || width <= 8) return;
  const int plot_width = width - 8;
  const PlotGrid grid = line_plot(series, plot_width, height, min_span);
  const Glyphs& g = term_->glyphs();
  const Style styles[] = {Style::series1, Style::series2, Style::series3};
  for (int row = 0; row < height; ++row) {
    const double y = grid.y_max - (grid.y_max - grid.y_min) * row / std::max(1, height - 1);
    if (row == 0 || row == height - 1 || (height > 4 && row == height / 2))
      term_->put(top + row, left, fmt::format("{:>6.1f} ", y + 0.0), Style::dim);
    term_->put(top + row, left + 7, g.vline, Style::dim);
    for (int x = 0; x < plot_width; ++x) {
      const std::uint8_t s = grid.at(x, row);
      if (s == 0) continue;
      term_->put(top + row, left + 8 + x, g.plot[(s - 1) % 3], styles[(s - 1) % 3]);
    }
  }
}

void Console::draw_patients() {
  Terminal& t = *term_;
  draw_frame("Patients");
  const int top = therapy_running() ? 2 : 1;
  t.put(top, 1, "Patient profiles in " + options_.patients_dir, Style::dim);
  std::vector<std::string> lines{"(no profile: anonymous, the clinical defaults apply)"};
  for (const PatientEntry& p : patients_)
    lines.push_back(
        p.profile ? fmt::format("{:<12} {}", p.profile->id, p.profile->name)
                  : fmt::format("{:<12} has errors: {}", p.path.filename().string(), "see below"));
  const int list_height =
      std::min(static_cast<int>(lines.size()), std::max(3, (t.height() - 6) / 2));
  draw_list(top + 1, 1, list_height, t.width() - 2, lines, patient_choice_, patient_scroll_);
  int row = top + 2 + list_height;
  ++row;
  if (patient_choice_ == 0) {
    t.put(row++, 1, "No profile: sessions are filed under 'anonymous'; the clinical maxima apply.");
  } else {
    const PatientEntry& p = patients_[static_cast<std::size_t>(patient_choice_ - 1)];
    t.put(row++, 1, p.path.string(), Style::dim);
    if (p.profile) {
      t.put(row++, 1, fmt::format("{} ({})", p.profile->name, p.profile->id), Style::key);
      for (const std::string& limit : p.limits)
        t.put(row++, 3, limit);
    }
    for (const std::string& line : lines_of(p.problem))
      if (row < t.height() - 2) t.put(row++, 1, line, p.profile ? Style::near : Style::over);
  }
  draw_keys({{term_->glyphs().up_down, "choose"}, {"Enter", "therapies"}, {"1-5", "screens"}});
}

void Console::draw_therapies() {
  Terminal& t = *term_;
  draw_frame("Therapies");
  const Glyphs& g = t.glyphs();
  const int top = therapy_running() ? 2 : 1;
  const PatientProfile* p = patient();
  t.put(top, 1,
        fmt::format("Scripts in {}   patient: {}", options_.therapies_dir,
                    p ? p->id : std::string("anonymous")),
        Style::dim);
  std::vector<std::string> lines;
  for (const fs::path& s : therapies_)
    lines.push_back(s.filename().string());
  if (lines.empty()) lines.push_back("(no .dorsa scripts here)");
  const int list_height = std::min(static_cast<int>(lines.size()), std::max(3, t.height() / 5));
  draw_list(top + 1, 1, list_height, t.width() - 2, lines, therapy_choice_, therapy_scroll_);
  int row = top + 2 + list_height;
  const int bottom = t.height() - 2;  // keys on the last line, messages above
  if (!therapies_.empty()) {
    const TherapyCheck& check = checked(therapies_[static_cast<std::size_t>(therapy_choice_)]);
    if (!check.ok) {
      t.put(row++, 1,
            check.readable ? "The script has errors (as `dorsa check` reports them):"
                           : "The script cannot be read:",
            Style::over);
      for (const std::string& line : lines_of(check.diagnostics))
        if (row < bottom) t.put(row++, 1, line);
    } else {
      t.put(row++, 1, check.summary, Style::ok);
      const int rest = bottom - row;
      const int plot_height = std::clamp(rest / 2, 3, 16);
      const PlanPreview preview = preview_plan(*check.plan, std::max(8, t.width() - 10), g.unicode);
      draw_line_plot(row, 1, plot_height, t.width() - 2, preview.axes_deg, 10.0);
      row += plot_height;
      int x = 9;
      const char* names[] = {"flexion", "side flexion", "rotation"};
      const Style styles[] = {Style::series1, Style::series2, Style::series3};
      for (int a = 0; a < 3; ++a) {
        x += t.put(row, x, g.plot[a], styles[a]);
        x += t.put(row, x, std::string(" ") + names[a] + "  ");
      }
      t.put(row++, x,
            fmt::format("0 .. {} ({:.1f} s), peak {:.2f} deg/s", format_time(preview.duration_s),
                        preview.duration_s, preview.peak_speed_deg_s),
            Style::dim);
      if (row < bottom)
        t.put(row++, 1,
              fmt::format("{:>3} {:>9}  {:<44} {:>7} {:>9}", "#", "start", "segment", "length",
                          "peak deg/s"),
              Style::dim);
      const int shown = bottom - row;
      segment_scroll_ = std::clamp(segment_scroll_, 0,
                                   std::max(0, static_cast<int>(preview.segments.size()) - shown));
      for (int i = 0; i < shown && segment_scroll_ + i < static_cast<int>(preview.segments.size());
           ++i) {
        const SegmentLine& s = preview.segments[static_cast<std::size_t>(segment_scroll_ + i)];
        std::string text = s.text;
        const int pad = 58 - columns_of(text);
        if (pad > 0) text += std::string(static_cast<std::size_t>(pad), ' ');
        t.put(row++, 1,
              fmt::format("{} {:>5.1f} s {:>9.2f}", text, s.duration_s, s.peak_speed_deg_s));
      }
    }
  }
  draw_keys({{g.up_down, "choose"}, {"[ ]", "segments"}, {"Enter", "run it"}, {"1-5", "screens"}});
}

void Console::draw_run() {
  Terminal& t = *term_;
  draw_frame("Run");
  const Glyphs& g = t.glyphs();
  int row = therapy_running() ? 3 : 2;
  const PatientProfile* p = patient();
  t.put(row++, 2,
        "Patient:  " +
            (p ? fmt::format("{} ({})", p->name, p->id) : std::string("anonymous (no profile)")));
  if (therapies_.empty()) {
    t.put(row++, 2, "Therapy:  none (no scripts in " + options_.therapies_dir + ")", Style::over);
  } else {
    const TherapyCheck& check = checked(therapies_[static_cast<std::size_t>(therapy_choice_)]);
    t.put(row++, 2, "Therapy:  " + therapies_[static_cast<std::size_t>(therapy_choice_)].string());
    t.put(row++, 12, check.ok ? check.summary : std::string("has errors: see Therapies (2)"),
          check.ok ? Style::ok : Style::over);
  }
  ++row;
  t.put(row++, 2, "Plant (" + std::string(g.up_down) + " to choose):", Style::key);
  const std::string body =
      bodies_.empty() ? options_.body : bodies_[static_cast<std::size_t>(body_choice_)];
  t.put(row++, 4,
        fmt::format("{} simulated orthosis (MuJoCo), body: < {} >  (left/right to change)",
                    plant_choice_ == 0 ? "(x)" : "( )", body),
        plant_choice_ == 0 ? Style::selected : Style::normal);
  const std::string device_mark = plant_choice_ == 1 ? "(x)" : "( )";
  const Style device_style = plant_choice_ == 1 ? Style::selected : Style::normal;
  if (options_.device.empty()) {
    t.put(row++, 4,
          device_mark + " serial device: none given (start the console with --device PATH)",
          device_style);
    t.put(row++, 8, "the master's controllers drive the joints; same supervisor and record",
          Style::dim);
  } else {
    t.put(row++, 4,
          fmt::format("{} serial device, {} baud: the master controller (its controllers drive",
                      device_mark, options_.baud),
          device_style);
    t.put(row++, 8,
          "the joints) at " + keep_end(options_.device, t.width() - 24, g.unicode ? "…" : "..."),
          device_style);
  }
  ++row;
  t.put(row++, 2, "Attach check:", Style::key);
  t.put(row++, 4,
        fmt::format("before the first movement each of the six pads must read {:g} to {:g} N",
                    safety_.attach_min_N, safety_.attach_max_N));
  t.put(row++, 4, "(strapped, not crushed); otherwise the start is refused and nothing moves.");
  ++row;
  t.put(row++, 2,
        plant_choice_ == 1
            ? fmt::format("Controller {} on the master, paced in real time (T = 10 ms).",
                          options_.controller)
            : fmt::format("Controller {}, seed {}, paced in real time (T = 10 ms).",
                          options_.controller, options_.seed),
        Style::dim);
  if (connecting())
    t.put(row++, 2,
          fmt::format("Connecting to the orthosis at {} (up to {:g} s) ... s or e cancels.",
                      active_->run->options().device, device::LinkSettings{}.handshake_timeout_s),
          Style::near);
  else
    t.put(row++, 2, "Enter starts the therapy. Then space pauses, s stops, e or Esc: emergency.");
  for (const std::string& line : wrap(run_problem_, t.width() - 4))
    if (row < t.height() - 2) t.put(row++, 2, line, Style::over);
  draw_keys({{g.up_down, "plant"}, {"<- ->", "body"}, {"Enter", "START"}, {"1-5", "screens"}});
}

void Console::draw_live() {
  Terminal& t = *term_;
  draw_frame("Live");
  const Glyphs& g = t.glyphs();
  if (active_ == nullptr) {
    t.put(2, 2, "No session yet: choose a therapy and start it on the Run screen (3).");
    draw_keys({{"3", "run"}});
    return;
  }
  ActiveRun& a = *active_;
  const PreparedRun& run = *a.run;
  const LiveFrame& frame = a.sink.latest();
  const int W = t.width(), H = t.height();
  const LiveView v = live_view(frame, run.plan(), run.safety(), a.events, a.closed, g.unicode, 8);

  // Row 1: the state, big and first.
  const Style state_style = style_of(v.state_level);
  t.fill(1, 0, state_style == Style::ok ? Style::normal : state_style);
  int x = t.put(1, 1, fmt::format("{} {} ", g.dot, v.state), state_style);
  x += t.put(1, x,
             fmt::format(" {}  seg {}/{}  rep {}/{}  ", run.plan().name, v.segment, v.segments,
                         v.repetition, v.repetitions));
  const std::string clock =
      fmt::format("t {}  left {} ", format_time(v.elapsed_s), format_time(v.time_left_s));
  t.put(1, W - columns_of(clock), clock, Style::key);
  // Row 2: what moves now, and why the state is what it is.
  t.put(2, 1, v.movement, Style::normal, W / 2);
  std::string why = v.reason;
  if (!a.last_key.empty()) why = "[" + a.last_key + "] " + why;
  t.put(2, W / 2, why, state_style == Style::ok ? Style::dim : state_style, W - W / 2 - 1);

  // Joints: reference, measured, error; as many columns as the height needs.
  const int spare = H - 24;
  const int jcols = spare >= 18 ? 1 : spare >= 9 ? 2 : 3;
  const int jrows = (static_cast<int>(kJointCount) + jcols - 1) / jcols;
  const int cell = W / jcols;
  const bool long_names = cell >= 34;
  int row = 3;
  for (int c = 0; c < jcols; ++c)
    t.put(row, c * cell,
          fmt::format(fmt::runtime(long_names ? "{:<8}{:>7}{:>8}{:>7}" : "{:<4}{:>7}{:>7}{:>6}"),
                      "joint", "ref", "meas", "err"),
          Style::dim, cell);
  for (std::size_t j = 0; j < v.joints.size(); ++j) {
    const JointRow& r = v.joints[j];
    const int c = static_cast<int>(j) / jrows, rr = static_cast<int>(j) % jrows;
    const int left = c * cell;
    const std::string name = long_names ? r.name : short_joint(r.name);
    const int used = t.put(
        row + 1 + rr, left,
        fmt::format(fmt::runtime(long_names ? "{:<8}{:>7.2f}{:>8.2f}" : "{:<4}{:>7.2f}{:>7.2f}"),
                    name, r.reference_deg, r.measured_deg),
        Style::normal, cell);
    const int e =
        t.put(row + 1 + rr, left + used,
              fmt::format(fmt::runtime(long_names ? "{:>+7.2f}" : "{:>+6.2f}"), r.error_deg),
              style_of(r.level), cell - used);
    const int bar_room = cell - used - e - 2;
    if (bar_room >= 4) {  // |error| against the supervisor's tracking limit
      const int n =
          std::clamp(static_cast<int>(std::lround(r.error_share * bar_room)), 0, bar_room);
      std::string bar;
      for (int i = 0; i < n; ++i)
        bar += g.bar;
      t.put(row + 1 + rr, left + used + e + 1, bar, style_of(r.level), bar_room);
    }
  }
  row += 1 + jrows;

  // Trunk against the plan (left), pads against their limits (right).
  const int half = W / 2;
  t.put(row, 1, fmt::format("{:<13}{:>8}{:>8}", "trunk (deg)", "plan", "actual"), Style::dim,
        half - 1);
  t.put(row, half, "pad forces: N of the limit", Style::dim, half);
  for (int i = 0; i < 3; ++i) {
    const AxisRow& axis = v.axes[static_cast<std::size_t>(i)];
    t.put(row + 1 + i, 1,
          fmt::format("{:<13}{:>8.2f}{:>8}", axis.name, axis.plan_deg,
                      axis.actual_deg ? fmt::format("{:.2f}", *axis.actual_deg) : std::string("-")),
          Style::normal, half - 1);
  }
  const int pad_cell = (W - half) / 2;
  for (std::size_t p = 0; p < kPadCount; ++p) {
    const PadRow& pad = v.pads[p];
    const int c = static_cast<int>(p % 2), r = static_cast<int>(p / 2);
    const int left = half + c * pad_cell;
    const int used = t.put(row + 1 + r, left, fmt::format("{:<11}", short_pad(pad.name)),
                           Style::normal, pad_cell);
    t.put(row + 1 + r, left + used, fmt::format("{:>5.1f}/{:<3.0f}", pad.force_N, pad.limit_N),
          style_of(pad.level), pad_cell - used);
  }
  row += 4;

  // Scrolling plots of eq. 31 and of the tracking error, one column per 0.1 s.
  const int keys_row = H - 1;
  const int event_rows = std::clamp((H - row - 2) / 4, 2, 8);
  const int plot_rows = std::max(2, keys_row - row - 1 - event_rows);
  std::vector<double> eq31, error;
  for (const PeakBucket& b : a.history.buckets()) {
    eq31.push_back(b.eq31_max);
    error.push_back(b.error_max_deg);
  }
  const int pw = half - 2;
  t.put(row, 1,
        fmt::format(
            "eq.31 now {:.3g}  top {:.3g}", v.eq31,
            eq31.empty()
                ? 0.0
                : *std::max_element(eq31.end() - std::min<std::ptrdiff_t>(
                                                     pw, static_cast<std::ptrdiff_t>(eq31.size())),
                                    eq31.end())),
        Style::dim, pw);
  t.put(row, half, fmt::format("max|err| now {:.3f} deg {}", v.max_error_deg, v.max_error_joint),
        Style::dim, W - half - 1);
  draw_column_plot(row + 1, 1, plot_rows - 1, pw, eq31, 1.0, Style::series1);
  draw_column_plot(row + 1, half, plot_rows - 1, W - half - 1, error, 0.25, Style::series2);
  row += plot_rows;

  // The latest events.
  const std::size_t first = v.events.size() > static_cast<std::size_t>(event_rows)
                                ? v.events.size() - static_cast<std::size_t>(event_rows)
                                : 0;
  for (std::size_t i = first; i < v.events.size(); ++i) {
    const EventLine& e = v.events[i];
    t.put(row++, 1, fmt::format("{:>8.2f}  {:<14} {}", e.t_s, e.kind, e.message), Style::dim,
          W - 2);
  }

  if (a.closed) {
    const std::string done = a.close_error.empty()
                                 ? fmt::format(" session {}: {} ", outcome_name(a.result.outcome),
                                               a.run->folder().string())
                                 : " " + a.close_error + " ";
    t.fill(keys_row - 1, 0,
           a.result.outcome == engine::LoopOutcome::completed ? Style::ok : Style::near);
    t.put(keys_row - 1, 0, done,
          a.result.outcome == engine::LoopOutcome::completed ? Style::ok : Style::near);
    draw_keys({{"r", "review it"}, {"3", "run again"}, {"5", "sessions"}});
  } else {
    draw_keys({{"space", a.operator_paused ? "resume" : "pause"},
               {"s", "protective stop"},
               {"1-5", "screens"}});
  }
}

void Console::draw_sessions() {
  Terminal& t = *term_;
  draw_frame("Sessions");
  const int top = therapy_running() ? 2 : 1;
  t.put(top, 1,
        "Sessions in " + sessions_root(options_.sessions_root).string() + " (as `dorsa sessions`)",
        Style::dim);
  if (sessions_.empty()) {
    t.put(top + 2, 2, "No sessions recorded yet.");
  } else {
    t.put(top + 1, 1, "  " + session_lines_.front(), Style::dim, t.width() - 2);
    const std::vector<std::string> rows(session_lines_.begin() + 1, session_lines_.end());
    draw_list(top + 2, 1, t.height() - top - 4, t.width() - 2, rows, session_choice_,
              session_scroll_);
  }
  draw_keys({{term_->glyphs().up_down, "choose"},
             {"Enter", "review"},
             {"u", "update"},
             {"1-5", "screens"}});
}

void Console::draw_review() {
  Terminal& t = *term_;
  draw_frame("Review");
  if (!review_) return;
  const ReviewView& r = *review_;
  const int top = therapy_running() ? 2 : 1;
  const char* pages[] = {"summary", "joints", "plots", "events"};
  int x = t.put(top, 1, review_name_ + "   ", Style::dim);
  for (int p = 0; p < 4; ++p) {
    x += t.put(top, x, fmt::format(" {} ", pages[p]),
               p == review_page_ ? Style::selected : Style::normal);
  }
  int row = top + 2;
  const int bottom = t.height() - 2;
  if (review_page_ == 0) {
    for (const auto& [label, value] : r.summary)
      if (row < bottom) {
        t.put(row, 2, label, Style::dim);
        t.put(row++, 32, value);
      }
  } else if (review_page_ == 1) {
    t.put(row++, 2,
          fmt::format("{:<9}{:>12}{:>12}{:>15}{:>14}", "joint", "RMS deg", "max deg",
                      "RMS vel deg/s", "hold p-p deg"),
          Style::dim);
    review_scroll_ = std::clamp(review_scroll_, 0,
                                std::max(0, static_cast<int>(r.joints.size()) - (bottom - row)));
    for (std::size_t i = static_cast<std::size_t>(review_scroll_);
         i < r.joints.size() && row < bottom; ++i) {
      const ReviewJoint& j = r.joints[i];
      t.put(row++, 2,
            fmt::format("{:<9}{:>12}{:>12}{:>15}{:>14}", j.name, j.rms_error_deg,
                        j.max_abs_error_deg, j.rms_velocity_error_deg_s, j.hold_peak_to_peak_deg));
    }
  } else if (review_page_ == 2) {
    const int each = std::max(2, (bottom - row) / 3);
    const int w = t.width() - 4;
    const std::vector<double> eq31 = peaks_to_width(r.eq31, w);
    const std::vector<double> error = peaks_to_width(r.max_error_deg, w);
    const std::vector<double> pads = peaks_to_width(r.max_pad_N, w);
    const auto top_of = [](const std::vector<double>& v) {
      double m = 0.0;
      for (const double d : v)
        if (std::isfinite(d)) m = std::max(m, d);
      return m;
    };
    const double span = r.t_s.empty() ? 0.0 : r.t_s.back() - r.t_s.front();
    t.put(row, 2,
          fmt::format("eq. 31 (deg^2+(deg/s)^2), top {:.4g}, over {:.1f} s", top_of(eq31), span),
          Style::dim);
    draw_column_plot(row + 1, 2, each - 1, w, eq31, 1e-9, Style::series1);
    row += each;
    t.put(row, 2, fmt::format("max |meas - ref| over the joints (deg), top {:.4f}", top_of(error)),
          Style::dim);
    draw_column_plot(row + 1, 2, each - 1, w, error, 1e-9, Style::series2);
    row += each;
    t.put(row, 2, fmt::format("max pad force (N), top {:.1f}", top_of(pads)), Style::dim);
    draw_column_plot(row + 1, 2, std::min(each - 1, bottom - row - 1), w, pads, 1e-9,
                     Style::series3);
  } else {
    review_scroll_ = std::clamp(review_scroll_, 0,
                                std::max(0, static_cast<int>(r.events.size()) - (bottom - row)));
    for (std::size_t i = static_cast<std::size_t>(review_scroll_);
         i < r.events.size() && row < bottom; ++i)
      t.put(row++, 1, r.events[i], Style::normal, t.width() - 2);
  }
  draw_keys(
      {{"Tab", "page"}, {term_->glyphs().up_down, "scroll"}, {"b", "back"}, {"1-5", "screens"}});
}

void Console::draw_dialog() {
  Terminal& t = *term_;
  const std::vector<std::string> lines{
      "A therapy is running.",
      "Leave the console?",
      "",
      "y  stop the therapy (slow to rest, then cut the drive) and leave",
      "n  stay",
      "e or Esc  emergency stop"};
  const int w = 70, h = static_cast<int>(lines.size()) + 2;
  const int top = (t.height() - h) / 2, left = std::max(0, (t.width() - w) / 2);
  for (int i = 0; i < h; ++i)
    t.put(top + i, left, std::string(static_cast<std::size_t>(w), ' '), Style::selected, w);
  for (std::size_t i = 0; i < lines.size(); ++i)
    t.put(top + 1 + static_cast<int>(i), left + 2, lines[i],
          i == 5 ? Style::emergency : Style::selected, w - 4);
}

void Console::draw() {
  Terminal& t = *term_;
  t.blank();
  if (t.width() < kMinWidth || t.height() < kMinHeight) {
    draw_too_small();
  } else {
    switch (screen_) {
      case Screen::patients:
        draw_patients();
        break;
      case Screen::therapies:
        draw_therapies();
        break;
      case Screen::run:
        draw_run();
        break;
      case Screen::live:
        draw_live();
        break;
      case Screen::sessions:
        draw_sessions();
        break;
      case Screen::review:
        draw_review();
        break;
    }
    if (confirm_quit_) draw_dialog();
  }
  t.present();
}

int Console::run() {
  Signals signals;
  signals_ = &signals;
  term_ = std::make_unique<Terminal>();
  load_catalog();
  if (!options_.script.empty())
    screen_ = Screen::run;
  else if (!options_.patient.empty())
    screen_ = Screen::therapies;

  while (!quit_) {
    poll_run();
    if (quit_) break;
    if (signals.received() > 0) {
      // A hangup or a termination request: stop what runs (the signal thread already asked) and
      // leave once at rest. Without a terminal there is nothing more to draw.
      leaving_ = true;
      if (!therapy_running()) break;
    }
    if (!signals.hangup()) {
      const auto start = Clock::now();
      draw();
      if (!options_.frame_times.empty())
        frame_ms_.push_back(std::chrono::duration<float, std::milli>(Clock::now() - start).count());
    }
    const int key = signals.hangup()
                        ? (std::this_thread::sleep_for(std::chrono::milliseconds(20)), -1)
                        : term_->key(options_.frame_wait_ms);
    if (key >= 0 && key != KEY_RESIZE) on_key(key);
  }

  int status = kExitOk;
  if (signals.received() > 0 && active_ != nullptr && active_->closed)
    status = exit_code(active_->result.outcome);
  term_.reset();
  if (!options_.frame_times.empty()) {
    std::ofstream out(options_.frame_times);
    for (const float ms : frame_ms_)
      out << ms << '\n';
  }
  for (const auto& r : runs_)
    if (!r->close_error.empty()) *context_.err << r->close_error;
  if (active_ != nullptr && !signals.hangup())
    *context_.out << active_->run->folder().string() << '\n';
  signals_ = nullptr;
  return status;
}

}  // namespace

int run_console(const ConsoleOptions& options, const Context& context) {
  if (::isatty(STDIN_FILENO) == 0 || ::isatty(STDOUT_FILENO) == 0) {
    *context.err << "dorsa: console: needs a terminal (stdin and stdout); for scripts use "
                    "`dorsa run`\n";
    return kExitUsage;
  }
  std::setlocale(LC_ALL, "");  // wide characters when the locale is UTF-8, ASCII otherwise
  Console console(options, context);
  return console.run();
}

}  // namespace dorsa::app::console
