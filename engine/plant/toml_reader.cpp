#include "engine/plant/toml_reader.hpp"

#include <algorithm>
#include <fstream>
#include <span>
#include <sstream>
#include <utility>

#include <fmt/format.h>

#include "dsl/text/closest_word.hpp"

namespace dorsa::engine {

namespace {

std::string in(std::string_view where) {
  return where.empty() ? std::string{} : fmt::format(" in {}", where);
}

}  // namespace

TomlReader::TomlReader(const std::filesystem::path& file) : path_(file.string()) {
  std::ifstream stream(file, std::ios::binary);
  if (!stream) {
    error_at_file("cannot read the file: no such file or not readable");
    return;
  }
  std::ostringstream text;
  text << stream.rdbuf();
  try {
    root_ = toml::parse(text.str(), path_);
  } catch (const toml::parse_error& error) {
    error_at(error.source(), fmt::format("invalid TOML: {}", error.description()));
  }
}

void TomlReader::error_at(const toml::source_region& source, std::string message) {
  Diagnostic d;
  d.severity = Severity::error;
  d.path = path_;
  d.line = source.begin.line;
  d.column = source.begin.column;
  d.message = std::move(message);
  diagnostics_.push_back(std::move(d));
}

void TomlReader::error_at_file(std::string message) {
  Diagnostic d;
  d.severity = Severity::error;
  d.path = path_;
  d.message = std::move(message);
  diagnostics_.push_back(std::move(d));
}

const toml::node* TomlReader::required(const toml::table& parent, std::string_view key,
                                       std::string_view where) {
  const toml::node* node = parent.get(key);
  if (node == nullptr) {
    if (parent.source().begin.line == 0)
      error_at_file(fmt::format("missing '{}'{}", key, in(where)));
    else
      error_at(parent.source(), fmt::format("missing '{}'{}", key, in(where)));
  }
  return node;
}

const toml::table* TomlReader::table(const toml::table& parent, std::string_view key,
                                     std::string_view where) {
  const toml::node* node = required(parent, key, where);
  if (node == nullptr) return nullptr;
  if (!node->is_table()) {
    error_at(node->source(), fmt::format("'{}'{} must be a table", key, in(where)));
    return nullptr;
  }
  return node->as_table();
}

std::optional<double> TomlReader::number(const toml::table& parent, std::string_view key,
                                         double min, double max, std::string_view where) {
  const toml::node* node = required(parent, key, where);
  if (node == nullptr) return std::nullopt;
  const std::optional<double> value = node->value<double>();
  if (!value || !(node->is_floating_point() || node->is_integer())) {
    error_at(node->source(), fmt::format("'{}'{} must be a number", key, in(where)));
    return std::nullopt;
  }
  if (!(*value >= min && *value <= max)) {
    error_at(node->source(),
             fmt::format("'{}'{} is {}, outside [{}, {}]", key, in(where), *value, min, max));
    return std::nullopt;
  }
  return value;
}

std::optional<double> TomlReader::optional_number(const toml::table& parent, std::string_view key,
                                                  double min, double max, std::string_view where) {
  if (parent.get(key) == nullptr) return std::nullopt;
  return number(parent, key, min, max, where);
}

std::optional<std::string> TomlReader::string(const toml::table& parent, std::string_view key,
                                              std::string_view where) {
  const toml::node* node = required(parent, key, where);
  if (node == nullptr) return std::nullopt;
  if (!node->is_string()) {
    error_at(node->source(), fmt::format("'{}'{} must be a string", key, in(where)));
    return std::nullopt;
  }
  return std::string{*node->value<std::string_view>()};
}

std::optional<bool> TomlReader::boolean(const toml::table& parent, std::string_view key,
                                        std::string_view where) {
  const toml::node* node = required(parent, key, where);
  if (node == nullptr) return std::nullopt;
  if (!node->is_boolean()) {
    error_at(node->source(), fmt::format("'{}'{} must be true or false", key, in(where)));
    return std::nullopt;
  }
  return *node->value<bool>();
}

std::optional<std::vector<std::string>> TomlReader::strings(const toml::table& parent,
                                                            std::string_view key,
                                                            std::string_view where) {
  const toml::node* node = required(parent, key, where);
  if (node == nullptr) return std::nullopt;
  const toml::array* array = node->as_array();
  if (array == nullptr || !array->is_homogeneous(toml::node_type::string)) {
    error_at(node->source(), fmt::format("'{}'{} must be an array of strings", key, in(where)));
    return std::nullopt;
  }
  std::vector<std::string> values;
  for (const toml::node& item : *array)
    values.emplace_back(*item.value<std::string_view>());
  return values;
}

std::optional<std::array<double, 3>> TomlReader::vector3(const toml::table& parent,
                                                         std::string_view key, double min,
                                                         double max, std::string_view where) {
  const toml::node* node = required(parent, key, where);
  if (node == nullptr) return std::nullopt;
  const toml::array* array = node->as_array();
  if (array == nullptr || array->size() != 3 ||
      !std::all_of(array->begin(), array->end(),
                   [](const toml::node& n) { return n.is_floating_point() || n.is_integer(); })) {
    error_at(node->source(),
             fmt::format("'{}'{} must be three numbers, e.g. [0.0, 0.0, 0.1]", key, in(where)));
    return std::nullopt;
  }
  std::array<double, 3> values{};
  for (std::size_t i = 0; i < 3; ++i) {
    values[i] = *(*array)[i].value<double>();
    if (!(values[i] >= min && values[i] <= max)) {
      error_at((*array)[i].source(),
               fmt::format("'{}'{}: {} is outside [{}, {}]", key, in(where), values[i], min, max));
      return std::nullopt;
    }
  }
  return values;
}

void TomlReader::allow_only(const toml::table& table,
                            std::initializer_list<std::string_view> allowed,
                            std::string_view where) {
  for (const auto& [key, node] : table) {
    const std::string_view k = key.str();
    if (std::find(allowed.begin(), allowed.end(), k) != allowed.end()) continue;
    const std::span<const std::string_view> names(allowed.begin(), allowed.size());
    error_at(key.source(),
             fmt::format("unknown key '{}'{}{}", k, in(where), did_you_mean(k, names, '\'')));
  }
}

}  // namespace dorsa::engine
