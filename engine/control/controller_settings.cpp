#include "engine/control/controller_settings.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <span>
#include <sstream>
#include <utility>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "dsl/plan/closest_word.hpp"

namespace dorsa::engine {
namespace {

using Settings = JointControlSettings;

std::string listing(std::span<const std::string_view> words) {
  std::string out;
  for (const std::string_view w : words)
    out += fmt::format("{}`{}`", out.empty() ? "" : ", ", w);
  return out;
}

// The gains that groups and joints may override, where they live in the file and their range.
struct GainKey {
  std::string_view key;
  std::string_view section;
  double Settings::*member;
  double min;
  bool min_excluded;
  double max;
  bool max_excluded;
};

enum Gain : std::size_t {
  kR1,
  kR2,
  kKp,
  kKd,
  kKi,
  kIntegralLimit,
  kL,
  kCutoff,
  kKalmanAcceleration,
  kKalmanDisturbance,
  kGainCount
};

constexpr std::array<GainKey, kGainCount> kGains{{
    {"r1_duty", "feedback", &Settings::r1_duty, 0.0, false, 1.0, true},
    {"r2_duty", "feedback", &Settings::r2_duty, 0.0, false, 1.0, true},
    {"kp_per_s", "feedback", &Settings::kp_per_s, 0.0, false, 1e4, false},
    {"kd", "feedback", &Settings::kd, 0.0, false, 1e3, false},
    {"ki_per_s2", "feedback", &Settings::ki_per_s2, 0.0, false, 1e6, false},
    {"integral_limit_duty", "feedback", &Settings::integral_limit_duty, 0.0, false, 1.0, false},
    {"L_duty", "differentiator", &Settings::lipschitz_duty, 0.0, true, 100.0, false},
    {"cutoff_Hz", "differentiator", &Settings::derivative_cutoff_Hz, 0.0, true, 1e4, false},
    {"acceleration_deg_s2", "differentiator", nullptr, 0.0, true, 1e7, false},
    {"disturbance_step_deg_s2", "differentiator", nullptr, 0.0, true, 1e7, false},
}};

/// The gain's field in one joint's settings (the chain filter's tuning sits in a nested struct,
/// which a pointer to member cannot reach).
double& field(Settings& s, std::size_t gain) {
  if (gain == kKalmanAcceleration) return s.kalman.acceleration_deg_s2;
  if (gain == kKalmanDisturbance) return s.kalman.disturbance_step_deg_s2;
  return s.*kGains[gain].member;
}

constexpr std::array<std::string_view, 6> kTopKeys{"description",    "feedback", "model",
                                                   "differentiator", "groups",   "joints"};
constexpr std::array<std::string_view, 9> kFeedbackKeys{"twisting",
                                                        "error",
                                                        "r1_duty",
                                                        "r2_duty",
                                                        "kp_per_s",
                                                        "kd",
                                                        "ki_per_s2",
                                                        "integral_limit_duty",
                                                        "disturbance_observer"};
constexpr std::array<std::string_view, 3> kModelKeys{"model_terms", "reference_feedforward",
                                                     "patient_compensation"};
constexpr std::array<std::string_view, 7> kDifferentiatorKeys{"kind",
                                                              "scheme",
                                                              "known_input",
                                                              "L_duty",
                                                              "cutoff_Hz",
                                                              "acceleration_deg_s2",
                                                              "disturbance_step_deg_s2"};
constexpr std::array<std::string_view, 2> kGroupNames{"column", "arms"};
constexpr std::array<std::string_view, kGainCount> kGainNames{
    kGains[0].key, kGains[1].key, kGains[2].key, kGains[3].key, kGains[4].key,
    kGains[5].key, kGains[6].key, kGains[7].key, kGains[8].key, kGains[9].key};

template <class E>
struct Choice {
  std::string_view word;
  E value;
};
constexpr std::array<Choice<Discretization>, 2> kSchemes{
    {{"explicit", Discretization::explicit_euler}, {"implicit", Discretization::implicit_euler}}};
constexpr std::array<Choice<ErrorSignal>, 2> kErrorSignals{
    {{"measured", ErrorSignal::measured}, {"estimated", ErrorSignal::estimated}}};
constexpr std::array<Choice<RateEstimator>, 3> kEstimators{
    {{"super-twisting", RateEstimator::super_twisting},
     {"filtered-difference", RateEstimator::filtered_difference},
     {"chain-kalman", RateEstimator::chain_kalman}}};

/// Where a value came from: its position and the table that set it ("[feedback]", …).
struct Where {
  std::uint32_t line = 0;
  std::uint32_t column = 0;
  std::uint32_t length = 1;
  std::string table;
};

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

std::uint32_t extent(const toml::source_region& r) {
  return r.begin.line == r.end.line && r.end.column > r.begin.column
             ? static_cast<std::uint32_t>(r.end.column - r.begin.column)
             : 1;
}

class Parser {
 public:
  explicit Parser(std::string_view path) : path_(path) {}

