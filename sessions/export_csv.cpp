#include "sessions/export_csv.hpp"

#include <cmath>
#include <ostream>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "dsl/text/closest_word.hpp"
#include "sessions/metrics.hpp"

namespace dorsa::sessions {

Status export_csv(const Session& session, const ExportOptions& options, std::ostream& out) {
  const Schema& schema = session.telemetry().schema();
  std::vector<std::size_t> selected;
  if (options.columns.empty()) {
    for (std::size_t i = 0; i < schema.size(); ++i)
      selected.push_back(i);
  } else {
    for (const std::string& name : options.columns) {
      const auto id = schema.find(name);
      if (!id) {
        std::vector<std::string_view> names;
        for (const auto& column : schema.columns())
          names.push_back(column.name);
        return Status::failure(fmt::format("{}: no telemetry column named {}{}",
                                           session.folder().string(), name,
                                           did_you_mean(name, names)));
      }
      selected.push_back(*id);
    }
  }
  const StandardColumnIds ids = StandardColumnIds::resolve(schema);
  if (options.eq31)
    for (std::size_t j = 0; j < kJointCount; ++j)
      if (!ids.ref_deg[j] || !ids.meas_deg[j] || !ids.vel_est_deg_s[j] || !ids.ref_vel_deg_s[j])
        return Status::failure(fmt::format(
            "{}: eq. 31 needs ref, meas, vel_est and ref_vel of every joint; {} lacks some",
            session.folder().string(), kJointNames[j]));

  std::string line;
  for (std::size_t k = 0; k < selected.size(); ++k) {
    if (k > 0) line += ',';
    line += schema.columns()[selected[k]].name;
  }
  if (options.eq31) line += selected.empty() ? "mse_eq31" : ",mse_eq31";
  out << line << '\n';

  session.telemetry().for_each([&](std::uint32_t, const std::byte* record) {
    line.clear();
    for (std::size_t k = 0; k < selected.size(); ++k) {
      if (k > 0) line += ',';
      const std::size_t c = selected[k];
      const double v = read_value(schema, record, c);
      switch (schema.columns()[c].type) {
        case ColumnType::f64:
          fmt::format_to(std::back_inserter(line), "{}", v);
          break;
        case ColumnType::f32:
          fmt::format_to(std::back_inserter(line), "{}", static_cast<float>(v));
          break;
        case ColumnType::i32:
          fmt::format_to(std::back_inserter(line), "{}", static_cast<std::int32_t>(v));
          break;
      }
    }
    if (options.eq31) {
      if (!selected.empty()) line += ',';
      if (const auto mse = mse_eq31(ids, schema, record))
        fmt::format_to(std::back_inserter(line), "{}", *mse);
    }
    line += '\n';
    out << line;
  });
  out.flush();
  if (!out) return Status::failure("cannot write the CSV output");
  return Status::success();
}

}  // namespace dorsa::sessions
