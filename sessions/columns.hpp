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

#include "dsl/plan/control_term.hpp"
#include "dsl/plan/joints.hpp"
#include "dsl/plan/loop_mode.hpp"
#include "dsl/plan/named_enum.hpp"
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

/// The `mode` column holds a LoopMode's code (dsl/plan/loop_mode.hpp, shared with engine/loop).
using dorsa::LoopMode;
using dorsa::mode_name;

/// Which optional groups the standard columns include.
struct ColumnOptions {
  bool simulation_truth = false;  ///< true_*, true_pad*, trunk_*: only a simulated plant has them
  bool shear_cells = false;       ///< pad*_shear_*: only three-axis pad cells read them
};

/// Which plants record a group of columns.
enum class ColumnSource : std::uint8_t {
  every_plant,
  simulation_truth,  ///< the simulator's truth (ColumnOptions::simulation_truth)
  shear_cells,       ///< three-axis pad cells (ColumnOptions::shear_cells)
};

constexpr bool recorded(ColumnSource source, ColumnOptions options) {
  switch (source) {
    case ColumnSource::every_plant:
      return true;
    case ColumnSource::simulation_truth:
      return options.simulation_truth;
    case ColumnSource::shear_cells:
      return options.shear_cells;
  }
  return false;
}

/// The standard telemetry columns come in groups: one column, or one per joint, pad or trunk axis.
enum class StandardColumn : std::uint8_t {
  t_s,
  segment,
  mode,
  hold,
  ref_deg,
  ref_vel_deg_s,
  meas_deg,
  vel_est_deg_s,
  duty,
  pad_N,
  pad_shear_x_N,
  pad_shear_y_N,
  plan_deg,
  term_duty,
  yield_deg,
  true_deg,
  true_vel_deg_s,
  true_pad_N,
  trunk_deg,
  posture_deg,
  stiffness_N_m_per_deg,
  damping_N_m_s_per_deg,
};
enum class ColumnSpan : std::uint8_t { one, joint, pad, axis, term };

struct StandardColumnInfo {
  StandardColumn value;
  std::string_view name;  ///< the group: "ref_deg"
  /// A column is named prefix + element + suffix, the element being a joint ("alpha3"), a pad's
  /// number from 1 ("3"), an axis ("side_flexion") or a part of the control law ("sliding",
  /// kControlTerms); `one` has only the prefix.
  std::string_view prefix, suffix;
  ColumnSpan span;
  ColumnType type;
  std::string_view unit;
  ColumnSource source;
};

