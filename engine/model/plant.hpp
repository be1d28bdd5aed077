// The one interface between the control loop and the world, so that the simulator and the real
// orthosis share every line above it. The controller never reads a plant's truth.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "dsl/plan/joints.hpp"
#include "dsl/plan/pads.hpp"
#include "dsl/plan/posture.hpp"

namespace dorsa::engine {

/// What the sensors deliver at one instant: potentiometer angles after the ADC and the 25 Hz
/// filters of §3.2, and the pressure sensors at the six pads.
struct SensorFrame {
  double t_s = 0.0;
  JointVector angle_deg = JointVector::Zero();
  PadForces pad_force_N{};
  std::uint32_t sequence = 0;  ///< increments with every new frame; a stale frame repeats it
};

enum class PlantFault : std::uint8_t {
  none,
  sensor,  ///< a sensor reads out of range or not at all
  link,    ///< the link to the master controller is down or corrupt
  motor,   ///< a motor driver reports a fault
};

struct PlantHealth {
  PlantFault fault = PlantFault::none;
  std::string detail;  ///< for the event log
};

/// How often a plant's sensors convert, and the file that says so (for the message when it is
/// not the control period T).
struct PlantSampling {
  double period_s = 0.0;
  std::string settings_path;
};

class Plant {
 public:
  virtual ~Plant() = default;

  /// The latest sensor frame.
  virtual SensorFrame sense() = 0;

  /// PWM duty cycles in [−1, 1], one per joint, held until the next call.
  virtual void actuate(const JointVector& duty) = 0;

  /// Lets dt_s pass: the simulator integrates; hardware exchanges its frames.
  virtual void advance(double dt_s) = 0;

  virtual PlantHealth health() const = 0;

  /// The sensors' conversion period when the plant has one of its own (checked against T when a
  /// run is prepared, engine/loop/control_period.hpp); none when it samples whenever asked.
  virtual std::optional<PlantSampling> sampling() const { return std::nullopt; }
};

/// What only a simulator knows. Recorded beside the telemetry (to report velocity-estimation
/// error and the patient's real trunk posture) and read by tests — never by a controller.
struct PlantTruth {
  JointVector angle_deg = JointVector::Zero();
  JointVector velocity_deg_s = JointVector::Zero();
  PadForces pad_force_N{};  ///< magnitude of each pad's true force
  TrunkPosture trunk;       ///< the patient's (or dummy's) actual trunk posture
};

class SimulatedPlant : public Plant {
 public:
  virtual PlantTruth truth() const = 0;
};

}  // namespace dorsa::engine
