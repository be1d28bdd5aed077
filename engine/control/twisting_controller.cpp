#include "engine/control/twisting_controller.hpp"

#include <algorithm>
#include <limits>

#include "engine/control/sign.hpp"

namespace dorsa::engine {

double explicit_twisting(double error, double error_rate, TwistingGains gains) {
  return -gains.r1 * sign(error) - gains.r2 * sign(error_rate);
}

double implicit_twisting(double error, double error_rate, TwistingGains gains, double sample_s) {
  const double T = sample_s;
  // The predicted error e + T ė + T² u/2 and rate ė + T u increase with u and vanish at u_a and
  // u_b, so that the inclusion reads 0 ∈ G(u) = u + r1 Sgn(u − u_a) + r2 Sgn(u − u_b): G is the
  // identity plus two upward steps, strictly increasing, and crosses 0 exactly once. Visit the
  // sign cases in increasing order of u — (−,−), one sign zero at the lower break, (+,−) or
  // (−,+), zero at the upper break, (+,+) — and stop at the first whose G reaches 0: there the
  // solution lies, either inside the interval (a regular case: u = −r1 s_a − r2 s_b) or at the
  // break (a sliding case: one predicted quantity is exactly 0, its Sgn takes the value that
  // balances). Ordering by G's monotonicity instead of testing each case on its own means
  // rounding can never leave every case rejected.
  const double u_a = -(error + T * error_rate) / (0.5 * T * T);
  const double u_b = -error_rate / T;
  const double r1 = gains.r1;
  const double r2 = gains.r2;
  // The signs of the predicted error and rate just left of a point x, and G there and just
  // right of it.
  const auto s_a = [&](double x) { return x > u_a ? 1.0 : -1.0; };
  const auto s_b = [&](double x) { return x > u_b ? 1.0 : -1.0; };
  const auto g_left = [&](double x) { return x + r1 * s_a(x) + r2 * s_b(x); };
  const auto g_right = [&](double x) {
    return x + r1 * (x >= u_a ? 1.0 : -1.0) + r2 * (x >= u_b ? 1.0 : -1.0);
  };
  const double breaks[2] = {std::min(u_a, u_b), std::max(u_a, u_b)};
  double interval_start = -std::numeric_limits<double>::infinity();
  for (const double x : breaks) {
    if (g_left(x) >= 0.0) {
      // Regular case in the open interval left of x: G(u) = u + r1 s_a + r2 s_b there.
      return std::clamp(-(r1 * s_a(x) + r2 * s_b(x)), interval_start, x);
    }
    if (g_right(x) >= 0.0) return x;  // sliding case: 0 lies in G's jump at x
    interval_start = x;
  }
  return -(r1 + r2);  // (+,+): both predicted quantities stay positive
}

}  // namespace dorsa::engine
