#include "engine/control/controller_settings.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <span>
#include <utility>

#include <fmt/format.h>

#include "dsl/settings/settings_file.hpp"
#include "dsl/text/closest_word.hpp"

namespace dorsa::engine {
namespace {

using Settings = JointControlSettings;
using settings::Range;

// The gains that groups and joints may override, where they live in the file and their range.
struct GainKey {
  std::string_view key;
  std::string_view section;
  double Settings::*member;
  Range range;
  std::string_view unit;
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
    {"r1_duty", "feedback", &Settings::r1_duty, Range::below(0.0, 1.0), ""},
    {"r2_duty", "feedback", &Settings::r2_duty, Range::below(0.0, 1.0), ""},
    {"kp_per_s", "feedback", &Settings::kp_per_s, Range::closed(0.0, 1e4), "1/s"},
    {"kd", "feedback", &Settings::kd, Range::closed(0.0, 1e3), ""},
    {"ki_per_s2", "feedback", &Settings::ki_per_s2, Range::closed(0.0, 1e6), "1/s²"},
    {"integral_limit_duty", "feedback", &Settings::integral_limit_duty, Range::closed(0.0, 1.0),
     ""},
    {"L_duty", "differentiator", &Settings::lipschitz_duty, Range::above(0.0, 100.0), ""},
    {"cutoff_Hz", "differentiator", &Settings::derivative_cutoff_Hz, Range::above(0.0, 1e4), "Hz"},
    // The chain filter's tuning (chain_kalman_filter.hpp) sits in a nested struct, which a
    // pointer to member cannot reach: field() below.
    {"acceleration_deg_s2", "differentiator", nullptr, Range::above(0.0, 1e7), "deg/s²"},
    {"disturbance_step_deg_s2", "differentiator", nullptr, Range::above(0.0, 1e7), "deg/s²"},
}};

/// The gain's field in one joint's settings.
double& field(Settings& s, std::size_t gain) {
  if (gain == kKalmanAcceleration) return s.kalman.acceleration_deg_s2;
  if (gain == kKalmanDisturbance) return s.kalman.disturbance_step_deg_s2;
  return s.*kGains[gain].member;
}

constexpr std::array<std::string_view, 2> kGroupNames{"column", "arms"};
constexpr std::array<std::string_view, kGainCount> kGainNames{
    kGains[0].key, kGains[1].key, kGains[2].key, kGains[3].key, kGains[4].key,
    kGains[5].key, kGains[6].key, kGains[7].key, kGains[8].key, kGains[9].key};

constexpr std::array<settings::Choice<Discretization>, 2> kSchemes{
    {{"explicit", Discretization::explicit_euler}, {"implicit", Discretization::implicit_euler}}};
constexpr std::array<settings::Choice<ErrorSignal>, 2> kErrorSignals{
    {{"measured", ErrorSignal::measured}, {"estimated", ErrorSignal::estimated}}};
constexpr std::array<settings::Choice<RateEstimator>, 3> kEstimators{
    {{"super-twisting", RateEstimator::super_twisting},
     {"filtered-difference", RateEstimator::filtered_difference},
     {"chain-kalman", RateEstimator::chain_kalman}}};

/// Where a value came from: its key's position and the table that set it (" in [groups.arms]"
/// for an override, "" for the base value).
struct Where {
  toml::source_region key;
  std::string table;
};

/// The position of `key` in `table` (toml++ keeps it on the key, not in the table's lookup).
toml::source_region key_region(const toml::table& table, std::string_view key) {
  for (auto&& [k, node] : table)
    if (k.str() == key) return k.source();
  return table.source();
}

using Overrides = std::array<std::optional<std::pair<double, Where>>, kGainCount>;

class Parser {
 public:
  explicit Parser(settings::SettingsFile& file) : f_(file) {}

  Result<ControllerSettings> run(std::string_view name);

 private:
  void error(const Where& w, std::string message) {
    toml::source_region r = w.key;
    f_.error(r, std::move(message));
  }
  /// A gain as a field: range checked; its value and where it is go to `out`.
  settings::Field gain(Gain g, const toml::table& table, std::string_view where,
                       std::optional<std::pair<double, Where>>& out) {
    double scratch = 0.0;
    settings::Field field = settings::real(kGains[g].key, scratch, kGains[g].range, kGains[g].unit);
    field.set_real = [&out, &table, g,
                      where = std::string(settings::SettingsFile::in(where))](double v) {
      out = std::pair{v, Where{key_region(table, kGains[g].key), where}};
    };
    return field;
  }
  /// A key that the differentiator's kind does not use: a warning, never an error.
  settings::Field ignored(std::string_view key, std::string_view why) {
    return settings::custom(key,
                            [this, key, why](const toml::node&, const toml::key& k) {
                              f_.warning(k.source(), fmt::format("`{}` is ignored: {}", key, why));
                            })
        .optional();
  }
  void read_overrides(const toml::table& table, std::string_view where, Overrides& out);
  void check_joint(const Settings& s, const std::array<Where, kGainCount>& where);

