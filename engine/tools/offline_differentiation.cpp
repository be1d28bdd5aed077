#include "engine/tools/offline_differentiation.hpp"

#include <cmath>
#include <utility>

#include <fmt/format.h>

namespace dorsa::engine {
namespace {

Diagnostic about_arguments(Severity severity, std::string message) {
  Diagnostic d;
  d.severity = severity;
  d.message = std::move(message);
  return d;
}

}  // namespace

Result<DifferentiatedSignal> differentiate(const RecordedSignal& signal,
                                           const DifferentiationOptions& options) {
  Diagnostics diagnostics;
  const double T = options.sample_s;
  const double L = options.lipschitz_bound;
  if (!(std::isfinite(T) && T > 0.0))
    diagnostics.push_back(about_arguments(
        Severity::error, fmt::format("--T must be a sample time > 0 s, not {}", T)));
  if (!(std::isfinite(L) && L > 0.0))
    diagnostics.push_back(about_arguments(
        Severity::error,
        fmt::format("--L must be > 0 (a bound of the signal's second derivative), not {}", L)));
  if (has_errors(diagnostics)) return Result<DifferentiatedSignal>::failure(std::move(diagnostics));

  const std::size_t n = signal.value.size();
  const bool timed = !signal.time_column.empty() && signal.t_s.size() == n;
  if (timed && n >= 2) {
    bool increasing = true;
    for (std::size_t k = 1; k < n; ++k)
      increasing = increasing && signal.t_s[k] > signal.t_s[k - 1];
    const double mean_step = (signal.t_s[n - 1] - signal.t_s[0]) / static_cast<double>(n - 1);
    if (!increasing)
      diagnostics.push_back(about_arguments(
          Severity::warning, fmt::format("the `{}` column does not increase everywhere; the "
                                         "derivative assumes samples every --T = {} s",
                                         signal.time_column, T)));
    else if (std::abs(mean_step - T) > 0.01 * T)
      diagnostics.push_back(about_arguments(
          Severity::warning,
          fmt::format("the `{}` column advances by {:.6g} s a sample on average, --T says {} s: "
                      "the derivative assumes --T",
                      signal.time_column, mean_step, T)));
  }

  DifferentiatedSignal out;
  out.t_s.resize(n);
  out.value = signal.value;
  out.estimate.resize(n);
  out.derivative.resize(n);
  const SuperTwistingDifferentiator differentiator(SuperTwistingGains::levant(L), options.scheme,
                                                   T);
  SuperTwistingState state;
  for (std::size_t k = 0; k < n; ++k) {
    if (k == 0)
      state = SuperTwistingDifferentiator::start(signal.value[0]);
    else
      differentiator.step(state, signal.value[k], 0.0);
    out.t_s[k] = timed ? signal.t_s[k] : static_cast<double>(k) * T;
    out.estimate[k] = state.estimate;
    out.derivative[k] = state.derivative;
  }
  return Result<DifferentiatedSignal>::success(std::move(out), std::move(diagnostics));
}

}  // namespace dorsa::engine
