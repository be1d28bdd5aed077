#include "engine/tools/arm_row_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace dorsa::engine {

namespace {

/// Grid points from −negative to +positive in steps of at most `step`, ends included.
std::vector<double> axis_grid(const AxisMaxima& axis, double step) {
  const double span = axis.positive_deg + axis.negative_deg;
  const int n = std::max(1, static_cast<int>(std::ceil(span / step - 1e-9)));
  std::vector<double> values;
  for (int i = 0; i <= n; ++i)
    values.push_back(-axis.negative_deg + span * i / n);
  return values;
}

double round_out(double value, bool up) {
  const double unit = 5.0;
  return up ? unit * std::ceil(value / unit - 1e-9) : unit * std::floor(value / unit + 1e-9);
}

}  // namespace

ArmRowFit fit_arm_rows(const PadConsistentKinematicMap& map, const PostureMaxima& box,
                       double margin_deg, double step_deg) {
  ArmRowFit fit;
  fit.deg_per_deg = map.linear().coefficients();
  for (std::size_t a = 0; a < kTrunkAxisCount; ++a) {
    TrunkPosture plus, minus;
    plus[kTrunkAxes[a]] = step_deg;
    minus[kTrunkAxes[a]] = -step_deg;
    const JointVector slope = (map.joints_deg(plus) - map.joints_deg(minus)) / (2.0 * step_deg);
    for (std::size_t j = 0; j < kArmCount * kJointsPerArm; ++j)
      fit.deg_per_deg(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(a)) =
          slope[static_cast<Eigen::Index>(j)];
  }

  constexpr double inf = std::numeric_limits<double>::infinity();
  fit.ik_range.fill({inf, -inf});
  for (double f : axis_grid(box[0], 5.0))
    for (double s : axis_grid(box[1], 5.0))
      for (double r : axis_grid(box[2], 4.5)) {
        const PadKinematicsSolution solution = map.solve({f, s, r});
        ++fit.postures;
        fit.all_converged = fit.all_converged && solution.converged;
        fit.max_pad_error_m = std::max(fit.max_pad_error_m, solution.max_pad_error_m);
        for (std::size_t j = 0; j < kJointCount; ++j) {
          const double q = solution.joints_deg[static_cast<Eigen::Index>(j)];
          fit.ik_range[j].min_deg = std::min(fit.ik_range[j].min_deg, q);
          fit.ik_range[j].max_deg = std::max(fit.ik_range[j].max_deg, q);
        }
      }
  fit.linear_range = LinearKinematicMap{fit.deg_per_deg, map.limits()}.range_over(box);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const double lo = std::min(fit.ik_range[j].min_deg, fit.linear_range[j].min_deg);
    const double hi = std::max(fit.ik_range[j].max_deg, fit.linear_range[j].max_deg);
    fit.suggested_limits[j] = {round_out(lo - margin_deg, false), round_out(hi + margin_deg, true)};
  }
  return fit;
}

std::string format_arm_rows(const ArmRowFit& fit) {
  // Values that round to zero print as 0.0, never -0.0.
  const auto clean = [](double v, double unit) { return std::abs(v) < 0.5 * unit ? 0.0 : v; };
  std::string out;
  for (std::size_t j = 0; j < kArmCount * kJointsPerArm; ++j) {
    const auto row = static_cast<Eigen::Index>(j);
    const auto c = [&](Eigen::Index a) { return clean(fit.deg_per_deg(row, a), 1e-3); };
    out += fmt::format(
        "[[joint]]\nname = \"{}\"  # exact Q over the box: [{:.1f}, {:.1f}] deg\n"
        "deg_per_deg = {{ flexion = {:.3f}, side_flexion = {:.3f}, rotation = {:.3f} }}\n"
        "min_deg = {:.1f}\nmax_deg = {:.1f}\n\n",
        kJointNames[j], clean(fit.ik_range[j].min_deg, 0.1), clean(fit.ik_range[j].max_deg, 0.1),
        c(0), c(1), c(2), fit.suggested_limits[j].min_deg, fit.suggested_limits[j].max_deg);
  }
  return out;
}

}  // namespace dorsa::engine
