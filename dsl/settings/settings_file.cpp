#include "dsl/settings/settings_file.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

#include <fmt/format.h>

#include "dsl/text/closest_word.hpp"
#include "dsl/text/text_file.hpp"

namespace dorsa::settings {
namespace {

std::uint32_t extent(const toml::source_region& r) {
  return r.begin.line == r.end.line && r.end.column > r.begin.column
             ? static_cast<std::uint32_t>(r.end.column - r.begin.column)
             : 1;
}

/// `what` a value of this field must be, for "must be …".
std::string expected(const Field& f) {
  const std::string unit = f.unit.empty() ? std::string{} : fmt::format(" ({})", f.unit);
  switch (f.kind) {
    case Kind::real:
      return "a number" + unit;
    case Kind::integer:
      return "an integer" + unit;
    case Kind::boolean:
      return "true or false";
    case Kind::string:
      return "a string";
    case Kind::choice:
      return fmt::format("a string, one of {}", listing(f.words));
    case Kind::strings:
      return "an array of strings";
    case Kind::reals:
      return fmt::format("an array of {} numbers{}", f.count, unit);
    case Kind::table:
    case Kind::per_name:
      return "a table";
    case Kind::custom:
      break;
  }
  return "something else";
}

bool is_number(const toml::node& node) {
  return node.is_floating_point() || node.is_integer();
}

std::string number_text(double v) {
  return fmt::format("{}", v);
}

std::string with_unit(double v, std::string_view unit) {
  return unit.empty() ? number_text(v) : fmt::format("{} {}", number_text(v), unit);
}

/// The name of table `key` inside `parent`: "potentiometer.turns", or "`deg_per_deg` of
/// [[joint]] `alpha1`" inside an element of an array of tables (which has no dotted name).
std::string dotted(std::string_view parent, std::string_view key) {
  if (parent.empty()) return std::string(key);
  if (parent.starts_with("[") || parent.starts_with("`"))
    return fmt::format("`{}` of {}", key, parent);
  return fmt::format("{}.{}", parent, key);
}

/// How messages name table `key` of `parent`: "[potentiometer.turns]", or "`deg_per_deg` of
/// [[joint]] `alpha1`".
std::string table_title(std::string_view parent, std::string_view key) {
  const std::string name = dotted(parent, key);
  return name.starts_with("`") ? name : fmt::format("[{}]", name);
}

/// "`k` in [t] = 2 s is outside [0, 1] s: why", or for inf and nan "must be a finite number".
std::string range_message(std::string_view key, std::string_view in_table, double v,
                          const Field& f) {
  if (!std::isfinite(v))
    return fmt::format("`{}`{} must be a finite number, not {}", key, in_table, number_text(v));
  return fmt::format("`{}`{} = {} is outside {}{}{}", key, in_table, with_unit(v, f.unit),
                     f.range.text(f.unit), f.why.empty() ? "" : ": ", f.why);
}

/// The dotted name of the sub-table of `fields` that declares `key` ("" when none does): a key
/// written above its table's header is a common slip.
std::string table_declaring(std::span<const Field> fields, std::string_view key,
                            std::string_view name) {
  for (const Field& f : fields) {
    if (f.kind != Kind::table) continue;
    const std::string here = dotted(name, f.key);
    for (const Field& inner : f.fields)
      if (inner.key == key) return here;
    if (std::string deeper = table_declaring(f.fields, key, here); !deeper.empty()) return deeper;
  }
  return {};
}

}  // namespace

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  const bool above_min = min_open ? v > min : v >= min;
  const bool below_max = max_open ? v < max : v <= max;
  return above_min && below_max;
}

std::string Range::text(std::string_view unit) const {
  const std::string u = unit.empty() ? std::string{} : fmt::format(" {}", unit);
  const bool has_min = std::isfinite(min), has_max = std::isfinite(max);
  if (has_min && has_max)
    return fmt::format("{}{}, {}{}{}", min_open ? "(" : "[", number_text(min), number_text(max),
                       max_open ? ")" : "]", u);
  if (has_min) return fmt::format("{} {}{}", min_open ? ">" : "\u2265", number_text(min), u);
  if (has_max) return fmt::format("{} {}{}", max_open ? "<" : "\u2264", number_text(max), u);
  return "any finite number";
}

std::string listing(std::span<const std::string_view> words) {
  std::string out;
  for (const std::string_view w : words)
    out += fmt::format("{}`{}`", out.empty() ? "" : ", ", w);
  return out;
}

std::string_view type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
    case toml::node_type::time:
    case toml::node_type::date_time:
      return "a date or time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

Field real(std::string_view key, double& out, Range range, std::string_view unit) {
  Field f;
  f.key = key;
  f.kind = Kind::real;
  f.range = range;
  f.unit = unit;
  f.set_real = [&out](double v) { out = v; };
  return f;
}