  Result<ControllerSettings> run(std::string_view text, std::string_view name);

 private:
  void report(Severity severity, std::uint32_t line, std::uint32_t column, std::uint32_t length,
              std::string message) {
    for (const Diagnostic& d : diagnostics_)
      if (d.line == line && d.column == column && d.message == message) return;  // once
    Diagnostic d;
    d.severity = severity;
    d.path = path_;
    d.line = line;
    d.column = column;
    d.length = length;
    d.message = std::move(message);
    diagnostics_.push_back(std::move(d));
  }
  void error(const toml::source_region& r, std::string message) {
    report(Severity::error, r.begin.line, r.begin.column, extent(r), std::move(message));
  }
  void error(const Where& w, std::string message) {
    report(Severity::error, w.line, w.column, w.length, std::move(message));
  }
  void warning(const toml::source_region& r, std::string message) {
    report(Severity::warning, r.begin.line, r.begin.column, extent(r), std::move(message));
  }
  /// About a table: at its header, or about the file when the table is the root.
  void error_in(const toml::table& table, std::string message) {
    if (&table == root_ || table.source().begin.line == 0)
      report(Severity::error, 0, 0, 1, std::move(message));
    else
      error(table.source(), std::move(message));
  }

  void allow_only(const toml::table& table, std::span<const std::string_view> allowed,
                  std::string_view where);
  const toml::table* table(const toml::table& parent, std::string_view key, bool required);
  std::optional<bool> boolean(const toml::table& table, std::string_view key,
                              std::string_view where);
  template <class E, std::size_t N>
  std::optional<E> choice(const toml::table& table, std::string_view key, std::string_view where,
                          const std::array<Choice<E>, N>& choices, bool required);
  /// A gain's value (type and range checked) and where it is, or nothing after an error.
  std::optional<std::pair<double, Where>> gain(const toml::node& node, const toml::key& key,
                                               const GainKey& spec, std::string_view where);
  void read_overrides(const toml::table& table, std::string_view where,
                      std::array<std::optional<std::pair<double, Where>>, kGainCount>& out);
  void check_joint(const Settings& s, const std::array<Where, kGainCount>& where);

