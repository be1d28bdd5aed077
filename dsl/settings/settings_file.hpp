// One reader for every settings file (models/*.toml, models/controllers/, models/bodies/, patient
// profiles): bounded in size, table-driven, every mistake of a file a `path:line:col: error:`
// diagnostic in one wording, unknown keys and tables with a "did you mean". docs/settings.md says
// how to declare a file's tables.
//
//   SensorSettings s;
//   settings::SettingsFile file = settings::SettingsFile::read(path);
//   file.read(file.root(), "", {
//       settings::table("sampling", {settings::real("period_s", s.period_s,
//                                                   settings::Range::closed(1e-4, 1.0), "s")}),
//   });
//   if (!file.ok()) return Result<SensorSettings>::failure(file.take_diagnostics());
//
// toml++ parses; its parser stops at the first syntax error (a duplicate key is one), so such a
// file gets that one diagnostic. Everything after parsing is reported together: unknown keys,
// missing keys, wrong types, values out of range.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "dsl/plan/diagnostic.hpp"

namespace dorsa::settings {

/// Larger settings files are refused: the largest shipped one is a few KiB.
inline constexpr std::size_t kMaxSettingsBytes = std::size_t{1} << 20;

/// The interval a number must lie in, declared once beside its field.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  ///< min itself excluded
  bool max_open = false;  ///< max itself excluded

  static constexpr Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  /// [lo, hi)
  static constexpr Range below(double lo, double hi) { return {lo, hi, false, true}; }
  /// (lo, hi]
  static constexpr Range above(double lo, double hi) { return {lo, hi, true, false}; }
  static constexpr Range at_least(double lo) {
    return {lo, std::numeric_limits<double>::infinity(), false, false};
  }
  static constexpr Range more_than(double lo) {
    return {lo, std::numeric_limits<double>::infinity(), true, false};
  }
  static constexpr Range any() { return {}; }

  /// Finite and inside.
  [[nodiscard]] bool contains(double v) const;
  /// "[0.0001, 1]", "(0, 1]", "> 0", "≥ 1"; `unit` after it when given.
  [[nodiscard]] std::string text(std::string_view unit = {}) const;
};

enum class Kind : std::uint8_t {
  real,      ///< a float or an integer, finite, in range
  integer,   ///< an integer (a float with no fraction, e.g. 5.0, is accepted), in range
  boolean,   ///< true or false
  string,    ///< a string without control characters
  choice,    ///< one string of a declared list
  strings,   ///< an array of strings
  reals,     ///< an array of `count` numbers, each in range
  table,     ///< a sub-table read by its own fields
  per_name,  ///< a sub-table whose keys are names (joints, pads) and values numbers in range
  custom,    ///< any value, handed to the caller's function (arrays of tables, structures)
};

/// One key of a table: its kind, whether it must be there, its range and unit, and where its
/// value goes. Made by the functions below; `.optional()`, `.because()`, `.seen()` refine it.
struct Field {
  std::string_view key;
  Kind kind = Kind::real;
  bool required = true;
  Range range;
  std::string_view unit;                ///< shown after values and ranges: "s", "Hz", "deg"
  std::string_view why;                 ///< appended to an out-of-range error: ": the …"
  std::vector<std::string_view> words;  ///< the choices, or the names of a per_name table
  std::size_t count = 0;                ///< reals: how many
  bool all_names = false;               ///< per_name: every name must be there
  std::vector<Field> fields;            ///< table: its fields
  bool* present = nullptr;              ///< set to true when the key is in the file
  std::string_view noun = "name";       ///< per_name: what the names are ("joint")
  bool read_before = false;             ///< table: read on its own first; here only declared

  std::function<void(double)> set_real;
  std::function<void(std::int64_t)> set_integer;
  std::function<void(bool)> set_boolean;
  std::function<void(std::string)> set_string;
  std::function<void(std::size_t)> set_choice;  ///< the index in `words`
  std::function<void(std::vector<std::string>)> set_strings;
  std::function<void(std::vector<double>)> set_reals;
  std::function<void(std::size_t, double)> set_named;  ///< per_name: index in `words`, value
  /// custom: the node and its key; the caller reports its own errors on the file.
  std::function<void(const toml::node&, const toml::key&)> read_custom;

  [[nodiscard]] Field optional() const {
    Field f = *this;
    f.required = false;
    return f;
  }
  [[nodiscard]] Field because(std::string_view reason) const {
    Field f = *this;
    f.why = reason;
    return f;
  }
  /// A table the caller read before the rest (its values decide another's range): declared
  /// here so that it is known, required and type-checked, but not read twice.
  [[nodiscard]] Field already_read() const {
    Field f = *this;
    f.read_before = true;
    return f;
  }
  [[nodiscard]] Field seen(bool& flag) const {
    Field f = *this;
    f.present = &flag;
    return f;
  }
};

using Fields = std::vector<Field>;

Field real(std::string_view key, double& out, Range range, std::string_view unit = {});
/// A number that stays unset when the file does not give it.
Field real(std::string_view key, std::optional<double>& out, Range range,
           std::string_view unit = {});
