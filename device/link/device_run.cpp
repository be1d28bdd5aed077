#include "device/link/device_run.hpp"

#include <algorithm>
#include <cmath>

#include "engine/control/controller_settings.hpp"
#include "engine/plant/joint_motors.hpp"
#include "engine/safety/safety_settings.hpp"

namespace dorsa::device {
namespace {

template <class T, class U>
Result<T> fail_with(Result<U>& failed) {
  return Result<T>::failure(std::move(failed.diagnostics));
}

}  // namespace

DeviceRun::DeviceRun(Plan plan, DeviceSpec spec, const JointLimits& limits,
                     engine::ReferenceTrajectory references, engine::NominalOrthosisModel nominal,
                     engine::ControllerSet controllers, engine::SafetySettings safety,
                     const KinematicMap& map, engine::ForceSettings force)
    : plan_(std::move(plan)),
      spec_(std::move(spec)),
      limits_(limits),
      references_(std::move(references)),
      nominal_(std::move(nominal)),
      controllers_(std::move(controllers)),
      safety_(safety),
      map_(&map),
      force_(force) {}

Result<std::unique_ptr<DeviceRun>> DeviceRun::prepare(const Plan& plan, const KinematicMap& map,
                                                      const DeviceSpec& spec) {
  using Out = std::unique_ptr<DeviceRun>;
  Result<engine::ReferenceTrajectory> references = engine::ReferenceTrajectory::build(plan, map);
  if (!references.ok()) return fail_with<Out>(references);
  Result<engine::ControllerSettings> settings =
      engine::load_controller(spec.models_dir, spec.controller);
  if (!settings.ok()) return fail_with<Out>(settings);
  Result<engine::JointMotors> motors =
      engine::load_joint_motors(spec.models_dir / std::string(engine::kMotorsFile));
  if (!motors.ok()) return fail_with<Out>(motors);
  Result<engine::ControllerSet> controllers =
      engine::ControllerSet::create(std::move(*settings.value), *motors.value, spec.link.period_s);
  if (!controllers.ok()) return fail_with<Out>(controllers);
  Result<engine::NominalOrthosisModel> nominal =
      engine::NominalOrthosisModel::load(spec.models_dir);
  if (!nominal.ok()) return fail_with<Out>(nominal);
  Result<engine::SafetySettings> safety =
      engine::load_safety_settings(spec.models_dir / std::string(engine::kSafetySettingsFile));
  if (!safety.ok()) return fail_with<Out>(safety);
  Result<engine::ForceSettings> force =
      engine::load_force_settings(spec.models_dir / std::string(engine::kForceSettingsFile));
  if (!force.ok()) return fail_with<Out>(force);
  // A silence of the line is the link watchdog's to judge, in wall time (it rides through up to
  // its time, then faults with the link's own reason). Counted in ticks it would misjudge: a
  // loop that fell behind runs its late ticks back to back, each finding the same frame, so the
  // count races ahead of the time. It stays as a backstop, ten watchdogs long.
  engine::SafetySettings judged = *safety.value;
  const auto watchdog_ticks =
      static_cast<std::uint32_t>(std::ceil(spec.link.watchdog_s / spec.link.period_s));
  judged.max_stale_frames = std::max(judged.max_stale_frames, 10 * watchdog_ticks);
  return Result<Out>::success(Out(new DeviceRun(
      plan, spec, map.limits(), std::move(*references.value), std::move(*nominal.value),
      std::move(*controllers.value), judged, map, *force.value)));
}

ConnectStatus DeviceRun::connect() {
  std::unique_ptr<SerialPort> port;
  const PortStatus opened = SerialPort::open(spec_.port, spec_.baud, port);
  if (!opened.ok()) return {opened.error, opened.message};
  link_ = std::make_unique<MasterLink>(std::move(port), spec_.link);
  std::string failed = link_->handshake(controllers_.settings(), limits_);
  if (!failed.empty()) return {PortError::none, std::move(failed)};
  return {};
}

engine::LoopResult DeviceRun::run(engine::TelemetrySink& sink, engine::OperatorCommands& commands,
                                  engine::LoopSettings settings) {
  // The loop ticks at the controllers' T (dsl/plan/control_period.hpp), the link's period too.
  settings.realtime = true;
  engine::SafetySupervisor supervisor(safety_, limits_);
  link_->start();
  const engine::LoopParts parts{plan_,      references_, *link_,   nullptr, nominal_, controllers_,
                                supervisor, sink,        commands, map_,    &force_};
  return engine::run_therapy(parts, settings);
}

}  // namespace dorsa::device
