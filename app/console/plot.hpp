// Terminal plots laid out as cells: which series each cell shows, not how (the drawing picks
// the glyphs, Unicode or ASCII, colour or not). Pure, so that tests can read a plot's shape.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace dorsa::app::console {

struct PlotGrid {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> cells;  ///< row-major, row 0 at the top; 0 empty, else series + 1
  double y_min = 0.0;
  double y_max = 0.0;
  std::uint8_t at(int x, int y) const {
    return cells[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(x)];
  }
};

/// Lines of several series, each sampled at `width` points (NaN: no point). A vertical jump
/// between neighbours is filled so a steep line stays unbroken. The range covers every value
/// (and `min_span` at least, centred) unless `range` fixes it.
PlotGrid line_plot(std::span<const std::vector<double>> series, int width, int height,
                   double min_span = 1.0,
                   std::optional<std::pair<double, double>> range = std::nullopt);

/// One series as filled columns from 0: each column's height in eighths of a cell
/// (0 … 8·height). The top is the largest value, at least `min_top`.
struct ColumnPlot {
  int width = 0;
  int height = 0;
  std::vector<int> eighths;
  double y_max = 0.0;
};
ColumnPlot column_plot(std::span<const double> values, int height, double min_top);

/// A series brought to `width` points, each the max of its share of the values (peaks survive
/// any zoom); NaN where a share is empty.
std::vector<double> peaks_to_width(std::span<const double> values, int width);

}  // namespace dorsa::app::console
