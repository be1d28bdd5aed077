// The control loop's costs, measured in one run so that they compare as ratios
// (docs/performance.md has the figures and how they were taken):
//  - BM_ControlTick/<variant>: one tick's control for all 23 joints — the references of a real
//    session (the pad-keeping map's tables, read with a cursor) and ControllerSet::step — without
//    the nominal model (issue 3: < 2 µs);
//  - BM_NominalEvaluate: the nominal model's eq. 11 terms, which the loop evaluates beside it;
//  - BM_ControllerHalfOfTick: references + nominal model + controllers, the loop's own work
//    between Plant::sense() and Plant::actuate();
//  - BM_RawMjStep and BM_PlantAdvance10ms: the plant, at the session's own states;
//  - with --sessions, BM_Session/<body>/<sink>: a whole session in fast mode
//    (Simulation::run) and, in the same iteration, raw mj_step of the same model replayed at that
//    session's states: overhead = session wall time / (plant steps × raw mj_step) (issue 3:
//    ≤ 1.25×). A few seconds an iteration, hence the flag.
//
// The measurements the controllers see are those of a recorded closed-loop run of the same
// therapy (medium dummy, default plant options), so the laws switch as they do on the plant.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/loop/bench_support.hpp"
#include "engine/control/controller_settings.hpp"
#include "engine/plant/nominal_orthosis_model.hpp"

namespace dorsa::engine::bench {
namespace {

constexpr double kT = 0.01;

/// The MuJoCo state mj_step starts from, and the inputs it holds during a step.
struct MjState {
  std::vector<mjtNum> qpos, qvel, act, qacc_warmstart, ctrl, qfrc_applied, xfrc_applied;
  mjtNum time = 0.0;
};

void copy(const mjtNum* from, int n, std::vector<mjtNum>& to) {
  to.assign(from, from + n);
}

MjState capture(const mjModel& m, const mjData& d) {
  MjState s;
  copy(d.qpos, m.nq, s.qpos);
  copy(d.qvel, m.nv, s.qvel);
  copy(d.act, m.na, s.act);
  copy(d.qacc_warmstart, m.nv, s.qacc_warmstart);
  copy(d.ctrl, m.nu, s.ctrl);
  copy(d.qfrc_applied, m.nv, s.qfrc_applied);
  copy(d.xfrc_applied, 6 * m.nbody, s.xfrc_applied);
  s.time = d.time;
  return s;
}

void restore(const MjState& s, mjData& d) {
  const auto put = [](const std::vector<mjtNum>& from, mjtNum* to) {
    if (!from.empty()) std::memcpy(to, from.data(), from.size() * sizeof(mjtNum));
  };
  put(s.qpos, d.qpos);
  put(s.qvel, d.qvel);
  put(s.act, d.act);
  put(s.qacc_warmstart, d.qacc_warmstart);
  put(s.ctrl, d.ctrl);
  put(s.qfrc_applied, d.qfrc_applied);
  put(s.xfrc_applied, d.xfrc_applied);
  d.time = s.time;
}

/// Keeps what a session's ticks saw, and the plant's state every `every` ticks.
class ReplaySink final : public TelemetrySink {
 public:
  ReplaySink(const SimulatedOrthosis& plant, std::size_t every) : plant_(plant), every_(every) {}

  void record(const TickTelemetry& tick) noexcept override {
    t_s.push_back(tick.t_s);
    measured_deg.push_back(tick.measured_deg);
    velocity_deg_s.push_back(tick.velocity_estimate_deg_s);
    duty.push_back(tick.duty);
    pad_force_N.push_back(tick.pad_force_N);
    if (ticks_++ % every_ == 0) states.push_back(capture(plant_.model(), plant_.data()));
  }
  void event(double, LoopEventKind, std::string_view) noexcept override {}

  std::vector<double> t_s;
  std::vector<JointVector> measured_deg, velocity_deg_s, duty;
  std::vector<PadForces> pad_force_N;
  std::vector<MjState> states;