Field real(std::string_view key, std::optional<double>& out, Range range, std::string_view unit) {
  Field f;
  f.key = key;
  f.kind = Kind::real;
  f.range = range;
  f.unit = unit;
  f.set_real = [&out](double v) { out = v; };
  return f;
}

Field boolean(std::string_view key, bool& out) {
  Field f;
  f.key = key;
  f.kind = Kind::boolean;
  f.set_boolean = [&out](bool v) { out = v; };
  return f;
}

Field string(std::string_view key, std::string& out) {
  Field f;
  f.key = key;
  f.kind = Kind::string;
  f.set_string = [&out](std::string v) { out = std::move(v); };
  return f;
}

Field strings(std::string_view key, std::vector<std::string>& out) {
  Field f;
  f.key = key;
  f.kind = Kind::strings;
  f.set_strings = [&out](std::vector<std::string> v) { out = std::move(v); };
  return f;
}

Field reals(std::string_view key, std::span<double> out, Range range, std::string_view unit) {
  Field f;
  f.key = key;
  f.kind = Kind::reals;
  f.range = range;
  f.unit = unit;
  f.count = out.size();
  f.set_reals = [out](std::vector<double> v) { std::copy(v.begin(), v.end(), out.begin()); };
  return f;
}

Field table(std::string_view key, Fields fields) {
  Field f;
  f.key = key;
  f.kind = Kind::table;
  f.fields = std::move(fields);
  return f;
}

Field per_name(std::string_view key, std::span<const std::string_view> names, std::string_view noun,
               bool all, std::span<double> out, Range range, std::string_view unit) {
  Field f;
  f.noun = noun;
  f.key = key;
  f.kind = Kind::per_name;
  f.words.assign(names.begin(), names.end());
  f.all_names = all;
  f.range = range;
  f.unit = unit;
  f.set_named = [out](std::size_t i, double v) {
    if (i < out.size()) out[i] = v;
  };
  return f;
}

Field custom(std::string_view key, std::function<void(const toml::node&, const toml::key&)> read) {
  Field f;
  f.key = key;
  f.kind = Kind::custom;
  f.read_custom = std::move(read);
  return f;
}

SettingsFile SettingsFile::read(const std::filesystem::path& file, std::size_t max_bytes) {
  TextFile text = read_text_file(file, max_bytes);
  if (!text.text) {
    SettingsFile out;
    out.path_ = file.string();
    out.error_about_file(fmt::format("cannot read the file: {}", text.error));
    return out;
  }
  return parse(*text.text, file.string(), max_bytes);
}

SettingsFile SettingsFile::parse(std::string_view text, std::string_view path,
                                 std::size_t max_bytes) {
  SettingsFile out;
  out.path_ = std::string(path);
  if (text.size() > max_bytes) {
    out.error_about_file(fmt::format("the file is too large ({} bytes); at most {} are read",
                                     text.size(), max_bytes));
    return out;
  }
  out.text_ = std::string(text);
  try {
    out.root_ = toml::parse(out.text_, out.path_);
    out.parsed_ = true;
  } catch (const toml::parse_error& e) {
    out.error(e.source(), fmt::format("not valid TOML: {}", e.description()));
  }
  return out;
}

std::size_t SettingsFile::error_count() const {
  return static_cast<std::size_t>(
      std::count_if(diagnostics_.begin(), diagnostics_.end(),
                    [](const Diagnostic& d) { return d.severity == Severity::error; }));
}

std::string SettingsFile::in(std::string_view name) {
  if (name.empty()) return {};
  if (name.starts_with("[") || name.starts_with("`")) return fmt::format(" in {}", name);
  return fmt::format(" in [{}]", name);
}

void SettingsFile::add(Severity severity, const toml::source_region& where, std::string message) {
  Diagnostic d;
  d.severity = severity;
  d.path = path_;
  d.line = static_cast<std::uint32_t>(where.begin.line);
  d.column = d.line == 0 ? 0 : static_cast<std::uint32_t>(where.begin.column);
  d.length = extent(where);
  d.message = std::move(message);
  for (const Diagnostic& e : diagnostics_)
    if (e.line == d.line && e.column == d.column && e.message == d.message) return;  // once
  diagnostics_.push_back(std::move(d));
}

void SettingsFile::error(const toml::source_region& where, std::string message) {
  add(Severity::error, where, std::move(message));
}

void SettingsFile::warning(const toml::source_region& where, std::string message) {
  add(Severity::warning, where, std::move(message));
}

void SettingsFile::error_about_file(std::string message) {
  add(Severity::error, toml::source_region{}, std::move(message));
}

