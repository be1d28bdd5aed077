#include "engine/control/signal_csv.hpp"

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
  std::uint32_t column = 1;  ///< 1-based, in bytes from the line's start (the files are ASCII)
};

/// Splits one line into fields. Quotes: "a, b" is one field, "" inside quotes is one quote.
/// Returns nothing when a quote is left open.
std::optional<std::vector<Field>> split(std::string_view line) {
  std::vector<Field> fields;
  std::size_t i = 0;
  while (true) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t'))
      ++i;
    Field field;
    field.column = static_cast<std::uint32_t>(i + 1);
    if (i < line.size() && line[i] == '"') {
      ++i;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field.text += '"';
            i += 2;
            continue;
          }
          ++i;
          closed = true;
          break;
        }
        field.text += line[i++];
      }
      if (!closed) return std::nullopt;
      while (i < line.size() && line[i] != ',')
        ++i;  // spaces after the closing quote
    } else {
      const std::size_t end = std::min(line.find(',', i), line.size());
      std::string_view text = line.substr(i, end - i);
      while (!text.empty() && (text.back() == ' ' || text.back() == '\t'))
        text.remove_suffix(1);
      field.text = std::string(text);
      i = end;
    }
    fields.push_back(std::move(field));
    if (i >= line.size()) break;
    ++i;  // the comma
  }
  return fields;
}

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

  std::string line;
  std::uint32_t number_of_line = 0;
  std::optional<std::vector<Field>> header;
  while (std::getline(in, line)) {
    ++number_of_line;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    header = split(line);
    if (!header) return fail(number_of_line, 1, 1, "the header has an unclosed quote");
    break;
  }
  if (!header) return fail(0, 0, 1, "the file is empty: a CSV log needs a header line");
  const std::uint32_t header_line = number_of_line;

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
        header_line, 1, static_cast<std::uint32_t>(line.size()),
        fmt::format("no column `{}` in the header{}", column,
                    hint.empty() ? fmt::format(" (it has {} columns)", names.size()) : hint));
  }

  RecordedSignal out;
  out.column = std::string(column);
  if (time_index && *time_index != *value_index) out.time_column = (*header)[*time_index].text;
  while (std::getline(in, line)) {
    ++number_of_line;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const std::optional<std::vector<Field>> fields = split(line);
    if (!fields) return fail(number_of_line, 1, 1, "unclosed quote");
    if (fields->size() != header->size())
      return fail(number_of_line, 1, static_cast<std::uint32_t>(line.size()),
                  fmt::format("row {} has {} fields, the header {}", out.value.size() + 1,
                              fields->size(), header->size()));
    const auto cell = [&](std::size_t index) -> std::optional<double> {
      return number((*fields)[index].text);
    };
    const auto not_a_number = [&](std::size_t index) {
      const Field& f = (*fields)[index];
      return fail(number_of_line, f.column, static_cast<std::uint32_t>(f.text.size()),
                  fmt::format("row {}, column `{}`: `{}` is not a finite number",
                              out.value.size() + 1, (*header)[index].text, f.text));
    };
    const std::optional<double> value = cell(*value_index);
    if (!value) return not_a_number(*value_index);
    if (!out.time_column.empty()) {
      const std::optional<double> t = cell(*time_index);
      if (!t) return not_a_number(*time_index);
      out.t_s.push_back(*t);
    }
    out.value.push_back(*value);
  }
  if (out.value.empty()) return fail(header_line, 1, 1, "the file has a header but no samples");
  return Result<RecordedSignal>::success(std::move(out));
}

}  // namespace dorsa::engine
