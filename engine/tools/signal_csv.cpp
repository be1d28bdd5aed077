#include "engine/tools/signal_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <istream>
#include <optional>
#include <utility>

#include <fmt/format.h>

#include "dsl/text/closest_word.hpp"

namespace dorsa::engine {
namespace {

struct Field {
  std::string text;
  std::uint32_t line = 1;    ///< where the field starts, 1-based
  std::uint32_t column = 1;  ///< 1-based, in bytes from its line's start
  bool quoted = false;
};

struct SyntaxError {
  std::uint32_t line = 0;
  std::uint32_t column = 0;
  std::string message;
};

/// The records of a CSV stream after RFC 4180 §2: fields separated by commas, records by CRLF
/// (a lone LF or CR is taken too); a field in double quotes may hold commas, line breaks and
/// doubled quotes (""). Two liberties, stated in signal_csv.hpp: spaces and tabs around a field
/// are ignored, and blank lines are skipped. What the RFC does not allow — a quote inside an
/// unquoted field, text after a closing quote, a quote never closed — is an error at its line
/// and column. Hand-written: Debian 12 packages no maintained C++ CSV reader, and this is small.
class CsvRecords {
 public:
  explicit CsvRecords(std::istream& in) : in_(in) {}

  /// The next non-blank record: false at the end of the input or on an error (see error()).
  bool next(std::vector<Field>& fields) {
    while (peek() != EOF) {
      fields.clear();
      record_line_ = line_;
      while (true) {
        Field field;
        if (!read_field(field)) return false;
        fields.push_back(std::move(field));
        if (peek() != ',') break;
        take();
      }
      end_of_line();
      const bool blank = fields.size() == 1 && fields[0].text.empty() && !fields[0].quoted;
      if (!blank) return true;
    }
    return false;
  }

  [[nodiscard]] const std::optional<SyntaxError>& error() const { return error_; }
  /// The line the last record started on.
  [[nodiscard]] std::uint32_t record_line() const { return record_line_; }
  /// The line being read.
  [[nodiscard]] std::uint32_t line() const { return line_; }

 private:
  int peek() { return in_.peek(); }
  int take() {
    const int c = in_.get();
    if (c == '\n' || (c == '\r' && peek() != '\n')) {
      ++line_;
      column_ = 1;
    } else if (c != EOF) {
      ++column_;
    }
    return c;
  }
  static bool blank(int c) { return c == ' ' || c == '\t'; }
  static bool ends_field(int c) { return c == ',' || c == '\n' || c == '\r' || c == EOF; }

  void end_of_line() {
    if (peek() == '\r') take();
    if (peek() == '\n') take();
  }

  bool fail(std::uint32_t line, std::uint32_t column, std::string message) {
    error_ = SyntaxError{line, column, std::move(message)};
    return false;
  }

  bool read_field(Field& field) {
    while (blank(peek()))
      take();
    field.line = line_;
    field.column = column_;
    if (peek() != '"') {
      while (!ends_field(peek())) {
        if (peek() == '"')
          return fail(line_, column_,
                      "a quote inside an unquoted field: quote the whole field and double the "
                      "quotes in it (\"\")");
        field.text += static_cast<char>(take());
      }
      while (!field.text.empty() && blank(field.text.back()))
        field.text.pop_back();
      return true;
    }
    field.quoted = true;
    take();  // the opening quote
    while (true) {
      const int c = take();
      if (c == EOF)
        return fail(field.line, field.column,
                    "this quote is never closed: the field runs to the end of the file");
      if (c == '"') {
        if (peek() != '"') break;  // the closing quote
        take();                    // "" is one quote
      }
      field.text += static_cast<char>(c);
    }
    while (blank(peek()))
      take();
    if (!ends_field(peek()))
      return fail(line_, column_,
                  fmt::format("`{}` after the closing quote of a field: a quoted field ends at its "
                              "quote, then comes a comma or the end of the line",
                              static_cast<char>(peek())));
    return true;
  }

  std::istream& in_;
  std::uint32_t line_ = 1;
  std::uint32_t column_ = 1;
  std::uint32_t record_line_ = 1;
  std::optional<SyntaxError> error_;
};

std::optional<double> number(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc{} || end != text.data() + text.size() || !std::isfinite(value))
    return std::nullopt;
  return value;
}

}  // namespace

Result<RecordedSignal> read_signal_csv(std::istream& in, std::string_view path,
                                       std::string_view column) {
  const auto fail = [&](std::uint32_t line, std::uint32_t col, std::uint32_t length,
                        std::string message) {
    Diagnostic d;
    d.path = std::string(path);
    d.line = line;
    d.column = col;
    d.length = std::max<std::uint32_t>(1, length);
    d.message = std::move(message);
    return Result<RecordedSignal>::failure({std::move(d)});
  };

  CsvRecords records(in);
  const auto syntax_error = [&] {
    const SyntaxError& e = *records.error();
    return fail(e.line, e.column, 1, e.message);
  };
  std::optional<std::vector<Field>> header{std::vector<Field>{}};
  if (!records.next(*header)) {
    if (records.error()) return syntax_error();
    return fail(0, 0, 1, "the file is empty: a CSV log needs a header line");
  }
  const std::uint32_t header_line = records.record_line();

  std::optional<std::size_t> value_index, time_index;
  std::vector<std::string_view> names;
  for (std::size_t i = 0; i < header->size(); ++i) {
    names.push_back((*header)[i].text);
    if ((*header)[i].text == column && !value_index) value_index = i;
  }
  for (const std::string_view time : kTimeColumns) {
    if (time_index) break;
    for (std::size_t i = 0; i < header->size(); ++i)
      if ((*header)[i].text == time) {
        time_index = i;
        break;
      }
  }
  if (!value_index) {
    const std::string hint = did_you_mean(column, names);
    return fail(
        header_line, 1,
        header->back().column + static_cast<std::uint32_t>(header->back().text.size()),
        fmt::format("no column `{}` in the header{}", column,
                    hint.empty() ? fmt::format(" (it has {} columns)", names.size()) : hint));
  }

  RecordedSignal out;
  out.column = std::string(column);
  if (time_index && *time_index != *value_index) out.time_column = (*header)[*time_index].text;
  std::vector<Field> fields;
  while (records.next(fields)) {
    const std::uint32_t line = records.record_line();
    if (fields.size() != header->size()) {
      // At the first field too many, or at the line's start when some are missing.
      const Field* extra = fields.size() > header->size() ? &fields[header->size()] : nullptr;
      return fail(extra ? extra->line : line, extra ? extra->column : 1, 1,
                  fmt::format("row {} has {} fields, the header {}", out.value.size() + 1,
                              fields.size(), header->size()));
    }
    const auto not_a_number = [&](std::size_t index) {
      const Field& f = fields[index];
      return fail(f.line, f.column,
                  static_cast<std::uint32_t>(std::max<std::size_t>(1, f.text.size())),
                  fmt::format("row {}, column `{}`: `{}` is not a finite number",
                              out.value.size() + 1, (*header)[index].text, f.text));
    };
    const std::optional<double> value = number(fields[*value_index].text);
    if (!value) return not_a_number(*value_index);
    if (!out.time_column.empty()) {
      const std::optional<double> t = number(fields[*time_index].text);
      if (!t) return not_a_number(*time_index);
      out.t_s.push_back(*t);
    }
    out.value.push_back(*value);
  }
  if (records.error()) return syntax_error();
  if (out.value.empty()) return fail(header_line, 1, 1, "the file has a header but no samples");
  return Result<RecordedSignal>::success(std::move(out));
}

}  // namespace dorsa::engine
