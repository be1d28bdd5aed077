// What the loop's benchmarks share: the models, therapies checked against the pad-keeping map,
// simulations made from them, and two sinks — one that does the least a sink can, and one that
// records the session for real (sessions/recorder.hpp), as `dorsa run` does.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>

#include "app/session_sink.hpp"
#include "dsl/dsl.hpp"
#include "engine/loop/simulation.hpp"
#include "engine/loop/telemetry_sink.hpp"
#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "sessions/columns.hpp"
#include "sessions/recorder.hpp"

namespace dorsa::engine::bench {

inline std::filesystem::path models_dir() {
  if (const char* env = std::getenv("DORSA_MODELS")) return env;
  return std::filesystem::path{DORSA_SOURCE_DIR} / "models";
}

/// A benchmark without its models cannot measure anything: say why and stop.
[[noreturn]] inline void fail(std::string_view what, const Diagnostics& diagnostics) {
  std::fprintf(stderr, "%.*s\n", static_cast<int>(what.size()), what.data());
  for (const Diagnostic& d : diagnostics)
    std::fprintf(stderr, "  %s:%u: %s\n", d.path.c_str(), d.line, d.message.c_str());
  std::exit(2);
}

inline const PadConsistentKinematicMap& pad_map() {
  static const PadConsistentKinematicMap map = [] {
    auto loaded = PadConsistentKinematicMap::load(models_dir());
    if (!loaded.ok()) fail("cannot load the kinematic map", loaded.diagnostics);
    return std::move(*loaded.value);
  }();
  return map;
}

inline Plan plan_of(std::string_view script, std::string_view path = "bench.dorsa") {
  const dsl::CheckOptions options{.patient = nullptr, .kinematics = &pad_map()};
  Result<Plan> plan = dsl::check_script(script, path, options);
  if (!plan.ok()) fail("the benchmark's therapy does not check", plan.diagnostics);
  return std::move(*plan.value);
}

/// A minute of therapy (64 s) over every axis, with holds: the session the benchmarks time.
inline constexpr std::string_view kMixedTherapy =
    "therapy \"benchmark: one minute over every axis\"\n"
    "flexion 20 deg in 8 s\n"
    "hold 2 s\n"
    "neutral in 8 s\n"
    "rotation left 15 deg in 6 s\n"
    "rotation right 15 deg in 10 s\n"
    "neutral in 6 s\n"
    "side flexion left 10 deg in 5 s\n"
    "neutral in 5 s\n"
    "combined in 6 s { flexion 15 deg  rotation left 8 deg }\n"
    "hold 2 s\n"
    "neutral in 6 s\n";

/// `minutes` of a 20 s flexion-and-return block (repeat counts go to 100: nested repeats).
inline std::string long_therapy(int minutes) {
  std::ostringstream script;
  script << "therapy \"benchmark: " << minutes << " minutes\"\n"
         << "repeat " << minutes << " {\n"
         << "  repeat 3 {\n"
         << "    flexion 20 deg in 8 s\n"
         << "    hold 2 s\n"
         << "    neutral in 8 s\n"
         << "    hold 2 s\n"
         << "  }\n"
         << "}\n";
  return script.str();
}

inline std::unique_ptr<Simulation> simulation(const Plan& plan, std::string_view body,
                                              const PlantOptions& options = {}) {
  SimulationSpec spec;
  spec.models_dir = models_dir();
  spec.body = std::string(body);
  spec.plant = options;
  auto made = Simulation::prepare(plan, pad_map(), spec);
  if (!made.ok()) fail("cannot set up the simulation", made.diagnostics);
  return std::move(*made.value);
}

/// The least a sink can do: keep one number of every tick, so the record is not dead code.
class CountingSink final : public TelemetrySink {
 public:
  void record(const TickTelemetry& tick) noexcept override {
    ++ticks_;
    duty_sum_ += tick.duty[0];
  }
  void event(double, LoopEventKind, std::string_view) noexcept override { ++events_; }
  [[nodiscard]] std::uint64_t ticks() const { return ticks_; }
  [[nodiscard]] double checksum() const { return duty_sum_; }

 private:
  std::uint64_t ticks_ = 0, events_ = 0;
  double duty_sum_ = 0.0;
};

/// Records every tick through the app's own session sink (app/session_sink.cpp, compiled into
/// the benchmark) and the real SessionRecorder: its ring, its thread, its files.
using RecorderSink = app::SessionSink;

/// A session recorder for a simulation, writing under `root`.
inline std::unique_ptr<sessions::SessionRecorder> recorder_for(const Simulation& sim,
                                                               std::string_view script,
                                                               const std::filesystem::path& root) {
  sessions::SessionInfo info;
  info.software_version = "bench";
  info.therapy = sim.plan().name;
  info.script_path = "bench.dorsa";
  info.script_text = std::string(script);
  info.plant = "sim";
  info.plant_model = sim.spec().body;
  info.controller = sim.controllers().name();
  info.seed = sim.spec().plant.seed;
  info.control_period_s = sim.spec().period_s;
  std::unique_ptr<sessions::SessionRecorder> recorder;
  const sessions::Status status = sessions::SessionRecorder::create(
      root, info, sessions::standard_columns({.simulation_truth = true}), {}, recorder);
  if (!status.ok()) {
    std::fprintf(stderr, "cannot record under %s: %s\n", root.c_str(), status.error.c_str());
    std::exit(2);
  }
  return recorder;
}

/// A fresh private folder under the system's temporary directory, removed by the destructor.
class TemporaryFolder {
 public:
  TemporaryFolder() {
    std::string pattern = (std::filesystem::temp_directory_path() / "dorsa-bench-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) {
      std::perror("mkdtemp");
      std::exit(2);
    }
    path_ = pattern;
  }
  ~TemporaryFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace dorsa::engine::bench