/// Add a new standard column here (and to the enum): its names, type and unit in every session,
/// its place in standard_columns() and StandardColumnIds::resolve follow; the compiler then asks
/// for its slot in StandardColumnIds and its value in the app's sink (app/session_sink.cpp).
/// Consecutive per-joint groups are stored joint by joint (ref_theta11_deg, ref_vel_theta11_deg_s,
/// …, then theta12). Order is the files' column order; readers go by name, never position.
inline constexpr std::array kStandardColumns{
    StandardColumnInfo{StandardColumn::t_s, "t_s", "t_s", "", ColumnSpan::one, ColumnType::f64, "s",
                       ColumnSource::every_plant},
    StandardColumnInfo{StandardColumn::segment, "segment", "segment", "", ColumnSpan::one,
                       ColumnType::i32, "", ColumnSource::every_plant},
    StandardColumnInfo{StandardColumn::mode, "mode", "mode", "", ColumnSpan::one, ColumnType::i32,
                       "", ColumnSource::every_plant},
    StandardColumnInfo{StandardColumn::hold, "hold", "hold", "", ColumnSpan::one, ColumnType::i32,
                       "", ColumnSource::every_plant},
    StandardColumnInfo{StandardColumn::ref_deg, "ref_deg", "ref_", "_deg", ColumnSpan::joint,
                       ColumnType::f32, "deg", ColumnSource::every_plant},
    StandardColumnInfo{StandardColumn::ref_vel_deg_s, "ref_vel_deg_s", "ref_vel_", "_deg_s",
                       ColumnSpan::joint, ColumnType::f32, "deg/s", ColumnSource::every_plant},
    StandardColumnInfo{StandardColumn::meas_deg, "meas_deg", "meas_", "_deg", ColumnSpan::joint,
                       ColumnType::f32, "deg", ColumnSource::every_plant},
    StandardColumnInfo{StandardColumn::vel_est_deg_s, "vel_est_deg_s", "vel_est_", "_deg_s",
                       ColumnSpan::joint, ColumnType::f32, "deg/s", ColumnSource::every_plant},
    StandardColumnInfo{StandardColumn::duty, "duty", "duty_", "", ColumnSpan::joint,
                       ColumnType::f32, "", ColumnSource::every_plant},
    StandardColumnInfo{StandardColumn::pad_N, "pad_N", "pad", "_N", ColumnSpan::pad,
                       ColumnType::f32, "N", ColumnSource::every_plant},
    // The shear a three-axis cell reads in the pad's plane, raw as pad*_N is (docs/force.md).
    StandardColumnInfo{StandardColumn::pad_shear_x_N, "pad_shear_x_N", "pad", "_shear_x_N",
                       ColumnSpan::pad, ColumnType::f32, "N", ColumnSource::shear_cells},
    StandardColumnInfo{StandardColumn::pad_shear_y_N, "pad_shear_y_N", "pad", "_shear_y_N",
                       ColumnSpan::pad, ColumnType::f32, "N", ColumnSource::shear_cells},
    StandardColumnInfo{StandardColumn::plan_deg, "plan_deg", "plan_", "_deg", ColumnSpan::axis,
                       ColumnType::f32, "deg", ColumnSource::every_plant},
    // Σ_j |duty| of one part of the law (docs/control.md, "Term shares").
    StandardColumnInfo{StandardColumn::term_duty, "term_duty", "term_", "_duty", ColumnSpan::term,
                       ColumnType::f32, "", ColumnSource::every_plant},
    // The force part's posture offset Δ of eq. 4 (docs/force.md): how far the reference gave way.
    StandardColumnInfo{StandardColumn::yield_deg, "yield_deg", "yield_", "_deg", ColumnSpan::axis,
                       ColumnType::f32, "deg", ColumnSource::every_plant},
    StandardColumnInfo{StandardColumn::true_deg, "true_deg", "true_", "_deg", ColumnSpan::joint,
                       ColumnType::f32, "deg", ColumnSource::simulation_truth},
    StandardColumnInfo{StandardColumn::true_vel_deg_s, "true_vel_deg_s", "true_vel_", "_deg_s",
                       ColumnSpan::joint, ColumnType::f32, "deg/s", ColumnSource::simulation_truth},
    StandardColumnInfo{StandardColumn::true_pad_N, "true_pad_N", "true_pad", "_N", ColumnSpan::pad,
                       ColumnType::f32, "N", ColumnSource::simulation_truth},
    StandardColumnInfo{StandardColumn::trunk_deg, "trunk_deg", "trunk_", "_deg", ColumnSpan::axis,
                       ColumnType::f32, "deg", ColumnSource::simulation_truth},
    // The identification of eq. 5 (engine/identification, docs/force.md): the posture measured
    // from the column's joints, and the trunk's stiffness and damping per axis as identified so
    // far (NaN while an axis is not excited, not observed, or its damping not determined).
    StandardColumnInfo{StandardColumn::posture_deg, "posture_deg", "posture_", "_deg",
                       ColumnSpan::axis, ColumnType::f32, "deg", ColumnSource::every_plant},
    StandardColumnInfo{StandardColumn::stiffness_N_m_per_deg, "stiffness_N_m_per_deg", "stiffness_",
                       "_N_m_per_deg", ColumnSpan::axis, ColumnType::f32, "N·m/deg",
                       ColumnSource::every_plant},
    StandardColumnInfo{StandardColumn::damping_N_m_s_per_deg, "damping_N_m_s_per_deg", "damping_",
                       "_N_m_s_per_deg", ColumnSpan::axis, ColumnType::f32, "N·m·s/deg",
                       ColumnSource::every_plant},
};
static_assert(is_enum_table(kStandardColumns), "kStandardColumns: one row per StandardColumn");

constexpr std::size_t span_size(ColumnSpan span) {
  switch (span) {
    case ColumnSpan::one:
      return 1;
    case ColumnSpan::joint:
      return kJointCount;
    case ColumnSpan::pad:
      return kPadCount;
    case ColumnSpan::axis:
      return kTrunkAxisCount;
    case ColumnSpan::term:
      return kControlTermCount;
  }
  return 0;
}

/// Name of element `element` of a standard group: ("ref_deg", 20) → "ref_alpha3_deg".
std::string standard_column_name(StandardColumn group, std::size_t element = 0);

/// The standard telemetry columns (docs/sessions.md), from kStandardColumns.
std::vector<Column> standard_columns(ColumnOptions options = {});

/// Indices of the standard columns in a schema; absent ones are nullopt.
struct StandardColumnIds {
  using Id = std::optional<std::size_t>;
  using PerJoint = std::array<Id, kJointCount>;
  using PerPad = std::array<Id, kPadCount>;
  using PerAxis = std::array<Id, kTrunkAxisCount>;

  Id t_s, segment, mode, hold;
  PerJoint ref_deg, ref_vel_deg_s, meas_deg, vel_est_deg_s, duty;
  PerPad pad_N, pad_shear_x_N, pad_shear_y_N;
  PerAxis plan_deg;
  PerAxis yield_deg;
  PerJoint true_deg, true_vel_deg_s;
  PerPad true_pad_N;
  PerAxis trunk_deg;
  PerAxis posture_deg, stiffness_N_m_per_deg, damping_N_m_s_per_deg;
  std::array<Id, kControlTermCount> term_duty;  ///< kControlTerms order

  /// The ids of one group, span_size(its span) of them.
  std::span<Id> of(StandardColumn group);
  std::span<const Id> of(StandardColumn group) const {
    return const_cast<StandardColumnIds*>(this)->of(group);
  }

  static StandardColumnIds resolve(const Schema& schema);
};

/// Names of the standard columns, for code that builds or reads them.
std::string joint_column(std::string_view prefix, std::size_t joint, std::string_view suffix);
std::string pad_column(std::string_view prefix, std::size_t pad);  ///< "pad3_N", "true_pad3_N"
std::string axis_column(std::string_view prefix, TrunkAxis axis);  ///< "plan_flexion_deg"

}  // namespace dorsa::sessions