Field boolean(std::string_view key, bool& out);
Field string(std::string_view key, std::string& out);
Field strings(std::string_view key, std::vector<std::string>& out);
Field reals(std::string_view key, std::span<double> out, Range range, std::string_view unit = {});
Field table(std::string_view key, Fields fields);
/// A table of name = number for the names given (e.g. kJointNames, noun "joint"); `all`
/// requires every one.
Field per_name(std::string_view key, std::span<const std::string_view> names, std::string_view noun,
               bool all, std::span<double> out, Range range, std::string_view unit = {});
Field custom(std::string_view key, std::function<void(const toml::node&, const toml::key&)> read);

template <class I>
Field integer(std::string_view key, I& out, Range range, std::string_view unit = {}) {
  Field f;
  f.key = key;
  f.kind = Kind::integer;
  f.range = range;
  f.unit = unit;
  f.set_integer = [&out](std::int64_t v) { out = static_cast<I>(v); };
  return f;
}

/// One word of a choice and the value it stands for.
template <class E>
struct Choice {
  std::string_view word;
  E value;
};

template <class E, std::size_t N>
Field choice(std::string_view key, E& out, const std::array<Choice<E>, N>& choices) {
  Field f;
  f.key = key;
  f.kind = Kind::choice;
  for (const Choice<E>& c : choices)
    f.words.push_back(c.word);
  f.set_choice = [&out, &choices](std::size_t i) { out = choices[i].value; };
  return f;
}

/// A settings file: its text, its parsed tables and the diagnostics found so far.
class SettingsFile {
 public:
  /// Reads at most max_bytes of `file` and parses it; a file that cannot be read or parsed is
  /// a diagnostic (ok() is false, root() empty).
  [[nodiscard]] static SettingsFile read(const std::filesystem::path& file,
                                         std::size_t max_bytes = kMaxSettingsBytes);
  /// Parses `text`; `path` names it in diagnostics.
  [[nodiscard]] static SettingsFile parse(std::string_view text, std::string_view path,
                                          std::size_t max_bytes = kMaxSettingsBytes);

  [[nodiscard]] bool ok() const { return !has_errors(diagnostics_); }
  /// Errors so far: compare before and after reading a part to know whether that part is sound.
  [[nodiscard]] std::size_t error_count() const;
  /// False when the file could not be read or is not TOML: there is nothing to read then.
  [[nodiscard]] bool parsed() const { return parsed_; }
  [[nodiscard]] const toml::table& root() const { return root_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const std::string& text() const { return text_; }

  /// Reads `table` by `fields`: values go to their targets; unknown keys (every key no field
  /// declares), missing required ones, wrong types and values out of range are errors. `name`
  /// is the table's dotted name ("" for the root, "sampling", "potentiometer.turns") or, for an
  /// element of an array of tables, how to point at it ("[[group]] `column`").
  /// `unknown_hint`, when given, explains every unknown key's message ("unknown key `x` in
  /// [joints.alpha1] (groups and joints override only the gains: …); did you mean …").
  void read(const toml::table& table, std::string_view name, std::span<const Field> fields,
            std::string_view unknown_hint = {});
  void read(const toml::table& table, std::string_view name, std::initializer_list<Field> fields) {
    read(table, name, std::span<const Field>(fields.begin(), fields.size()));
  }

  /// " in [sampling]", " in [[group]] `column`", "" for the root: how messages name a table.
  [[nodiscard]] static std::string in(std::string_view name);

  /// The file's own errors, worded like the reader's. A node without a position (the root) is
  /// about the whole file.
  void error(const toml::source_region& where, std::string message);
  void error(const toml::node& node, std::string message) {
    error(node.source(), std::move(message));
  }
  void error_about_file(std::string message);
  void warning(const toml::source_region& where, std::string message);
  /// An error with a note pointing elsewhere in the file ("first defined here").
  void error_with_note(const toml::source_region& where, std::string message,
                       const toml::source_region& note_at, std::string note);
  /// The error for an unknown name among `names` ("unknown joint `x` in [joints]; did you mean
  /// `alpha1`?"), at `where`.
  void unknown(const toml::source_region& where, std::string_view noun, std::string_view word,
               std::string_view table_name, std::span<const std::string_view> names);

  /// Every diagnostic, in the order of the file (toml++ iterates keys sorted), those about the
  /// whole file last.
  [[nodiscard]] Diagnostics take_diagnostics();

 private:
  SettingsFile() = default;
  void add(Severity severity, const toml::source_region& where, std::string message);
  void read_value(const toml::node& node, const toml::key& key, std::string_view table_name,
                  const Field& field);

  std::string path_;
  std::string text_;
  toml::table root_;
  bool parsed_ = false;
  Diagnostics diagnostics_;
};

/// "a string", "an integer", …: what a node is, for "must be …, not …".
[[nodiscard]] std::string_view type_name(const toml::node& node);

/// "`a`, `b`, `c`": the words of a listing in messages.
[[nodiscard]] std::string listing(std::span<const std::string_view> words);

}  // namespace dorsa::settings
