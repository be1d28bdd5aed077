// A therapy on the real orthosis (or the emulated master), put together like engine::Simulation:
// the references through the pad-keeping map, the controller variant (its gains go to the
// master), the supervisor, and the link. What `dorsa run --device` and the console share.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "device/link/master_link.hpp"
#include "dsl/plan/diagnostic.hpp"
#include "dsl/plan/kinematic_map.hpp"
#include "dsl/plan/plan.hpp"
#include "engine/control/controller_set.hpp"
#include "engine/force/force_settings.hpp"
#include "engine/loop/therapy_loop.hpp"
#include "engine/plant/nominal_orthosis_model.hpp"
#include "engine/safety/safety_supervisor.hpp"
#include "engine/trajectory/reference_trajectory.hpp"

namespace dorsa::device {

struct DeviceSpec {
  std::filesystem::path models_dir;
  std::filesystem::path port;  ///< e.g. /dev/ttyUSB0, or the link master-sim made
  std::uint32_t baud = 115200;
  std::string controller{engine::kDefaultController};
  LinkSettings link;
};

struct ConnectStatus {
  PortError port_error = PortError::none;  ///< the port could not be opened
  std::string message;                     ///< empty: connected; else one line, where and why
  bool ok() const { return message.empty(); }
};

class DeviceRun {
 public:
  /// Loads everything the spec names (no I/O on the port yet). Errors as diagnostics. `map` must
  /// outlive the run: the force yield and the return to neutral evaluate it.
  [[nodiscard]] static Result<std::unique_ptr<DeviceRun>> prepare(const Plan& plan,
                                                                  const KinematicMap& map,
                                                                  const DeviceSpec& spec);

  /// Opens the port and shakes hands: versions, configuration, pads, start.
  ConnectStatus connect();

  /// Runs the therapy once in real time (settings.realtime is forced: the master keeps time).
  engine::LoopResult run(engine::TelemetrySink& sink, engine::OperatorCommands& commands,
                         engine::LoopSettings settings);

  [[nodiscard]] const Plan& plan() const { return plan_; }
  [[nodiscard]] const engine::ControllerSet& controllers() const { return controllers_; }
  [[nodiscard]] const DeviceSpec& spec() const { return spec_; }
  /// The supervisor's settings, with the link's backstop on stale frames.
  [[nodiscard]] const engine::SafetySettings& safety() const { return safety_; }
  /// Valid after connect() until disconnect().
  [[nodiscard]] MasterLink& link() { return *link_; }
  /// Closes the port (after the run), so that another run can open it.
  void disconnect() { link_.reset(); }

 private:
  DeviceRun(Plan plan, DeviceSpec spec, const JointLimits& limits,
            engine::ReferenceTrajectory references, engine::NominalOrthosisModel nominal,
            engine::ControllerSet controllers, engine::SafetySettings safety,
            const KinematicMap& map, engine::ForceSettings force);

  Plan plan_;
  DeviceSpec spec_;
  JointLimits limits_;
  engine::ReferenceTrajectory references_;
  engine::NominalOrthosisModel nominal_;
  engine::ControllerSet controllers_;
  engine::SafetySettings safety_;
  const KinematicMap* map_;
  engine::ForceSettings force_;
  std::unique_ptr<MasterLink> link_;
};

}  // namespace dorsa::device