 private:
  const SimulatedOrthosis& plant_;
  std::size_t every_;
  std::size_t ticks_ = 0;
};

/// One closed-loop run of the mixed therapy on the medium dummy, kept for replay.
struct Recording {
  std::unique_ptr<Simulation> simulation;
  std::unique_ptr<ReplaySink> ticks;
};

const Recording& recording() {
  static const Recording r = [] {
    Recording made;
    made.simulation = simulation(plan_of(kMixedTherapy), "medium");
    made.ticks = std::make_unique<ReplaySink>(made.simulation->plant(), 1);
    OperatorCommands commands;
    made.simulation->run(*made.ticks, commands, LoopSettings{});
    return made;
  }();
  return r;
}

ControllerSet controller_set(const std::string& name) {
  auto settings = load_controller(models_dir(), name);
  if (!settings.ok()) fail("cannot load the controller", settings.diagnostics);
  auto set = ControllerSet::create(std::move(*settings.value),
                                   recording().simulation->plant().motors(), kT);
  if (!set.ok()) fail("cannot make the controllers", set.diagnostics);
  return std::move(*set.value);
}

NominalOrthosisModel nominal_model() {
  auto model = NominalOrthosisModel::load(models_dir());
  if (!model.ok()) fail("cannot load the nominal model", model.diagnostics);
  return std::move(*model.value);
}

void keep(ControlOutput& out) {
  benchmark::DoNotOptimize(out.duty.data());
  benchmark::DoNotOptimize(out.velocity_deg_s.data());
  benchmark::ClobberMemory();
}

void BM_ControlTick(benchmark::State& state, const std::string& variant) {
  const Recording& r = recording();
  const ReferenceTrajectory& references = r.simulation->references();
  const ControllerSet set = controller_set(variant);
  NominalOrthosisModel model = nominal_model();
  // The nominal terms of a mid-flexion tick, held: this benchmark leaves the model out.
  const std::size_t mid = r.ticks->t_s.size() / 8;
  const NominalTerms terms = model.evaluate(
      r.ticks->measured_deg[mid], r.ticks->velocity_deg_s[mid], r.ticks->pad_force_N[mid]);
  const std::size_t n = r.ticks->t_s.size();
  ReferenceCursor cursor;
  ReferenceSample sample;
  ControllerState memory;
  ControlOutput out;
  std::size_t k = 0;
  for (auto _ : state) {
    references.at(r.ticks->t_s[k], cursor, sample);
    set.step(memory,
             {sample.position_deg, sample.velocity_deg_s, sample.acceleration_deg_s2,
              r.ticks->measured_deg[k], terms},
             out);
    keep(out);
    if (++k == n) k = 0;
  }
}

void BM_NominalEvaluate(benchmark::State& state) {
  const Recording& r = recording();
  NominalOrthosisModel model = nominal_model();
  NominalTerms terms;
  const std::size_t n = r.ticks->t_s.size();
  std::size_t k = 0;
  for (auto _ : state) {
    model.evaluate(r.ticks->measured_deg[k], r.ticks->velocity_deg_s[k], r.ticks->pad_force_N[k],
                   terms);
    benchmark::DoNotOptimize(terms.bias_N_m.data());
    benchmark::ClobberMemory();
    if (++k == n) k = 0;
  }
}
BENCHMARK(BM_NominalEvaluate);

void BM_ControllerHalfOfTick(benchmark::State& state) {
  const Recording& r = recording();
  const ReferenceTrajectory& references = r.simulation->references();
  const ControllerSet set = controller_set(std::string(kDefaultController));
  NominalOrthosisModel model = nominal_model();
  const std::size_t n = r.ticks->t_s.size();
  ReferenceCursor cursor;
  ReferenceSample sample;
  ControllerState memory;
  ControlOutput out;
  NominalTerms terms;
  std::size_t k = 0;
  for (auto _ : state) {
    references.at(r.ticks->t_s[k], cursor, sample);
    model.evaluate(r.ticks->measured_deg[k], out.velocity_deg_s, r.ticks->pad_force_N[k], terms);
    set.step(memory,
             {sample.position_deg, sample.velocity_deg_s, sample.acceleration_deg_s2,
              r.ticks->measured_deg[k], terms},
             out);
    keep(out);
    if (++k == n) k = 0;
  }
}
BENCHMARK(BM_ControllerHalfOfTick);

/// MuJoCo alone: ten steps (one tick) from each recorded state, the applied forces held.
void BM_RawMjStep10(benchmark::State& state) {
  const Recording& r = recording();
  const mjModel& model = r.simulation->plant().model();
  MjDataPtr data = make_data(model);
  const auto& states = r.ticks->states;
  std::size_t k = 0;
  for (auto _ : state) {
    state.PauseTiming();
    restore(states[k], *data);
    if (++k == states.size()) k = 0;
    state.ResumeTiming();
    for (int s = 0; s < 10; ++s)
      mj_step(&model, data.get());
    benchmark::DoNotOptimize(data->qpos[0]);
  }
}
BENCHMARK(BM_RawMjStep10);

/// The plant's 10 ms (ten steps with motors, straps, the body, filters and one frame), driven
/// by the recorded duties from the same start: it goes through the recorded session again.
void BM_PlantAdvance10ms(benchmark::State& state) {
  const Recording& r = recording();
  auto make = [] {
    auto plant = make_simulated_orthosis(models_dir(), "medium", PlantOptions{});
    if (!plant.ok()) fail("cannot make the plant", plant.diagnostics);
    return std::move(*plant.value);
  };
  std::unique_ptr<SimulatedOrthosis> plant = make();
  const std::size_t n = r.ticks->duty.size();
  std::size_t k = 0;
  for (auto _ : state) {
    plant->actuate(r.ticks->duty[k]);
    plant->advance(kT);
    benchmark::DoNotOptimize(plant->sense());
    if (++k == n) {
      state.PauseTiming();
      plant = make();
      k = 0;
      state.ResumeTiming();
    }
  }
  state.counters["simulated_s_per_wall_s"] =
      benchmark::Counter(kT * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlantAdvance10ms);

enum class SinkKind { counting, recorder };

/// This thread's CPU time: what other processes on the machine do does not count in it.
double thread_cpu_s() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

double wall_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Measures the baseline inside the session, so that both see the same moment of a shared
/// machine: every `every` ticks it puts the plant's state (and its applied forces) into a data of
/// its own, times ten bare mj_steps from there — one tick's worth — and keeps how long all that
/// took, to be taken out of the session's time. Passes every tick on to `inner`.
class InterleavedBaseline final : public TelemetrySink {
 public:
  InterleavedBaseline(const SimulatedOrthosis& plant, TelemetrySink& inner, std::size_t every)
      : plant_(plant), inner_(inner), every_(every), data_(make_data(plant.model())) {}

  void record(const TickTelemetry& tick) noexcept override {
    inner_.record(tick);
    if (ticks_++ % every_ != 0) return;
    const double cpu0 = thread_cpu_s(), wall0 = wall_s();
    restore(capture(plant_.model(), plant_.data()), *data_);
    const double raw_cpu0 = thread_cpu_s(), raw_wall0 = wall_s();
    for (int step = 0; step < kSteps; ++step)
      mj_step(&plant_.model(), data_.get());
    const double cpu1 = thread_cpu_s(), wall1 = wall_s();
    raw_cpu_s_ += cpu1 - raw_cpu0;
    raw_wall_s_ += wall1 - raw_wall0;
    spent_cpu_s_ += cpu1 - cpu0;
    spent_wall_s_ += wall1 - wall0;
    raw_steps_ += kSteps;
  }
  void event(double t_s, LoopEventKind kind, std::string_view message) noexcept override {
    inner_.event(t_s, kind, message);
  }

  /// Mean raw mj_step, CPU and wall; the time this sink took, CPU and wall.
  [[nodiscard]] double raw_cpu_s() const { return raw_cpu_s_ / raw_steps_; }
  [[nodiscard]] double raw_wall_s() const { return raw_wall_s_ / raw_steps_; }
  [[nodiscard]] double spent_cpu_s() const { return spent_cpu_s_; }
  [[nodiscard]] double spent_wall_s() const { return spent_wall_s_; }

 private:
  static constexpr int kSteps = 10;
  const SimulatedOrthosis& plant_;
  TelemetrySink& inner_;
  std::size_t every_;
  MjDataPtr data_;
  std::size_t ticks_ = 0;
  double raw_steps_ = 0.0;
  double raw_cpu_s_ = 0.0, raw_wall_s_ = 0.0, spent_cpu_s_ = 0.0, spent_wall_s_ = 0.0;
};

/// A whole session in fast mode against raw mj_step of the same model at that session's own
/// states, measured in the same run and interleaved with it (InterleavedBaseline). Both are
/// timed in this thread's CPU time (the overhead) and in wall time (what a user waits; the
/// recorder's thread works beside the loop). Manual time: the session's set-up is not in it.
void BM_Session(benchmark::State& state, const std::string& body, SinkKind kind) {
  const Plan plan = plan_of(kMixedTherapy);
  double raw_cpu_s = 0.0, raw_wall_s = 0.0, session_cpu_s = 0.0, session_wall_s = 0.0;
  double simulated_s = 0.0, steps = 0.0, ticks = 0.0;
  std::uint64_t dropped = 0;
  for (auto _ : state) {
    const std::unique_ptr<Simulation> timed = simulation(plan, body);
    OperatorCommands commands;
    std::unique_ptr<TemporaryFolder> folder;
    std::unique_ptr<sessions::SessionRecorder> recorder;
    std::unique_ptr<TelemetrySink> sink;
    if (kind == SinkKind::recorder) {
      folder = std::make_unique<TemporaryFolder>();
      recorder = recorder_for(*timed, kMixedTherapy, folder->path());
      sink = std::make_unique<RecorderSink>(*recorder);
    } else {
      sink = std::make_unique<CountingSink>();
    }
    InterleavedBaseline baseline(timed->plant(), *sink, 10);
    const double cpu0 = thread_cpu_s(), wall0 = wall_s();
    LoopSettings settings;
    settings.attach_check = body != "none";  // the free orthosis's pads touch nothing
    const LoopResult result = timed->run(baseline, commands, settings);
    if (recorder) recorder->finish({sessions::Outcome::completed, 0, {}});  // drains, syncs
    session_cpu_s = thread_cpu_s() - cpu0 - baseline.spent_cpu_s();
    session_wall_s = wall_s() - wall0 - baseline.spent_wall_s();
    state.SetIterationTime(session_wall_s);
    raw_cpu_s = baseline.raw_cpu_s();
    raw_wall_s = baseline.raw_wall_s();
    if (recorder) dropped = recorder->dropped();
    if (result.outcome != LoopOutcome::completed)
      state.SkipWithError(("the session did not complete: " + describe(result.safety)).c_str());
    ticks = static_cast<double>(result.ticks);
    simulated_s = result.duration_s;
    steps = ticks * kT / timed->plant().step_s();
  }
  state.counters["raw_mj_step_us"] = 1e6 * raw_cpu_s;
  state.counters["tick_us"] = 1e6 * session_cpu_s / ticks;
  state.counters["overhead_x"] = session_cpu_s / (steps * raw_cpu_s);
  state.counters["overhead_wall_x"] = session_wall_s / (steps * raw_wall_s);
  state.counters["sim_s_per_wall_s"] = simulated_s / session_wall_s;
  state.counters["raw_sim_s_per_wall_s"] = simulated_s / (steps * raw_wall_s);
  if (kind == SinkKind::recorder) state.counters["dropped"] = static_cast<double>(dropped);
}

}  // namespace
}  // namespace dorsa::engine::bench

int main(int argc, char** argv) {
  using namespace dorsa::engine::bench;
  // Our one flag, taken out before Google Benchmark reads the rest.
  bool sessions = false;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--sessions") == 0)
      sessions = true;
    else
      argv[kept++] = argv[i];
  }
  argc = kept;

  for (const std::string& variant : dorsa::engine::controller_names(models_dir()))
    benchmark::RegisterBenchmark(("BM_ControlTick/" + variant).c_str(), BM_ControlTick, variant);
  if (sessions)
    for (const char* body : {"medium", "none"})
      for (const auto& [name, kind] :
           {std::pair{"counting", SinkKind::counting}, std::pair{"recorder", SinkKind::recorder}})
        benchmark::RegisterBenchmark((std::string("BM_Session/") + body + "/" + name).c_str(),
                                     BM_Session, std::string(body), kind)
            ->UseManualTime()
            ->Iterations(1)
            ->Unit(benchmark::kMillisecond);

  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
