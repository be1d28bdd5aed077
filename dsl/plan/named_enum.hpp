// Enumerations whose values are written to files and read by other programs (loop modes, event
// kinds, outcomes): each has one constexpr table of rows {value, name, …}, and these checks make
// the compiler refuse a table that skips, reorders or repeats a value or a name.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace dorsa {

/// Row i describes the enumerator of value i, every name is non-empty and no two repeat.
template <class Row, std::size_t N>
constexpr bool is_enum_table(const std::array<Row, N>& table) {
  for (std::size_t i = 0; i < N; ++i) {
    if (static_cast<std::size_t>(table[i].value) != i || table[i].name.empty()) return false;
    for (std::size_t k = 0; k < i; ++k)
      if (table[k].name == table[i].name) return false;
  }
  return true;
}

/// The name of `value` in `table` ("?" outside it: a value read from a damaged file).
template <class Row, std::size_t N, class Enum>
constexpr std::string_view name_in(const std::array<Row, N>& table, Enum value) {
  const auto i = static_cast<std::size_t>(value);
  return i < N ? table[i].name : std::string_view{"?"};
}

/// The value named `name` in `table`, or nullopt.
template <class Row, std::size_t N>
constexpr auto value_named(const std::array<Row, N>& table, std::string_view name)
    -> std::optional<decltype(Row::value)> {
  for (const Row& row : table)
    if (row.name == name) return row.value;
  return std::nullopt;
}

}  // namespace dorsa
