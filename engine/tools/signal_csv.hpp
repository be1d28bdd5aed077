// One numeric column of a recorded CSV log, with its time column when it has one: what
// `dorsa differentiate` reads (a `dorsa export` of a session, or any sensor log).
#pragma once

#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "dsl/plan/diagnostic.hpp"

namespace dorsa::engine {

/// The time columns recognised, in order of preference: `t` (any log) and `t_s` (Dorsa's
/// session telemetry, docs/sessions.md).
inline constexpr std::string_view kTimeColumns[] = {"t", "t_s"};

struct RecordedSignal {
  std::string column;       ///< the value column's name
  std::string time_column;  ///< "" when the file has none
  std::vector<double> t_s;  ///< one per value when time_column is set, else empty
  std::vector<double> value;
};

/// Reads a CSV file: a header line of names, then one line per sample, fields separated by
/// commas (RFC 4180 quotes allowed, spaces around fields ignored, blank lines skipped). Errors
/// name the line, the column and why: an unknown column (with a suggestion), a cell that is not
/// a finite number, a line with the wrong number of fields, a file without samples.
[[nodiscard]] Result<RecordedSignal> read_signal_csv(std::istream& in, std::string_view path,
                                                     std::string_view column);

}  // namespace dorsa::engine
