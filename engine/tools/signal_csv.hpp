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

/// Reads a CSV file as RFC 4180 §2 defines it: a header record of names, then one record per
/// sample; fields separated by commas, records by CRLF (LF or CR alone are taken too); a field
/// in double quotes may hold commas, line breaks and doubled quotes (""). Two liberties beyond
/// the RFC: spaces and tabs around a field are ignored, and blank lines are skipped. Everything
/// else is an error at its line and column (1-based, bytes): a quote inside an unquoted field,
/// text after a closing quote, a quote never closed, an unknown column (with a suggestion), a
/// cell that is not a finite number, a record with the wrong number of fields, no samples.
[[nodiscard]] Result<RecordedSignal> read_signal_csv(std::istream& in, std::string_view path,
                                                     std::string_view column);

}  // namespace dorsa::engine