  std::string path_;
  Diagnostics diagnostics_;
  const toml::table* root_ = nullptr;
  RateEstimator estimator_ = RateEstimator::super_twisting;
};

void Parser::allow_only(const toml::table& table, std::span<const std::string_view> allowed,
                        std::string_view where) {
  for (auto&& [key, node] : table) {
    if (std::find(allowed.begin(), allowed.end(), key.str()) != allowed.end()) continue;
    error(key.source(),
          fmt::format("unknown key `{}`{}{}", key.str(), where, did_you_mean(key.str(), allowed)));
  }
}

const toml::table* Parser::table(const toml::table& parent, std::string_view key, bool required) {
  const toml::node* node = parent.get(key);
  if (node == nullptr) {
    if (required) error_in(parent, fmt::format("missing table [{}]", key));
    return nullptr;
  }
  if (!node->is_table()) {
    error(node->source(), fmt::format("`{}` must be a table ([{}])", key, key));
    return nullptr;
  }
  return node->as_table();
}

std::optional<bool> Parser::boolean(const toml::table& table, std::string_view key,
                                    std::string_view where) {
  const toml::node* node = table.get(key);
  if (node == nullptr) {
    error_in(table, fmt::format("missing `{}`{} (true or false)", key, where));
    return std::nullopt;
  }
  if (!node->is_boolean()) {
    error(node->source(),
          fmt::format("`{}`{} must be true or false, not {}", key, where, type_name(*node)));
    return std::nullopt;
  }
  return node->as_boolean()->get();
}

template <class E, std::size_t N>
std::optional<E> Parser::choice(const toml::table& table, std::string_view key,
                                std::string_view where, const std::array<Choice<E>, N>& choices,
                                bool required) {
  std::array<std::string_view, N> words{};
  for (std::size_t i = 0; i < N; ++i)
    words[i] = choices[i].word;
  const toml::node* node = table.get(key);
  if (node == nullptr) {
    if (required)
      error_in(table, fmt::format("missing `{}`{} (one of {})", key, where, listing(words)));
    return std::nullopt;
  }
  if (!node->is_string()) {
    error(node->source(),
          fmt::format("`{}`{} must be a string, one of {}", key, where, listing(words)));
    return std::nullopt;
  }
  const std::string& word = node->as_string()->get();
  for (const Choice<E>& c : choices)
    if (c.word == word) return c.value;
  error(node->source(), fmt::format("`{}`{} cannot be \"{}\": it is one of {}{}", key, where, word,
                                    listing(words), did_you_mean(word, words)));
  return std::nullopt;
}

std::optional<std::pair<double, Where>> Parser::gain(const toml::node& node, const toml::key& key,
                                                     const GainKey& spec, std::string_view where) {
  if (!(node.is_floating_point() || node.is_integer())) {
    error(node.source(),
          fmt::format("`{}`{} must be a number, not {}", spec.key, where, type_name(node)));
    return std::nullopt;
  }
  const double value = *node.value<double>();
  const bool above = spec.min_excluded ? value > spec.min : value >= spec.min;
  const bool below = spec.max_excluded ? value < spec.max : value <= spec.max;
  if (!std::isfinite(value) || !above || !below) {
    error(node.source(), fmt::format("`{}`{} = {} is outside {}{}, {}{}", spec.key, where, value,
                                     spec.min_excluded ? "(" : "[", spec.min, spec.max,
                                     spec.max_excluded ? ")" : "]"));
    return std::nullopt;
  }
  Where w;
  w.line = key.source().begin.line;
  w.column = key.source().begin.column;
  w.length = static_cast<std::uint32_t>(spec.key.size());
  w.table = std::string(where);
  return std::pair{value, std::move(w)};
}

void Parser::read_overrides(const toml::table& table, std::string_view where,
                            std::array<std::optional<std::pair<double, Where>>, kGainCount>& out) {
  for (auto&& [key, node] : table) {
    const auto it = std::find(kGainNames.begin(), kGainNames.end(), key.str());
    if (it == kGainNames.end()) {
      error(key.source(), fmt::format("`{}`{} cannot be overridden: groups and joints override "
                                      "only the gains ({}){}",
                                      key.str(), where, listing(kGainNames),
                                      did_you_mean(key.str(), kGainNames)));
      continue;
    }
    const std::size_t g = static_cast<std::size_t>(it - kGainNames.begin());
    const bool kalman_gain = g == kKalmanAcceleration || g == kKalmanDisturbance;
    const bool unused = (g == kL && estimator_ != RateEstimator::super_twisting) ||
                        (g == kCutoff && estimator_ != RateEstimator::filtered_difference) ||
                        (kalman_gain && estimator_ != RateEstimator::chain_kalman);
    if (unused)
      warning(key.source(), fmt::format("`{}`{} is ignored: the differentiator's kind does not "
                                        "use it",
                                        key.str(), where));
    out[g] = gain(node, key, kGains[g], where);
  }
}

// The conditions between gains, on one joint's effective settings; each error points at a key
// that takes part (the override's when an override made it fail).
void Parser::check_joint(const Settings& s, const std::array<Where, kGainCount>& where) {
  const bool twisting = s.r1_duty > 0.0 || s.r2_duty > 0.0;
  if (twisting && !(s.r2_duty > 0.0))
    error(where[kR2], fmt::format("r2_duty{} must be > 0 when r1_duty = {} (twisting needs "
                                  "r1 > r2 > 0, eq. 12; set both to 0 for no twisting terms)",
                                  where[kR2].table, s.r1_duty));
  else if (twisting && !(s.r1_duty > s.r2_duty))
    error(!where[kR1].table.empty() || where[kR2].table.empty() ? where[kR1] : where[kR2],
          fmt::format("r1_duty = {} must exceed r2_duty = {} (twisting needs r1 > r2 > 0 and "
                      "r1 − r2 > C, eq. 12 and ERRATA)",
                      s.r1_duty, s.r2_duty));
  if (twisting && s.r1_duty + s.r2_duty >= 1.0)
    error(where[kR1], fmt::format("r1_duty + r2_duty = {:.6g} leaves nothing of the duty range for "
                                  "the model terms: it must stay below 1",
                                  s.r1_duty + s.r2_duty));
  if (s.ki_per_s2 > 0.0 && !(s.integral_limit_duty > 0.0))
    error(where[kIntegralLimit],
          fmt::format("integral_limit_duty{} is 0 while ki_per_s2 = {}: the integral could "
                      "never act (give it a share of the duty range, or set ki_per_s2 = 0)",
                      where[kIntegralLimit].table, s.ki_per_s2));
  if (s.rate_estimator == RateEstimator::super_twisting && !s.differentiator_feed && twisting &&
      !(s.lipschitz_duty > s.r1_duty + s.r2_duty))
    // {:.6g}: a sum of two decimal fractions is rarely one (0.006 + 0.003 = 0.009000000000000001).
    error(where[kL], fmt::format("L_duty = {} must exceed r1_duty + r2_duty = {:.6g}: the pure "
                                 "differentiator (known_input = false) must bound the whole "
                                 "error acceleration, L > r1 + r2 + C (ERRATA)",
                                 s.lipschitz_duty, s.r1_duty + s.r2_duty));
}

Result<ControllerSettings> Parser::run(std::string_view text, std::string_view name) {
  toml::table root;
  try {
    root = toml::parse(text, path_);
  } catch (const toml::parse_error& e) {
    error(e.source(), fmt::format("invalid TOML: {}", e.description()));
    return Result<ControllerSettings>::failure(std::move(diagnostics_));
  }

  root_ = &root;
  allow_only(root, kTopKeys, "");
  ControllerSettings out;
  out.name = std::string(name);
  out.text = std::string(text);
  if (const toml::node* d = root.get("description"); d == nullptr)
    error_in(root, "missing `description` (one line saying what this controller is)");
  else if (!d->is_string())
    error(d->source(), "`description` must be a string");
  else
    out.description = d->as_string()->get();

  Settings base;
  std::array<Where, kGainCount> where{};
  std::array<bool, kGainCount> present{};
  const auto read_gain = [&](const toml::table& t, Gain g) {
    const GainKey& spec = kGains[g];
    const std::string in = fmt::format(" in [{}]", spec.section);
    for (auto&& [key, node] : t) {
      if (key.str() != spec.key) continue;
      present[g] = true;
      if (auto v = gain(node, key, spec, "")) {
        field(base, g) = v->first;
        where[g] = std::move(v->second);
      }
      return;
    }
  };

  if (const toml::table* t = table(root, "feedback", true)) {
    allow_only(*t, kFeedbackKeys, " in [feedback]");
    if (auto v = choice(*t, "twisting", " in [feedback]", kSchemes, false)) base.law_scheme = *v;
    if (auto v = choice(*t, "error", " in [feedback]", kErrorSignals, false))
      base.error_signal = *v;
    if (t->get("disturbance_observer") != nullptr)
      if (auto v = boolean(*t, "disturbance_observer", " in [feedback]"))
        base.disturbance_observer = *v;
    for (const Gain g : {kR1, kR2, kKp, kKd, kKi, kIntegralLimit}) {
      read_gain(*t, g);
      if (!present[g]) error_in(*t, fmt::format("missing `{}` in [feedback]", kGains[g].key));
    }
  }
  if (const toml::table* t = table(root, "model", true)) {
    allow_only(*t, kModelKeys, " in [model]");
    if (auto v = boolean(*t, "model_terms", " in [model]")) base.model_terms = *v;
    if (auto v = boolean(*t, "reference_feedforward", " in [model]"))
      base.reference_feedforward = *v;
    if (auto v = boolean(*t, "patient_compensation", " in [model]")) base.patient_compensation = *v;
  }
  if (const toml::table* t = table(root, "differentiator", true)) {
    allow_only(*t, kDifferentiatorKeys, " in [differentiator]");
    if (auto v = choice(*t, "kind", " in [differentiator]", kEstimators, true)) {
      base.rate_estimator = *v;
      estimator_ = *v;
      if (*v == RateEstimator::super_twisting) {
        if (auto s = choice(*t, "scheme", " in [differentiator]", kSchemes, true))
          base.differentiator_scheme = *s;
        if (auto k = boolean(*t, "known_input", " in [differentiator]"))
          base.differentiator_feed = *k;
        read_gain(*t, kL);
        if (!present[kL]) error_in(*t, "missing `L_duty` in [differentiator]");
        if (const toml::node* c = t->get("cutoff_Hz"))
          warning(c->source(),
                  "`cutoff_Hz` is ignored: only kind = \"filtered-difference\" "
                  "uses it");
      } else if (*v == RateEstimator::chain_kalman) {
        if (auto k = boolean(*t, "known_input", " in [differentiator]"))
          base.differentiator_feed = *k;
        for (const Gain g : {kKalmanAcceleration, kKalmanDisturbance}) {
          read_gain(*t, g);
          if (!present[g])
            error_in(*t, fmt::format("missing `{}` in [differentiator]", kGains[g].key));
        }
        for (const std::string_view unused : {"scheme", "L_duty", "cutoff_Hz"})
          if (const toml::node* c = t->get(unused))
            warning(c->source(), fmt::format("`{}` is ignored by kind = \"chain-kalman\"", unused));
      } else {
        read_gain(*t, kCutoff);
        if (!present[kCutoff]) error_in(*t, "missing `cutoff_Hz` in [differentiator]");
        for (const std::string_view unused :
             {"scheme", "known_input", "L_duty", "acceleration_deg_s2", "disturbance_step_deg_s2"})
          if (const toml::node* c = t->get(unused))
            warning(c->source(),
                    fmt::format("`{}` is ignored by kind = \"filtered-difference\"", unused));
      }
    }
    if (base.error_signal == ErrorSignal::estimated &&
        base.rate_estimator == RateEstimator::filtered_difference)
      if (const toml::table* f = root.get_as<toml::table>("feedback"))
        if (const toml::node* e = f->get("error"))
          error(e->source(),
                "error = \"estimated\" needs an estimator's δ̂_a: [differentiator] kind = "
                "\"super-twisting\" or \"chain-kalman\"");
    if (base.disturbance_observer &&
        !(base.rate_estimator == RateEstimator::chain_kalman && base.differentiator_feed))
      if (const toml::table* f = root.get_as<toml::table>("feedback"))
        if (const toml::node* e = f->get("disturbance_observer"))
          error(e->source(),
                "disturbance_observer = true needs the chain filter fed the model's prediction: "
                "[differentiator] kind = \"chain-kalman\", known_input = true");
  }

  // Overrides: the groups, then single joints, so that a joint's own value wins.
  out.joints.fill(base);
  std::array<std::array<Where, kGainCount>, kJointCount> joint_where;
  joint_where.fill(where);
  const auto apply = [&](std::size_t joint,
                         const std::array<std::optional<std::pair<double, Where>>, kGainCount>& o) {
    for (std::size_t g = 0; g < kGainCount; ++g)
      if (o[g]) {
        field(out.joints[joint], g) = o[g]->first;
        joint_where[joint][g] = o[g]->second;
      }
  };
  if (const toml::table* groups = table(root, "groups", false)) {
    for (auto&& [key, node] : *groups) {
      const std::string group = std::string(key.str());
      if (std::find(kGroupNames.begin(), kGroupNames.end(), group) == kGroupNames.end()) {
        error(key.source(),
              fmt::format("unknown group `{}` in [groups]: the groups are {}{}", group,
                          listing(kGroupNames), did_you_mean(group, kGroupNames)));
        continue;
      }
      if (!node.is_table()) {
        error(node.source(), fmt::format("`{}` in [groups] must be a table", group));
        continue;
      }
      std::array<std::optional<std::pair<double, Where>>, kGainCount> o{};
      read_overrides(*node.as_table(), fmt::format(" in [groups.{}]", group), o);
      for (std::size_t j = 0; j < kJointCount; ++j)
        if (is_column_joint(j) == (group == "column")) apply(j, o);
    }
  }
  if (const toml::table* joints = table(root, "joints", false)) {
    for (auto&& [key, node] : *joints) {
      const std::optional<std::size_t> j = joint_index(key.str());
      if (!j) {
        error(key.source(), fmt::format("unknown joint `{}` in [joints]{}", key.str(),
                                        did_you_mean(key.str(), kJointNames)));
        continue;
      }
      if (!node.is_table()) {
        error(node.source(), fmt::format("`{}` in [joints] must be a table", key.str()));
        continue;
      }
      std::array<std::optional<std::pair<double, Where>>, kGainCount> o{};
      read_overrides(*node.as_table(), fmt::format(" in [joints.{}]", key.str()), o);
      apply(*j, o);
    }
  }

  if (!has_errors(diagnostics_))
    for (std::size_t j = 0; j < kJointCount; ++j)
      check_joint(out.joints[j], joint_where[j]);
  if (has_errors(diagnostics_)) return Result<ControllerSettings>::failure(std::move(diagnostics_));
  return Result<ControllerSettings>::success(std::move(out), std::move(diagnostics_));
}

Diagnostic file_error(std::string path, std::string message) {
  Diagnostic d;
  d.path = std::move(path);
  d.message = std::move(message);
  return d;
}

}  // namespace

Result<ControllerSettings> parse_controller_settings(std::string_view text, std::string_view path,
                                                     std::string_view name) {
  return Parser(path).run(text, name);
}

Result<ControllerSettings> load_controller_settings(const std::filesystem::path& file) {
  std::ifstream stream(file, std::ios::binary);
  if (!stream || std::filesystem::is_directory(file))
    return Result<ControllerSettings>::failure(
        {file_error(file.string(), "cannot read the file: no such file or not readable")});
  std::ostringstream text;
  text << stream.rdbuf();
  return parse_controller_settings(text.str(), file.string(), file.stem().string());
}

std::vector<std::string> controller_names(const std::filesystem::path& models_dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(models_dir / kControllersDir, ec))
    if (entry.is_regular_file(ec) && entry.path().extension() == ".toml")
      names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

Result<ControllerSettings> load_controller(const std::filesystem::path& models_dir,
                                           std::string_view name) {
  const std::vector<std::string> names = controller_names(models_dir);
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::vector<std::string_view> known(names.begin(), names.end());
    const std::string folder = (models_dir / kControllersDir).string();
    return Result<ControllerSettings>::failure({file_error(
        folder, known.empty()
                    ? fmt::format("unknown controller `{}`: no settings files in this folder", name)
                    : fmt::format("unknown controller `{}`: the controllers are {}{}", name,
                                  listing(known), did_you_mean(name, known)))});
  }
  return load_controller_settings(models_dir / kControllersDir / (std::string(name) + ".toml"));
}

}  // namespace dorsa::engine
