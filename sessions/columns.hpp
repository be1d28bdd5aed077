// Telemetry columns: their names, types and units, the fixed byte layout of one record, and the
// standard set the control loop fills every tick. Code against names, never positions: a column
// that a plant does not have (no truth on hardware) is simply absent.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dsl/plan/joints.hpp"
#include "dsl/plan/pads.hpp"
#include "dsl/plan/posture.hpp"

namespace dorsa::sessions {

/// Stored types. Time is float64 (0.01 s steps stay exact for days); everything else float32
/// (7 significant digits: 1e-5° at 100°) or int32 for codes, which keeps a record compact.
enum class ColumnType : std::uint8_t { f64, f32, i32 };

std::string_view type_name(ColumnType type);
std::optional<ColumnType> parse_type(std::string_view name);
constexpr std::size_t type_size(ColumnType type) {
  return type == ColumnType::f64 ? 8 : 4;
}

struct Column {
  std::string name;  ///< e.g. "meas_alpha3_deg"
  ColumnType type = ColumnType::f32;
  std::string unit;  ///< e.g. "deg", "deg/s", "N", "s", "" for codes and duty cycles
  bool operator==(const Column&) const = default;
};

/// The columns of a session and where each sits in a record (packed, little-endian, in order).
class Schema {
 public:
  Schema() = default;
  explicit Schema(std::vector<Column> columns);

  const std::vector<Column>& columns() const { return columns_; }
  std::size_t size() const { return columns_.size(); }
  std::size_t record_bytes() const { return record_bytes_; }
  std::size_t offset(std::size_t column) const { return offsets_[column]; }
  std::optional<std::size_t> find(std::string_view name) const;

 private:
  std::vector<Column> columns_;
  std::vector<std::size_t> offsets_;
  std::size_t record_bytes_ = 0;
};

/// Reads column `column` of a packed record as a double.
inline double read_value(const Schema& schema, const std::byte* record, std::size_t column) {
  const std::byte* at = record + schema.offset(column);
  switch (schema.columns()[column].type) {
    case ColumnType::f64: {
      double v;
      std::memcpy(&v, at, sizeof v);
      return v;
    }
    case ColumnType::f32: {
      float v;
      std::memcpy(&v, at, sizeof v);
      return v;
    }
    case ColumnType::i32: {
      std::int32_t v;
      std::memcpy(&v, at, sizeof v);
      return v;
    }
  }
  return 0.0;
}

/// One record being filled by the control loop: allocated once, then set column by column.
/// Columns not set keep their last value (NaN / 0 at first).
class Record {
 public:
  explicit Record(const Schema& schema);

  void set(std::size_t column, double value) {
    std::byte* at = bytes_.data() + schema_->offset(column);
    switch (schema_->columns()[column].type) {
      case ColumnType::f64:
        std::memcpy(at, &value, sizeof value);
        break;
      case ColumnType::f32: {
        const float v = static_cast<float>(value);
        std::memcpy(at, &v, sizeof v);
        break;
      }
      case ColumnType::i32: {
        const std::int32_t v = static_cast<std::int32_t>(value);
        std::memcpy(at, &v, sizeof v);
        break;
      }
    }
  }
  double get(std::size_t column) const { return read_value(*schema_, bytes_.data(), column); }
  std::span<const std::byte> bytes() const { return bytes_; }
  const Schema& schema() const { return *schema_; }

 private:
  const Schema* schema_;
  std::vector<std::byte> bytes_;
};

/// Loop modes as recorded in the `mode` column (agreed with engine/loop).
enum class LoopMode : std::int32_t {
  run = 0,       ///< the therapy advances and is controlled
  paused = 1,    ///< the operator paused: references frozen, control on
  stopping = 2,  ///< a stop profile is bringing the orthosis to rest
  stopped = 3,   ///< at rest after a stop; nothing moves
};
std::string_view mode_name(std::int32_t mode);

/// Which optional groups the standard columns include.
struct ColumnOptions {
  bool simulation_truth = false;  ///< true_*, true_pad*, trunk_*: only a simulated plant has them
};

/// The standard telemetry columns (docs/sessions.md): t_s, segment, mode, hold; per joint in
/// kJointNames order ref_, ref_vel_, meas_, vel_est_, duty_; pad1_N…pad6_N; plan_*; and with
/// truth true_<j>_deg, true_vel_<j>_deg_s, true_pad*_N, trunk_*.
std::vector<Column> standard_columns(ColumnOptions options = {});

/// Indices of the standard columns in a schema; absent ones are nullopt.
struct StandardColumnIds {
  using Id = std::optional<std::size_t>;
  using PerJoint = std::array<Id, kJointCount>;
  using PerPad = std::array<Id, kPadCount>;
  using PerAxis = std::array<Id, kTrunkAxisCount>;

  Id t_s, segment, mode, hold;
  PerJoint ref_deg, ref_vel_deg_s, meas_deg, vel_est_deg_s, duty;
  PerPad pad_N;
  PerAxis plan_deg;
  PerJoint true_deg, true_vel_deg_s;
  PerPad true_pad_N;
  PerAxis trunk_deg;
  /// Σ_j |duty| of each part of the control law (kTermNames order): the term shares.
  std::array<Id, 5> term_duty;

  static StandardColumnIds resolve(const Schema& schema);
};

/// The parts of the control law whose Σ_j |duty| is recorded every tick as `term_<name>_duty`
/// (docs/control.md, "Term shares"): the nominal model's feedforward, the linear terms, the
/// integral, the sliding-mode terms, the disturbance observer.
inline constexpr std::array<std::string_view, 5> kTermNames{"model", "linear", "integral",
                                                            "sliding", "observer"};

/// Names of the standard columns, for code that builds or reads them.
std::string joint_column(std::string_view prefix, std::size_t joint, std::string_view suffix);
std::string pad_column(std::string_view prefix, std::size_t pad);  ///< "pad3_N", "true_pad3_N"
std::string axis_column(std::string_view prefix, TrunkAxis axis);  ///< "plan_flexion_deg"

}  // namespace dorsa::sessions
