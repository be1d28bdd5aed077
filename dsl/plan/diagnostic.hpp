// Diagnostics about input files (scripts, patient profiles, model settings), and the Result that
// carries them beside a value. Data only: dsl::render (dsl/dsl.hpp) shows them with the source.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace dorsa {

enum class Severity : std::uint8_t { note, warning, error };

struct Diagnostic {
  Severity severity = Severity::error;
  std::string path;          ///< the file, as the user named it
  std::uint32_t line = 0;    ///< 1-based; 0 when the diagnostic is about the whole file
  std::uint32_t column = 0;  ///< 1-based, in code points
  std::uint32_t length = 1;  ///< code points to underline
  std::string message;
  std::vector<Diagnostic> notes;  ///< e.g. "note: the speed limit was set here"
};

using Diagnostics = std::vector<Diagnostic>;

inline bool has_errors(const Diagnostics& diagnostics) {
  for (const Diagnostic& d : diagnostics)
    if (d.severity == Severity::error) return true;
  return false;
}

/// A value, or the reasons there is none; warnings may come with a value.
template <class T>
struct Result {
  std::optional<T> value;
  Diagnostics diagnostics;

  bool ok() const { return value.has_value(); }
  static Result success(T v, Diagnostics warnings = {}) {
    return Result{std::optional<T>{std::move(v)}, std::move(warnings)};
  }
  static Result failure(Diagnostics errors) { return Result{std::nullopt, std::move(errors)}; }
};

}  // namespace dorsa