void SettingsFile::error_with_note(const toml::source_region& where, std::string message,
                                   const toml::source_region& note_at, std::string note) {
  const std::size_t before = diagnostics_.size();
  add(Severity::error, where, std::move(message));
  if (diagnostics_.size() == before) return;  // said already
  Diagnostic n;
  n.severity = Severity::note;
  n.path = path_;
  n.line = static_cast<std::uint32_t>(note_at.begin.line);
  n.column = n.line == 0 ? 0 : static_cast<std::uint32_t>(note_at.begin.column);
  n.length = extent(note_at);
  n.message = std::move(note);
  diagnostics_.back().notes.push_back(std::move(n));
}

void SettingsFile::unknown(const toml::source_region& where, std::string_view noun,
                           std::string_view word, std::string_view table_name,
                           std::span<const std::string_view> names) {
  error(where,
        fmt::format("unknown {} `{}`{}{}", noun, word, in(table_name), did_you_mean(word, names)));
}

void SettingsFile::read(const toml::table& table, std::string_view name,
                        std::span<const Field> fields, std::string_view unknown_hint) {
  std::vector<std::string_view> keys;
  keys.reserve(fields.size());
  for (const Field& f : fields)
    keys.push_back(f.key);
  for (auto&& [key, node] : table) {
    const std::string_view k = key.str();
    const auto field =
        std::find_if(fields.begin(), fields.end(), [&](const Field& f) { return f.key == k; });
    if (field == fields.end()) {
      if (node.is_table() && !node.as_table()->is_inline()) {
        std::vector<std::string_view> tables;
        for (const Field& f : fields)
          if (f.kind == Kind::table || f.kind == Kind::per_name) tables.push_back(f.key);
        const std::optional<std::string_view> best =
            closest_name(k, tables.empty() ? keys : tables);
        error(node.source(),
              fmt::format("unknown table {}{}", table_title(name, k),
                          best ? fmt::format("; did you mean {}?", table_title(name, *best)) : ""));
      } else if (const std::string home = table_declaring(fields, k, name); !home.empty()) {
        error(key.source(), fmt::format("unknown key `{}`{}: it belongs in {}", k, in(name),
                                        home.starts_with("`") ? home : fmt::format("[{}]", home)));
      } else if (!unknown_hint.empty()) {
        error(key.source(), fmt::format("unknown key `{}`{} ({}){}", k, in(name), unknown_hint,
                                        did_you_mean(k, keys)));
      } else {
        unknown(key.source(), "key", k, name, keys);
      }
      continue;
    }
    if (field->present != nullptr) *field->present = true;
    read_value(node, key, name, *field);
  }
  for (const Field& f : fields) {
    if (!f.required || table.get(f.key) != nullptr) continue;
    const bool is_table = f.kind == Kind::table || f.kind == Kind::per_name;
    const bool numeric = f.kind == Kind::real || f.kind == Kind::integer || f.kind == Kind::reals;
    // A range's reason does not explain an absence; what a string or a structure is for does.
    const std::string why = !numeric && !f.why.empty() ? std::string(f.why) : std::string{};
    std::string message;
    if (is_table)
      message = fmt::format("missing table {}{}", table_title(name, f.key),
                            f.why.empty() ? std::string{} : fmt::format(" ({})", f.why));
    else if (f.kind == Kind::custom)
      message = fmt::format("missing `{}`{}{}", f.key, in(name),
                            why.empty() ? std::string{} : fmt::format(" ({})", why));
    else
      message = fmt::format("missing `{}`{} ({}{})", f.key, in(name), expected(f),
                            why.empty() ? std::string{} : ": " + why);
    // At the table's header, or about the whole file for the root.
    if (&table == &root_ || table.source().begin.line == 0)
      error_about_file(message);
    else
      error(table.source(), message);
  }
}

