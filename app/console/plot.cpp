#include "app/console/plot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dorsa::app::console {

PlotGrid line_plot(std::span<const std::vector<double>> series, int width, int height,
                   double min_span, std::optional<std::pair<double, double>> range) {
  PlotGrid grid;
  grid.width = std::max(width, 0);
  grid.height = std::max(height, 0);
  grid.cells.assign(static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(grid.height),
                    0);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& s : series)
    for (const double v : s)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (range) {
    lo = range->first, hi = range->second;
  } else if (!std::isfinite(lo)) {
    lo = -0.5 * min_span, hi = 0.5 * min_span;
  } else if (hi - lo < min_span) {
    const double mid = 0.5 * (lo + hi);
    lo = mid - 0.5 * min_span, hi = mid + 0.5 * min_span;
  }
  grid.y_min = lo, grid.y_max = hi;
  if (grid.width == 0 || grid.height == 0 || !(hi > lo)) return grid;

  const auto row_of = [&](double v) {
    const double share = (v - lo) / (hi - lo);
    const int row = grid.height - 1 - static_cast<int>(std::lround(share * (grid.height - 1)));
    return std::clamp(row, 0, grid.height - 1);
  };
  for (std::size_t s = 0; s < series.size(); ++s) {
    const auto mark = static_cast<std::uint8_t>(s + 1);
    int previous = -1;  // the row of the previous point; −1: none
    for (int x = 0; x < grid.width && x < static_cast<int>(series[s].size()); ++x) {
      const double v = series[s][static_cast<std::size_t>(x)];
      if (!std::isfinite(v)) {
        previous = -1;
        continue;
      }
      const int row = row_of(v);
      // A jump from the previous point is drawn in this column, so a steep line stays joined.
      const int from = previous >= 0 ? std::min(previous, row) : row;
      const int to = previous >= 0 ? std::max(previous, row) : row;
      for (int y = from; y <= to; ++y)
        grid.cells[static_cast<std::size_t>(y * grid.width + x)] = mark;
      previous = row;
    }
  }
  return grid;
}

ColumnPlot column_plot(std::span<const double> values, int height, double min_top) {
  ColumnPlot plot;
  plot.width = static_cast<int>(values.size());
  plot.height = std::max(height, 0);
  double top = min_top;
  for (const double v : values)
    if (std::isfinite(v)) top = std::max(top, v);
  plot.y_max = top;
  plot.eighths.reserve(values.size());
  for (const double v : values) {
    const double share = std::isfinite(v) && top > 0.0 ? std::clamp(v / top, 0.0, 1.0) : 0.0;
    plot.eighths.push_back(static_cast<int>(std::lround(share * 8.0 * plot.height)));
  }
  return plot;
}

std::vector<double> peaks_to_width(std::span<const double> values, int width) {
  std::vector<double> out(static_cast<std::size_t>(std::max(width, 0)),
                          std::numeric_limits<double>::quiet_NaN());
  if (values.empty() || width <= 0) return out;
  const double per = static_cast<double>(values.size()) / width;
  for (int x = 0; x < width; ++x) {
    auto first = static_cast<std::size_t>(std::floor(x * per));
    auto last = static_cast<std::size_t>(std::floor((x + 1) * per));
    if (per < 1.0) last = first + 1;  // fewer values than columns: each value spans columns
    last = std::min(last, values.size());
    double peak = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = first; i < last; ++i)
      if (std::isfinite(values[i]) && !(values[i] <= peak)) peak = values[i];
    out[static_cast<std::size_t>(x)] = peak;
  }
  return out;
}

}  // namespace dorsa::app::console
