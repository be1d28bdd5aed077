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

std::string joint_column(std::string_view prefix, std::size_t joint, std::string_view suffix) {
  return fmt::format("{}{}{}", prefix, kJointNames[joint], suffix);
}

std::string pad_column(std::string_view prefix, std::size_t pad) {
  return fmt::format("{}pad{}_N", prefix, pad + 1);
}

std::string axis_column(std::string_view prefix, TrunkAxis axis) {
  return fmt::format("{}{}_deg", prefix, axis_name(axis));
}

std::string standard_column_name(StandardColumn group, std::size_t element) {
  const StandardColumnInfo& c = kStandardColumns[static_cast<std::size_t>(group)];
  switch (c.span) {
    case ColumnSpan::one:
      return std::string{c.prefix};
    case ColumnSpan::joint:
      return fmt::format("{}{}{}", c.prefix, kJointNames[element], c.suffix);
    case ColumnSpan::pad:
      return fmt::format("{}{}{}", c.prefix, element + 1, c.suffix);
    case ColumnSpan::axis:
      return fmt::format("{}{}{}", c.prefix, axis_name(kTrunkAxes[element]), c.suffix);
    case ColumnSpan::term:
      return fmt::format("{}{}{}", c.prefix, kControlTerms[element].name, c.suffix);
  }
  return {};
}

std::vector<Column> standard_columns(ColumnOptions options) {
  std::vector<Column> columns;
  const auto column = [](const StandardColumnInfo& c, std::size_t element) {
    return Column{standard_column_name(c.value, element), c.type, std::string{c.unit}};
  };
  for (std::size_t g = 0; g < kStandardColumns.size();) {
    const StandardColumnInfo& first = kStandardColumns[g];
    // A run of per-joint groups is stored joint by joint.
    std::size_t end = g + 1;
    if (first.span == ColumnSpan::joint)
      while (end < kStandardColumns.size() && kStandardColumns[end].span == ColumnSpan::joint &&
             kStandardColumns[end].source == first.source)
        ++end;
    if (recorded(first.source, options)) {
      for (std::size_t e = 0; e < span_size(first.span); ++e)
        for (std::size_t k = g; k < end; ++k)
          columns.push_back(column(kStandardColumns[k], e));
    }
    g = end;
  }
  return columns;
}

std::span<StandardColumnIds::Id> StandardColumnIds::of(StandardColumn group) {
  switch (group) {
    case StandardColumn::t_s:
      return {&t_s, 1};
    case StandardColumn::segment:
      return {&segment, 1};
    case StandardColumn::mode:
      return {&mode, 1};
    case StandardColumn::hold:
      return {&hold, 1};
    case StandardColumn::ref_deg:
      return ref_deg;
    case StandardColumn::ref_vel_deg_s:
      return ref_vel_deg_s;
    case StandardColumn::meas_deg:
      return meas_deg;
    case StandardColumn::vel_est_deg_s:
      return vel_est_deg_s;
    case StandardColumn::duty:
      return duty;
    case StandardColumn::pad_N:
      return pad_N;
    case StandardColumn::pad_shear_x_N:
      return pad_shear_x_N;
    case StandardColumn::pad_shear_y_N:
      return pad_shear_y_N;
    case StandardColumn::plan_deg:
      return plan_deg;
    case StandardColumn::term_duty:
      return term_duty;
    case StandardColumn::yield_deg:
      return yield_deg;
    case StandardColumn::true_deg:
      return true_deg;
    case StandardColumn::true_vel_deg_s:
      return true_vel_deg_s;
    case StandardColumn::true_pad_N:
      return true_pad_N;
    case StandardColumn::trunk_deg:
      return trunk_deg;
    case StandardColumn::posture_deg:
      return posture_deg;
    case StandardColumn::stiffness_N_m_per_deg:
      return stiffness_N_m_per_deg;
    case StandardColumn::damping_N_m_s_per_deg:
      return damping_N_m_s_per_deg;
  }
  return {};
}

StandardColumnIds StandardColumnIds::resolve(const Schema& schema) {
  StandardColumnIds ids;
  for (const StandardColumnInfo& c : kStandardColumns) {
    const std::span<Id> slots = ids.of(c.value);
    for (std::size_t e = 0; e < slots.size(); ++e)
      slots[e] = schema.find(standard_column_name(c.value, e));
  }
  return ids;
}

}  // namespace dorsa::sessions