void SettingsFile::read_value(const toml::node& node, const toml::key& key,
                              std::string_view table_name, const Field& f) {
  const std::string_view k = key.str();
  const std::string in_table = in(table_name);
  const auto wrong_type = [&] {
    error(node,
          fmt::format("`{}`{} must be {}, not {}", k, in_table, expected(f), type_name(node)));
  };
  const auto out_of_range = [&](double v, const toml::node& at) {
    error(at, range_message(k, in_table, v, f));
  };
  switch (f.kind) {
    case Kind::real: {
      if (!is_number(node)) return wrong_type();
      const double v = *node.value<double>();
      if (!f.range.contains(v)) return out_of_range(v, node);
      f.set_real(v);
      return;
    }
    case Kind::integer: {
      std::optional<std::int64_t> v;
      if (node.is_integer()) {
        v = node.as_integer()->get();
      } else if (node.is_floating_point()) {
        const double d = node.as_floating_point()->get();
        if (std::isfinite(d) && d == std::trunc(d) && std::abs(d) < 9.0e15)
          v = static_cast<std::int64_t>(d);
        else
          return error(node, fmt::format("`{}`{} must be {}, not {}", k, in_table, expected(f),
                                         number_text(d)));
      }
      if (!v) return wrong_type();
      if (!f.range.contains(static_cast<double>(*v)))
        return out_of_range(static_cast<double>(*v), node);
      f.set_integer(*v);
      return;
    }
    case Kind::boolean:
      if (!node.is_boolean()) return wrong_type();
      f.set_boolean(node.as_boolean()->get());
      return;
    case Kind::string: {
      if (!node.is_string()) return wrong_type();
      const std::string& s = node.as_string()->get();
      if (std::any_of(s.begin(), s.end(),
                      [](char c) { return static_cast<unsigned char>(c) < 0x20; }))
        return error(node, fmt::format("`{}`{} contains a control character", k, in_table));
      f.set_string(s);
      return;
    }
    case Kind::choice: {
      if (!node.is_string()) return wrong_type();
      const std::string& word = node.as_string()->get();
      const auto it = std::find(f.words.begin(), f.words.end(), word);
      if (it == f.words.end())
        return error(node, fmt::format("`{}`{} cannot be \"{}\": it is one of {}{}", k, in_table,
                                       word, listing(f.words), did_you_mean(word, f.words)));
      f.set_choice(static_cast<std::size_t>(it - f.words.begin()));
      return;
    }
    case Kind::strings: {
      const toml::array* array = node.as_array();
      if (array == nullptr) return wrong_type();
      std::vector<std::string> values;
      for (const toml::node& item : *array) {
        if (!item.is_string())
          return error(item, fmt::format("`{}`{} must be {}, not one with {}", k, in_table,
                                         expected(f), type_name(item)));
        values.push_back(item.as_string()->get());
      }
      f.set_strings(std::move(values));
      return;
    }
    case Kind::reals: {
      const toml::array* array = node.as_array();
      if (array == nullptr || array->size() != f.count ||
          !std::all_of(array->begin(), array->end(), is_number))
        return error(node, fmt::format("`{}`{} must be {}", k, in_table, expected(f)));
      std::vector<double> values;
      bool in_range = true;
      for (const toml::node& item : *array) {
        const double v = *item.value<double>();
        if (!f.range.contains(v)) out_of_range(v, item), in_range = false;
        values.push_back(v);
      }
      if (in_range) f.set_reals(std::move(values));
      return;
    }
    case Kind::table:
      if (!node.is_table()) return wrong_type();
      if (!f.read_before) read(*node.as_table(), dotted(table_name, k), f.fields);
      return;
    case Kind::per_name: {
      if (!node.is_table()) return wrong_type();
      const toml::table& t = *node.as_table();
      const std::string name = dotted(table_name, k);
      std::vector<bool> given(f.words.size(), false);
      std::vector<const toml::key*> unknown_names;
      for (auto&& [item_key, item] : t) {
        const auto it = std::find(f.words.begin(), f.words.end(), item_key.str());
        if (it == f.words.end()) {
          unknown_names.push_back(&item_key);
          continue;
        }
        const auto index = static_cast<std::size_t>(it - f.words.begin());
        given[index] = true;
        if (!is_number(item)) {
          Field number;
          number.unit = f.unit;
          error(item, fmt::format("`{}`{} must be {}, not {}", item_key.str(), in(name),
                                  expected(number), type_name(item)));
          continue;
        }
        const double v = *item.value<double>();
        if (!f.range.contains(v)) {
          error(item, range_message(item_key.str(), in(name), v, f));
          continue;
        }
        f.set_named(index, v);
      }
      std::vector<std::string_view> missing;
      for (std::size_t i = 0; i < given.size(); ++i)
        if (!given[i]) missing.push_back(f.words[i]);
      // A misspelt name is most likely one the table lacks (theta64 for a missing theta63).
      for (const toml::key* k : unknown_names)
        unknown(k->source(), f.noun, k->str(), name,
                closest_name(k->str(), missing) ? std::span<const std::string_view>(missing)
                                                : std::span<const std::string_view>(f.words));
      if (f.all_names) {
        if (!missing.empty())
          error(t.source(),
                fmt::format("missing {}{}: every one needs a value", listing(missing), in(name)));
      }
      return;
    }
    case Kind::custom:
      f.read_custom(node, key);
      return;
  }
}

Diagnostics SettingsFile::take_diagnostics() {
  std::stable_sort(diagnostics_.begin(), diagnostics_.end(),
                   [](const Diagnostic& a, const Diagnostic& b) {
                     const auto order = [](const Diagnostic& d) {
                       return std::tuple{d.line == 0 ? UINT32_MAX : d.line, d.column};
                     };
                     return order(a) < order(b);
                   });
  return std::move(diagnostics_);
}

}  // namespace dorsa::settings
