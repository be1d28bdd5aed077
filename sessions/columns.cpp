#include "sessions/columns.hpp"

#include <limits>

#include <fmt/format.h>

namespace dorsa::sessions {

std::string_view type_name(ColumnType type) {
  switch (type) {
    case ColumnType::f64:
      return "f64";
    case ColumnType::f32:
      return "f32";
    case ColumnType::i32:
      return "i32";
  }
  return "?";
}

std::optional<ColumnType> parse_type(std::string_view name) {
  if (name == "f64") return ColumnType::f64;
  if (name == "f32") return ColumnType::f32;
  if (name == "i32") return ColumnType::i32;
  return std::nullopt;
}

Schema::Schema(std::vector<Column> columns) : columns_(std::move(columns)) {
  offsets_.reserve(columns_.size());
  for (const Column& c : columns_) {
    offsets_.push_back(record_bytes_);
    record_bytes_ += type_size(c.type);
  }
}

std::optional<std::size_t> Schema::find(std::string_view name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i].name == name) return i;
  return std::nullopt;
}

Record::Record(const Schema& schema) : schema_(&schema), bytes_(schema.record_bytes()) {
  for (std::size_t i = 0; i < schema.size(); ++i)
    set(i, schema.columns()[i].type == ColumnType::i32 ? 0.0
                                                       : std::numeric_limits<double>::quiet_NaN());
}

std::string_view mode_name(std::int32_t mode) {
  switch (static_cast<LoopMode>(mode)) {
    case LoopMode::run:
      return "run";
    case LoopMode::paused:
      return "paused";
    case LoopMode::stopping:
      return "stopping";
    case LoopMode::stopped:
      return "stopped";
  }
  return "unknown";
}

std::string joint_column(std::string_view prefix, std::size_t joint, std::string_view suffix) {
  return fmt::format("{}{}{}", prefix, kJointNames[joint], suffix);
}

std::string pad_column(std::string_view prefix, std::size_t pad) {
  return fmt::format("{}pad{}_N", prefix, pad + 1);
}

std::string axis_column(std::string_view prefix, TrunkAxis axis) {
  return fmt::format("{}{}_deg", prefix, axis_name(axis));
}

std::vector<Column> standard_columns(ColumnOptions options) {
  std::vector<Column> c;
  c.push_back({"t_s", ColumnType::f64, "s"});
  c.push_back({"segment", ColumnType::i32, ""});
  c.push_back({"mode", ColumnType::i32, ""});
  c.push_back({"hold", ColumnType::i32, ""});
  for (std::size_t j = 0; j < kJointCount; ++j) {
    c.push_back({joint_column("ref_", j, "_deg"), ColumnType::f32, "deg"});
    c.push_back({joint_column("ref_vel_", j, "_deg_s"), ColumnType::f32, "deg/s"});
    c.push_back({joint_column("meas_", j, "_deg"), ColumnType::f32, "deg"});
    c.push_back({joint_column("vel_est_", j, "_deg_s"), ColumnType::f32, "deg/s"});
    c.push_back({joint_column("duty_", j, ""), ColumnType::f32, ""});
  }
  for (std::size_t p = 0; p < kPadCount; ++p)
    c.push_back({pad_column("", p), ColumnType::f32, "N"});
  for (TrunkAxis a : kTrunkAxes)
    c.push_back({axis_column("plan_", a), ColumnType::f32, "deg"});
  for (std::string_view term : kTermNames)
    c.push_back({fmt::format("term_{}_duty", term), ColumnType::f32, ""});
  if (options.simulation_truth) {
    for (std::size_t j = 0; j < kJointCount; ++j) {
      c.push_back({joint_column("true_", j, "_deg"), ColumnType::f32, "deg"});
      c.push_back({joint_column("true_vel_", j, "_deg_s"), ColumnType::f32, "deg/s"});
    }
    for (std::size_t p = 0; p < kPadCount; ++p)
      c.push_back({pad_column("true_", p), ColumnType::f32, "N"});
    for (TrunkAxis a : kTrunkAxes)
      c.push_back({axis_column("trunk_", a), ColumnType::f32, "deg"});
  }
  return c;
}

StandardColumnIds StandardColumnIds::resolve(const Schema& schema) {
  StandardColumnIds ids;
  ids.t_s = schema.find("t_s");
  ids.segment = schema.find("segment");
  ids.mode = schema.find("mode");
  ids.hold = schema.find("hold");
  for (std::size_t j = 0; j < kJointCount; ++j) {
    ids.ref_deg[j] = schema.find(joint_column("ref_", j, "_deg"));
    ids.ref_vel_deg_s[j] = schema.find(joint_column("ref_vel_", j, "_deg_s"));
    ids.meas_deg[j] = schema.find(joint_column("meas_", j, "_deg"));
    ids.vel_est_deg_s[j] = schema.find(joint_column("vel_est_", j, "_deg_s"));
    ids.duty[j] = schema.find(joint_column("duty_", j, ""));
    ids.true_deg[j] = schema.find(joint_column("true_", j, "_deg"));
    ids.true_vel_deg_s[j] = schema.find(joint_column("true_vel_", j, "_deg_s"));
  }
  for (std::size_t p = 0; p < kPadCount; ++p) {
    ids.pad_N[p] = schema.find(pad_column("", p));
    ids.true_pad_N[p] = schema.find(pad_column("true_", p));
  }
  for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
    ids.plan_deg[a] = schema.find(axis_column("plan_", kTrunkAxes[a]));
    ids.trunk_deg[a] = schema.find(axis_column("trunk_", kTrunkAxes[a]));
  }
  for (std::size_t k = 0; k < kTermNames.size(); ++k)
    ids.term_duty[k] = schema.find(fmt::format("term_{}_duty", kTermNames[k]));
  return ids;
}

}  // namespace dorsa::sessions
