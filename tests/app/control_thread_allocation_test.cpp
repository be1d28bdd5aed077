// The control loop allocates nothing once started (engine/loop/therapy_loop.hpp): checked on the
// real path of `dorsa run --sim` — the MuJoCo orthosis, the controllers, the supervisor, the
// session sink and recorder — with this binary's global operator new counting every allocation
// made on the control thread from the end of the first tick to the end of the run. The recorder's
// own thread may allocate (it writes files); it is not counted.
#include <array>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <new>
#include <string>
#include <string_view>
#include <thread>

#include <gtest/gtest.h>

#include "app/session_sink.hpp"
#include "dsl/dsl.hpp"
#include "engine/identification/trunk_impedance_estimator.hpp"
#include "engine/loop/simulation.hpp"
#include "engine/loop/therapy_loop.hpp"
#include "engine/plant/pad_consistent_kinematic_map.hpp"
#include "sessions/recorder.hpp"

namespace {

// Counting is per thread: only the thread that arms it is watched.
thread_local bool t_counting = false;
thread_local std::size_t t_allocations = 0;
thread_local std::array<std::size_t, 8> t_first_sizes{};

void* allocate(std::size_t size, std::size_t alignment = 0) {
  if (t_counting) {
    if (t_allocations < t_first_sizes.size()) t_first_sizes[t_allocations] = size;
    ++t_allocations;
  }
  if (size == 0) size = 1;
  void* p = alignment > alignof(std::max_align_t)
                ? std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment)
                : std::malloc(size);
  return p;
}

}  // namespace

