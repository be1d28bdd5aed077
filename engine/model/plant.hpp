// The one interface between the control loop and the world, so that the simulator and the real
// orthosis share every line above it. The controller never reads a plant's truth.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>

#include "dsl/plan/joints.hpp"
#include "dsl/plan/pads.hpp"
#include "dsl/plan/posture.hpp"

namespace dorsa::engine {

/// What the sensors deliver at one instant: potentiometer angles after the ADC and the 25 Hz
/// filters of §3.2, and the force cells at the six pads. The prototype's cells read the force
/// along the skin's normal only; three-axis cells (the multi-directional load cells of §2.2) also
/// read the shear in the pad's plane, along the pad's own x and y axes (docs/force.md).
struct SensorFrame {
  double t_s = 0.0;
  JointVector angle_deg = JointVector::Zero();
  PadForces pad_force_N{};  ///< normal: + the pad presses on the body
  PadForces pad_shear_x_N{};
  PadForces pad_shear_y_N{};
  bool pad_shear_sensed = false;  ///< three-axis cells: the two shear channels are readings
  std::uint32_t sequence = 0;     ///< increments with every new frame; a stale frame repeats it
};

/// The force each pad's cell is loaded with, in its own axes (before the measurement chain).
struct PadCellForces {
  PadForces normal_N{};
  PadForces shear_x_N{};
  PadForces shear_y_N{};
};

enum class PlantFault : std::uint8_t {
  none,
  sensor,  ///< a sensor reads out of range or not at all
  link,    ///< the link to the master controller is down or corrupt
  motor,   ///< a motor driver reports a fault
};

/// A plant's account of its fault, for the event log, in fixed storage: the loop copies the
/// plant's health every tick and must not allocate to do so (therapy_loop.hpp). Longer text is
/// cut at a character boundary.
class FaultDetail {
 public:
  static constexpr std::size_t kCapacity = 160;

  FaultDetail() = default;
  /// Implicit, as from a string: `health.detail = fmt::format(...)` keeps working.
  FaultDetail(std::string_view text) { assign(text); }  // NOLINT(google-explicit-constructor)
  /// From a std::string too (a plant keeps its last error as one): one conversion, not two.
  FaultDetail(const std::string& text) { assign(text); }  // NOLINT(google-explicit-constructor)
  FaultDetail(const char* text) : FaultDetail(std::string_view(text)) {}  // NOLINT
  FaultDetail& operator=(std::string_view text) {
    assign(text);
    return *this;
  }
  FaultDetail& operator=(const std::string& text) { return *this = std::string_view(text); }
  FaultDetail& operator=(const char* text) { return *this = std::string_view(text); }

  [[nodiscard]] std::string_view view() const { return {chars_.data(), size_}; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  friend bool operator==(const FaultDetail& a, const FaultDetail& b) {
    return a.view() == b.view();
  }
  friend std::ostream& operator<<(std::ostream& out, const FaultDetail& d) {
    return out << d.view();
  }

 private:
  void assign(std::string_view text) {
    std::size_t n = std::min(text.size(), kCapacity);
    // Never half a UTF-8 character: back off continuation bytes (10xxxxxx) at the cut.
    if (n < text.size())
      while (n > 0 && (static_cast<unsigned char>(text[n]) & 0xC0) == 0x80)
        --n;
    std::copy_n(text.data(), n, chars_.data());
    size_ = n;
  }

  std::array<char, kCapacity> chars_{};
  std::size_t size_ = 0;
};

/// How a plant's drive is stopped (IEC 60204-1 stop categories).
enum class DriveStop : std::uint8_t {
  cut,         ///< category 0: power removed at once, the shorted windings brake (emergency)
  controlled,  ///< category 1: brought to rest under control, then power removed
};

/// What the loop asks of the joints in one tick, for a plant whose controllers run elsewhere.
struct JointReferences {
  const JointVector& position_deg;
  const JointVector& velocity_deg_s;
  bool hold = false;    ///< inside a hold segment
  bool paused = false;  ///< the plan is paused (operator or force hold)
};

struct PlantHealth {
  PlantFault fault = PlantFault::none;
  FaultDetail detail;  ///< for the event log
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

  /// The references of this tick. A plant whose joint controllers run on its own hardware (the
  /// master controller of §3.2, device/) sends them on; the simulator ignores them: there the
  /// loop's controllers drive the motors through actuate().
  virtual void follow(const JointReferences& /*references*/) {}

  /// The loop has cut the drive (its actuate(0) reaches a simulator's motors directly).
  virtual void stop_drive(DriveStop /*how*/) {}

  /// For a plant that controls itself: the reference its latest frame's angles were controlled
  /// to (the link's delay makes it an older one than the loop's), so that a tracking error pairs
  /// each measurement with its own reference. Null: the loop's current reference.
  virtual const JointVector* answered_reference() const { return nullptr; }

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
