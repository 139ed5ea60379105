#pragma once
// What every plot is made of (private to animat_render): colours, ticks, axes, series, legend,
// and the single-panel line plot the table plots share.
#include <filesystem>
#include <string>
#include <vector>

#include "animat/tools/plot.hpp"
#include "canvas.hpp"

namespace animat::tools::detail {

// Tableau-like categorical colours, distinct in print and for common colour blindness.
inline constexpr Colour kBlue{0.122, 0.467, 0.706}, kRed{0.839, 0.153, 0.157}, kOrange{1.0, 0.498, 0.055},
    kGreen{0.173, 0.627, 0.173}, kPurple{0.580, 0.404, 0.741}, kBrown{0.549, 0.337, 0.294}, kPink{0.890, 0.467, 0.761},
    kGrey{0.498, 0.498, 0.498}, kOlive{0.737, 0.741, 0.133}, kCyan{0.090, 0.745, 0.812};
const std::vector<Colour>& categorical();
// Viridis, sampled at ten points: perceptually uniform and readable in grey.
Colour viridis(double v);

struct Ticks {
  std::vector<double> values;
  int decimals = 0;
};
Ticks nice_ticks(double lo, double hi, int target);
std::string tick_label(double v, int decimals);
// Extends [lo, hi] outwards to the nearest ticks, so the data sit inside a round frame.
void round_range(double& lo, double& hi, int target);

struct Axes {
  double x = 0, y = 0, w = 0, h = 0;      // plotting area, px
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;  // data range
  // Halved before subtracting: a difference of two finite doubles may overflow (1e308 - -1e308),
  // half of each never does, and the ratio is the same.
  double px(double v) const { return x + (0.5 * v - 0.5 * x0) / (0.5 * x1 - 0.5 * x0) * w; }
  double py(double v) const { return y + h - (0.5 * v - 0.5 * y0) / (0.5 * y1 - 0.5 * y0) * h; }
};

inline constexpr double kTickFont = 11.0, kLabelFont = 12.5, kTitleFont = 14.0;

void draw_axes(Canvas& cv, const Axes& a, const std::string& xlabel, const std::string& ylabel, bool x_labels = true,
               int yticks = 5, bool grid = true);

struct Series {
  std::string label;
  Colour colour;
  bool dashed = false;
  bool markers = false;
  std::vector<double> x, y;
};

void draw_series(Canvas& cv, const Axes& a, const Series& s);
// Legend on a white box in the inner corner that hides the fewest data points (or outside, to
// the right, when `outside`).
void draw_legend(Canvas& cv, const Axes& a, const std::vector<const Series*>& entries, bool outside = false);
void data_range(const std::vector<Series>& series, double& x0, double& x1, double& y0, double& y1);
void check_plot_options(const PlotOptions& o);

// One panel of series against x with a legend: the speed and fitness plots.
void line_plot(const std::filesystem::path& out, const PlotOptions& o, const std::string& title,
               const std::string& xlabel, const std::string& ylabel, std::vector<Series>& series, bool zero_based_y);

}  // namespace animat::tools::detail
