#include "engine/plant/fault_injection.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "dsl/plan/joints.hpp"
#include "dsl/plan/pads.hpp"
#include "dsl/text/closest_word.hpp"

namespace dorsa::engine {
namespace {

constexpr std::array<std::string_view, kFaultKindCount> kNames{
    "sensor-stuck", "sensor-noise", "sensor-dropout", "motor-fail", "spasm", "pad-off"};
constexpr std::array<std::string_view, 3> kAxes{"flexion", "side_flexion", "rotation"};

Result<InjectedFault> fail(std::string message) {
  Diagnostic d;
  d.path = "--fault";
  d.message = std::move(message);
  return Result<InjectedFault>::failure({d});
}

template <std::size_t N>
std::string listed(const std::array<std::string_view, N>& words) {
  return fmt::format("{}", fmt::join(words, ", "));
}

template <std::size_t N>
std::string suggestion(std::string_view word, const std::array<std::string_view, N>& words) {
  const std::vector<std::string_view> known(words.begin(), words.end());
  return did_you_mean(word, known, '\'');
}

}  // namespace

std::string_view fault_kind_name(FaultKind kind) {
  return kNames[static_cast<std::size_t>(kind)];
}

FaultTarget fault_target(FaultKind kind) {
  switch (kind) {
    case FaultKind::sensor_stuck:
    case FaultKind::sensor_noise:
    case FaultKind::motor_fail:
      return FaultTarget::joint;
    case FaultKind::spasm:
      return FaultTarget::axis;
    case FaultKind::pad_off:
      return FaultTarget::pad;
    case FaultKind::sensor_dropout:
      return FaultTarget::none;
  }
  return FaultTarget::none;
}

Result<InjectedFault> parse_fault(std::string_view text) {
  const std::size_t at = text.find('@');
  if (at == std::string_view::npos)
    return fail(
        fmt::format("'{}' is not KIND@SECONDS[:TARGET] (e.g. sensor-stuck@12:theta12)", text));
  const std::string_view kind_word = text.substr(0, at);
  InjectedFault fault;
  fault.text = std::string(text);
  bool known = false;
  for (std::size_t k = 0; k < kFaultKindCount; ++k)
    if (kNames[k] == kind_word) fault.kind = static_cast<FaultKind>(k), known = true;
  if (!known)
    return fail(fmt::format("unknown fault kind '{}'{} (the kinds are: {})", kind_word,
                            suggestion(kind_word, kNames), listed(kNames)));
  std::string_view rest = text.substr(at + 1);
  const std::size_t colon = rest.find(':');
  const std::string_view seconds = rest.substr(0, colon);
  const std::string_view target =
      colon == std::string_view::npos ? std::string_view{} : rest.substr(colon + 1);
  const auto [end, error] =
      std::from_chars(seconds.data(), seconds.data() + seconds.size(), fault.at_s);
  if (seconds.empty() || error != std::errc{} || end != seconds.data() + seconds.size() ||
      !std::isfinite(fault.at_s) || fault.at_s < 0.0)
    return fail(fmt::format("'{}' in '{}': the time must be a number of seconds, 0 or more",
                            seconds, text));
  const FaultTarget needs = fault_target(fault.kind);
  if (needs == FaultTarget::none) {
    if (colon != std::string_view::npos)
      return fail(fmt::format("'{}' takes no target (it strikes every sensor): write {}@{}", text,
                              kind_word, seconds));
    return Result<InjectedFault>::success(fault);
  }
  if (target.empty()) {
    const std::string_view what = needs == FaultTarget::joint  ? "a joint (theta11 … alpha5)"
                                  : needs == FaultTarget::axis ? "a trunk axis (flexion, "
                                                                 "side_flexion, rotation)"
                                                               : "a pad (shoulder_left … "
                                                                 "hip_right, or 1 … 6)";
    return fail(fmt::format("'{}' needs {}: {}@{}:TARGET", text, what, kind_word, seconds));
  }
  if (needs == FaultTarget::joint) {
    if (const auto j = joint_index(target)) {
      fault.target = *j;
      return Result<InjectedFault>::success(fault);
    }
    return fail(
        fmt::format("unknown joint '{}'{} (the joints are theta11 … theta63, alpha1 … "
                    "alpha5)",
                    target, suggestion(target, kJointNames)));
  }
  if (needs == FaultTarget::axis) {
    for (std::size_t a = 0; a < kAxes.size(); ++a)
      if (kAxes[a] == target) {
        fault.target = a;
        return Result<InjectedFault>::success(fault);
      }
    return fail(fmt::format("unknown trunk axis '{}'{} (the axes are: {})", target,
                            suggestion(target, kAxes), listed(kAxes)));
  }
  std::array<std::string_view, kPadCount> pads{};
  for (std::size_t p = 0; p < kPadCount; ++p) {
    pads[p] = pad_name(p);
    if (pads[p] == target || (target.size() == 1 && target[0] == static_cast<char>('1' + p))) {
      fault.target = p;
      return Result<InjectedFault>::success(fault);
    }
  }
  return fail(fmt::format("unknown pad '{}'{} (the pads are: {}, or 1 … 6)", target,
                          suggestion(target, pads), listed(pads)));
}

}  // namespace dorsa::engine