  settings::SettingsFile& f_;
  RateEstimator estimator_ = RateEstimator::super_twisting;
};

void Parser::read_overrides(const toml::table& table, std::string_view where, Overrides& out) {
  settings::Fields fields;
  for (std::size_t g = 0; g < kGainCount; ++g) {
    const bool kalman_gain = g == kKalmanAcceleration || g == kKalmanDisturbance;
    const bool unused = (g == kL && estimator_ != RateEstimator::super_twisting) ||
                        (g == kCutoff && estimator_ != RateEstimator::filtered_difference) ||
                        (kalman_gain && estimator_ != RateEstimator::chain_kalman);
    if (unused)
      fields.push_back(ignored(kGains[g].key, "the differentiator's kind does not use it"));
    else
      fields.push_back(gain(static_cast<Gain>(g), table, where, out[g]).optional());
  }
  f_.read(
      table, where, fields,
      fmt::format("groups and joints override only the gains: {}", settings::listing(kGainNames)));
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

Result<ControllerSettings> Parser::run(std::string_view name) {
  ControllerSettings out;
  out.name = std::string(name);
  out.text = f_.text();
  if (!f_.parsed()) return Result<ControllerSettings>::failure(f_.take_diagnostics());
  const toml::table& root = f_.root();

  // The differentiator's kind decides which of its keys are required: read it first.
  if (const auto word = root.at_path("differentiator.kind").value<std::string_view>())
    for (const auto& c : kEstimators)
      if (c.word == *word) estimator_ = c.value;
  const bool super_twisting = estimator_ == RateEstimator::super_twisting;
  const bool chain_kalman = estimator_ == RateEstimator::chain_kalman;

  Settings base;
  Overrides read{};
  const toml::table empty;
  const toml::table& feedback = root["feedback"].as_table() ? *root["feedback"].as_table() : empty;
  const toml::table& diff =
      root["differentiator"].as_table() ? *root["differentiator"].as_table() : empty;
  settings::Fields feedback_fields{
      settings::choice("twisting", base.law_scheme, kSchemes).optional(),
      settings::choice("error", base.error_signal, kErrorSignals).optional(),
      settings::boolean("disturbance_observer", base.disturbance_observer).optional()};
  for (const Gain g : {kR1, kR2, kKp, kKd, kKi, kIntegralLimit})
    feedback_fields.push_back(gain(g, feedback, "", read[g]));
  settings::Fields differentiator_fields{
      settings::choice("kind", base.rate_estimator, kEstimators)};
  if (super_twisting) {
    differentiator_fields.push_back(
        settings::choice("scheme", base.differentiator_scheme, kSchemes));
    differentiator_fields.push_back(settings::boolean("known_input", base.differentiator_feed));
    differentiator_fields.push_back(gain(kL, diff, "", read[kL]));
    for (const std::string_view unused :
         {"cutoff_Hz", "acceleration_deg_s2", "disturbance_step_deg_s2"})
      differentiator_fields.push_back(ignored(unused, "kind = \"super-twisting\" does not use it"));
  } else if (chain_kalman) {
    differentiator_fields.push_back(settings::boolean("known_input", base.differentiator_feed));
    for (const Gain g : {kKalmanAcceleration, kKalmanDisturbance})
      differentiator_fields.push_back(gain(g, diff, "", read[g]));
    for (const std::string_view unused : {"scheme", "L_duty", "cutoff_Hz"})
      differentiator_fields.push_back(ignored(unused, "kind = \"chain-kalman\" does not use it"));
  } else {
    differentiator_fields.push_back(gain(kCutoff, diff, "", read[kCutoff]));
    for (const std::string_view unused :
         {"scheme", "known_input", "L_duty", "acceleration_deg_s2", "disturbance_step_deg_s2"})
      differentiator_fields.push_back(
          ignored(unused, "kind = \"filtered-difference\" does not use it"));
  }

  std::vector<std::pair<std::string, const toml::table*>> groups, joints;
  const auto named_tables = [this](std::string_view table, std::string_view noun,
                                   std::span<const std::string_view> names,
                                   std::vector<std::pair<std::string, const toml::table*>>& into) {
    return settings::custom(
               table,
               [this, table, noun, names, &into](const toml::node& node, const toml::key&) {
                 if (!node.is_table())
                   return f_.error(node, fmt::format("`{}` must be a table, not {}", table,
                                                     settings::type_name(node)));
                 for (auto&& [key, value] : *node.as_table()) {
                   if (std::find(names.begin(), names.end(), key.str()) == names.end()) {
                     f_.unknown(key.source(), noun, key.str(), table, names);
                   } else if (!value.is_table()) {
                     f_.error(value, fmt::format("`{}` in [{}] must be a table, not {}", key.str(),
                                                 table, settings::type_name(value)));
                   } else {
                     into.emplace_back(std::string(key.str()), value.as_table());
                   }
                 }
               })
        .optional();
  };
  f_.read(root, "",
          {settings::string("description", out.description),
           settings::table("feedback", feedback_fields),
           settings::table("model",
                           {settings::boolean("model_terms", base.model_terms),
                            settings::boolean("reference_feedforward", base.reference_feedforward),
                            settings::boolean("patient_compensation", base.patient_compensation)}),
           settings::table("differentiator", differentiator_fields),
           named_tables("groups", "group", kGroupNames, groups),
           named_tables("joints", "joint", kJointNames, joints)});

  std::array<Where, kGainCount> where{};
  for (std::size_t g = 0; g < kGainCount; ++g)
    if (read[g]) {
      field(base, g) = read[g]->first;
      where[g] = read[g]->second;
    }
  if (base.error_signal == ErrorSignal::estimated &&
      base.rate_estimator == RateEstimator::filtered_difference)
    if (const toml::node* e = root.at_path("feedback.error").node())
      f_.error(*e,
               "error = \"estimated\" needs an estimator's δ̂_a: [differentiator] kind = "
               "\"super-twisting\" or \"chain-kalman\"");
  if (base.disturbance_observer && !(chain_kalman && base.differentiator_feed))
    if (const toml::node* e = root.at_path("feedback.disturbance_observer").node())
      f_.error(*e,
               "disturbance_observer = true needs the chain filter fed the model's prediction: "
               "[differentiator] kind = \"chain-kalman\", known_input = true");

  // Overrides: the groups, then single joints, so that a joint's own value wins.
  out.joints.fill(base);
  std::array<std::array<Where, kGainCount>, kJointCount> joint_where;
  joint_where.fill(where);
  const auto apply = [&](std::size_t joint, const Overrides& o) {
    for (std::size_t g = 0; g < kGainCount; ++g)
      if (o[g]) {
        field(out.joints[joint], g) = o[g]->first;
        joint_where[joint][g] = o[g]->second;
      }
  };
  // In the file's order of groups (column, then arms) whatever toml++'s order of keys.
  for (const std::string_view group : kGroupNames)
    for (const auto& [name_, table] : groups)
      if (name_ == group) {
        Overrides o{};
        read_overrides(*table, fmt::format("groups.{}", group), o);
        for (std::size_t j = 0; j < kJointCount; ++j)
          if (is_column_joint(j) == (group == "column")) apply(j, o);
      }
  for (const auto& [joint, table] : joints) {
    Overrides o{};
    read_overrides(*table, fmt::format("joints.{}", joint), o);
    apply(*joint_index(joint), o);
  }

  if (f_.ok())
    for (std::size_t j = 0; j < kJointCount; ++j)
      check_joint(out.joints[j], joint_where[j]);
  if (!f_.ok()) return Result<ControllerSettings>::failure(f_.take_diagnostics());
  return Result<ControllerSettings>::success(std::move(out), f_.take_diagnostics());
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
  settings::SettingsFile file = settings::SettingsFile::parse(text, path);
  return Parser(file).run(name);
}

Result<ControllerSettings> load_controller_settings(const std::filesystem::path& file) {
  settings::SettingsFile f = settings::SettingsFile::read(file);
  return Parser(f).run(file.stem().string());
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
                                  settings::listing(known), did_you_mean(name, known)))});
  }
  return load_controller_settings(models_dir / kControllersDir / (std::string(name) + ".toml"));
}

}  // namespace dorsa::engine
