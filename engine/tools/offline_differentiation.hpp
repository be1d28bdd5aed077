// The super-twisting differentiator run over a recorded signal (`dorsa differentiate`): what an
// engineer checks a sensor log with before trusting L for the live loop.
#pragma once

#include <vector>

#include "dsl/plan/diagnostic.hpp"
#include "engine/control/super_twisting_differentiator.hpp"
#include "engine/tools/signal_csv.hpp"

namespace dorsa::engine {

struct DifferentiationOptions {
  double sample_s = 0.01;        ///< T: the step the differentiator takes between samples
  double lipschitz_bound = 1.0;  ///< L, in the signal's units per s² (l_a = 1.5√L, l_b = 1.1 L)
  Discretization scheme = Discretization::explicit_euler;
};

struct DifferentiatedSignal {
  std::vector<double> t_s;         ///< the time column's values, else k·T
  std::vector<double> value;       ///< the samples
  std::vector<double> estimate;    ///< est_a
  std::vector<double> derivative;  ///< est_b
};

/// The pure differentiator (feed = 0: a log carries no model) from est_a = first sample,
/// est_b = 0; sample k's estimates use samples 0…k (implicit) or 0…k−1 (explicit, eq. 29).
/// Errors for T or L not > 0; a warning when the time column's mean step differs from T by
/// more than 1 % or the time column does not increase (the derivative assumes T).
[[nodiscard]] Result<DifferentiatedSignal> differentiate(const RecordedSignal& signal,
                                                         const DifferentiationOptions& options);

}  // namespace dorsa::engine