void* operator new(std::size_t size) {
  if (void* p = allocate(size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  if (void* p = allocate(size)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return allocate(size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return allocate(size);
}
void* operator new(std::size_t size, std::align_val_t a) {
  if (void* p = allocate(size, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t a) {
  if (void* p = allocate(size, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
// These operator new allocate with malloc, so free is the matching release; GCC sees only
// "operator new ... free" and warns.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace dorsa {
namespace {

namespace fs = std::filesystem;

/// Arms the counter at the end of the first tick's record and forwards to the real sink.
class CountingSink final : public engine::TelemetrySink {
 public:
  explicit CountingSink(engine::TelemetrySink& inner) : inner_(inner) {}
  void record(const engine::TickTelemetry& tick) noexcept override {
    inner_.record(tick);
    t_counting = true;  // start-up is over: from here on, nothing may allocate
  }
  void event(double t_s, engine::LoopEventKind kind, std::string_view message) noexcept override {
    inner_.event(t_s, kind, message);
  }

 private:
  engine::TelemetrySink& inner_;
};

/// The real plant, which reports a motor fault with a long account from `fault_at_s` on, as the
/// device link reports a driver's: the loop then copies that health every tick of its tail.
class FaultingPlant final : public engine::SimulatedPlant {
 public:
  FaultingPlant(engine::SimulatedPlant& real, double fault_at_s)
      : real_(real), fault_at_s_(fault_at_s) {}
  engine::SensorFrame sense() override {
    const engine::SensorFrame f = real_.sense();
    if (f.t_s >= fault_at_s_ && health_.fault == engine::PlantFault::none) {
      health_.fault = engine::PlantFault::motor;
      health_.detail =
          "motor driver 7 (theta21) reports over-current and has switched itself off; the "
          "orthosis cannot hold that arm";
    }
    return f;
  }
  void actuate(const JointVector& duty) override { real_.actuate(duty); }
  void advance(double dt_s) override { real_.advance(dt_s); }
  engine::PlantHealth health() const override {
    return health_.fault != engine::PlantFault::none ? health_ : real_.health();
  }
  engine::PlantTruth truth() const override { return real_.truth(); }

 private:
  engine::SimulatedPlant& real_;
  double fault_at_s_;
  engine::PlantHealth health_;
};

class ControlThreadAllocations : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("dorsa-alloc-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
             "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  /// Runs `text` on the simulated orthosis with `body`, recorded as `dorsa run` records it;
  /// fault_at_s > 0 makes the plant report a fault then. Returns the allocations counted.
  std::size_t run(const std::string& text, const std::string& body, double fault_at_s,
                  engine::LoopOutcome expected) {
    const fs::path models = DORSA_SOURCE_DIR "/models";
    Result<engine::PadConsistentKinematicMap> map = engine::PadConsistentKinematicMap::load(models);
    if (!map.ok()) {
      ADD_FAILURE() << "the kinematic map does not load";
      return 1;
    }
    const Result<Plan> plan =
        dsl::check_script(text, "alloc.dorsa", dsl::CheckOptions{nullptr, &*map.value});
    if (!plan.ok()) {
      ADD_FAILURE() << plan.diagnostics.at(0).message;
      return 1;
    }
    engine::SimulationSpec spec;
    spec.models_dir = models;
    spec.body = body;
    Result<std::unique_ptr<engine::Simulation>> prepared =
        engine::Simulation::prepare(*plan.value, *map.value, spec);
    if (!prepared.ok()) {
      ADD_FAILURE() << prepared.diagnostics.at(0).message;
      return 1;
    }
    engine::Simulation& sim = **prepared.value;

    sessions::SessionInfo info;
    info.software_version = "test";
    info.therapy = plan.value->name;
    info.script_path = "alloc.dorsa";
    info.script_text = text;
    info.plant = "sim";
    info.plant_model = body;
    info.controller = spec.controller;
    std::unique_ptr<sessions::SessionRecorder> recorder;
    const sessions::Status created = sessions::SessionRecorder::create(
        root_, info, sessions::standard_columns({.simulation_truth = true}), {}, recorder);
    EXPECT_TRUE(created.ok()) << created.error;
    // The identification of eq. 5 on the same ticks, as `dorsa run` feeds it.
    Result<engine::TrunkImpedanceEstimator> identification =
        engine::TrunkImpedanceEstimator::make(*map.value, engine::IdentificationSettings{}, 0.01);
    EXPECT_TRUE(identification.ok());
    app::SessionSink session_sink(*recorder, &*identification.value);
    CountingSink sink(session_sink);
    engine::OperatorCommands commands;

    FaultingPlant plant(sim.plant(), fault_at_s > 0.0 ? fault_at_s : 1e9);
    engine::SafetySupervisor supervisor(sim.safety(), sim.joint_limits());
    const engine::LoopParts parts{
        sim.plan(),        sim.references(), plant, &plant,  sim.plant().nominal_model(),
        sim.controllers(), supervisor,       sink,  commands};
    t_allocations = 0;
    const engine::LoopResult result = engine::run_therapy(parts, engine::LoopSettings{});
    t_counting = false;
    const std::size_t counted = t_allocations;

    EXPECT_EQ(result.outcome, expected);
    EXPECT_GT(result.ticks, 100u);
    EXPECT_EQ(recorder->dropped(), 0u);
    EXPECT_TRUE(recorder->finish({sessions::Outcome::completed, 0, {}}).ok());
    for (std::size_t i = 0; i < std::min(counted, t_first_sizes.size()); ++i)
      ADD_FAILURE() << "allocation " << i + 1 << " on the control thread: " << t_first_sizes[i]
                    << " bytes";
    return counted;
  }

  fs::path root_;
};

TEST_F(ControlThreadAllocations, TheCounterSeesThisThreadsAllocationsAndNoOtherThreads) {
  t_allocations = 0;
  t_counting = true;
  auto text = std::make_unique<std::string>(100, 'x');  // the string and its heap buffer
  std::size_t other_thread = 0;
  std::thread([&] {
    auto elsewhere = std::make_unique<int>(1);
    other_thread = t_allocations;
  }).join();
  t_counting = false;
  EXPECT_GE(t_allocations, 2u);
  EXPECT_EQ(other_thread, 0u);
}

TEST_F(ControlThreadAllocations, NoneDuringATherapyOnTheMujocoOrthosis) {
  // Moves on all three axes, holds, a repeat: every kind of segment and its events.
  const std::size_t counted =
      run("therapy \"alloc\"\n"
          "repeat 2 {\n"
          "  combined in 8 s {\n    flexion 20 deg\n    rotation left 5 deg\n  }\n"
          "  hold 1 s\n"
          "  neutral in 8 s\n"
          "}\n",
          "medium", 0.0, engine::LoopOutcome::completed);
  EXPECT_EQ(counted, 0u);
}

TEST_F(ControlThreadAllocations, NoneWhenAPlantFaultCutsTheDriveAndItsAccountIsLogged) {
  // The fault's long account is copied with the plant's health on every tick of the tail.
  const std::size_t counted = run("therapy \"fault\"\nflexion 20 deg in 8 s\nneutral in 8 s\n",
                                  "volunteer1", 2.0, engine::LoopOutcome::fault);
  EXPECT_EQ(counted, 0u);
}

}  // namespace
}  // namespace dorsa
