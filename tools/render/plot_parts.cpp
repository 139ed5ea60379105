#include "plot_parts.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace animat::tools::detail {

const std::vector<Colour>& categorical() {
  static const std::vector<Colour> c{kBlue, kRed, kGreen, kOrange, kPurple, kBrown, kPink, kGrey, kOlive, kCyan};
  return c;
}
// Viridis, sampled at ten points: perceptually uniform and readable in grey.
Colour viridis(double v) {
  static const Colour k[] = {{0.267, 0.005, 0.329}, {0.283, 0.141, 0.458}, {0.254, 0.265, 0.530}, {0.207, 0.372, 0.553},
                             {0.164, 0.471, 0.558}, {0.128, 0.567, 0.551}, {0.135, 0.659, 0.518}, {0.267, 0.749, 0.441},
                             {0.478, 0.821, 0.318}, {0.741, 0.873, 0.150}, {0.993, 0.906, 0.144}};
  v = v >= 0.0 ? std::min(v, 1.0) * 10.0 : 0.0;  // NaN (an overflowed mean) shows as the lowest colour
  const int i = std::min(9, static_cast<int>(v));
  const double f = v - i;
  return {k[i].r + f * (k[i + 1].r - k[i].r), k[i].g + f * (k[i + 1].g - k[i].g), k[i].b + f * (k[i + 1].b - k[i].b)};
}

Ticks nice_ticks(double lo, double hi, int target) {
  Ticks t;
  if (lo > hi) std::swap(lo, hi);
  if (!(hi > lo)) hi = lo + 1.0;
  const double raw = (hi - lo) / std::max(1, target);
  // A span that overflows (|values| near 1e308) or vanishes below the spacing of doubles has no
  // round ticks; the two ends are labelled as they are.
  if (!std::isfinite(raw) || !(raw > std::fabs(lo) * 1e-12) || !(raw > std::numeric_limits<double>::min())) {
    t.values = {lo, hi};
    return t;
  }
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  t.decimals = std::clamp(-static_cast<int>(std::floor(std::log10(step) + 1e-9)), 0, 17);
  if (std::fabs(step / std::pow(10.0, -t.decimals) - std::round(step / std::pow(10.0, -t.decimals))) > 1e-6)
    ++t.decimals;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1.0) t.values.push_back(k * step);
  return t;
}
std::string tick_label(double v, int decimals) {
  char buf[32];
  // Fixed notation past 1e9 would be a label wider than the plot (1e308 has 309 digits).
  if (std::fabs(v) >= 1e9)
    std::snprintf(buf, sizeof buf, "%.3g", v);
  else
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s.find_first_not_of("-0.") == std::string::npos && s.front() == '-') s.erase(0, 1);  // no "-0"
  return s;
}
// Extends [lo, hi] outwards to the nearest ticks, so the data sit inside a round frame.
void round_range(double& lo, double& hi, int target) {
  if (!(hi > lo)) {
    const double pad = lo == 0.0 ? 1.0 : 0.1 * std::fabs(lo);
    // Near ±DBL_MAX one side cannot move out; the other always can.
    if (std::isfinite(lo - pad)) lo -= pad;
    if (std::isfinite(hi + pad)) hi += pad;
  }
  const Ticks t = nice_ticks(lo, hi, target);
  const double step = t.values.size() > 1 ? t.values[1] - t.values[0] : (hi - lo);
  if (!std::isfinite(step) || !(step > 0.0)) return;  // no round frame for an overflowing span
  const double rounded_lo = std::floor(lo / step + 1e-9) * step, rounded_hi = std::ceil(hi / step - 1e-9) * step;
  if (!std::isfinite(rounded_lo) || !std::isfinite(rounded_hi)) return;  // rounding out would pass DBL_MAX
  lo = rounded_lo;
  hi = rounded_hi;
}

void draw_axes(Canvas& cv, const Axes& a, const std::string& xlabel, const std::string& ylabel, bool x_labels,
               int yticks, bool grid) {
  cairo_t* cr = cv.cr();
  const Ticks xt = nice_ticks(a.x0, a.x1, 6), yt = nice_ticks(a.y0, a.y1, yticks);
  // Faint grid at the ticks, then the frame and outward ticks.
  cairo_set_line_width(cr, 1.0);
  cairo_set_source_rgba(cr, 0.91, 0.91, 0.91, grid ? 1.0 : 0.0);
  for (double v : xt.values) {
    const double X = std::round(a.px(v)) + 0.5;
    cairo_move_to(cr, X, a.y);
    cairo_line_to(cr, X, a.y + a.h);
  }
  for (double v : yt.values) {
    const double Y = std::round(a.py(v)) + 0.5;
    cairo_move_to(cr, a.x, Y);
    cairo_line_to(cr, a.x + a.w, Y);
  }
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, std::round(a.x) + 0.5, std::round(a.y) + 0.5, std::round(a.w), std::round(a.h));
  for (double v : xt.values) {
    const double X = std::round(a.px(v)) + 0.5;
    cairo_move_to(cr, X, a.y + a.h);
    cairo_line_to(cr, X, a.y + a.h + 4);
  }
  for (double v : yt.values) {
    const double Y = std::round(a.py(v)) + 0.5;
    cairo_move_to(cr, a.x, Y);
    cairo_line_to(cr, a.x - 4, Y);
  }
  cairo_stroke(cr);
  if (x_labels)
    for (double v : xt.values) cv.text(tick_label(v, xt.decimals), a.px(v), a.y + a.h + 17, kTickFont, Align::centre);
  double widest = 0.0;
  for (double v : yt.values) {
    const std::string s = tick_label(v, yt.decimals);
    widest = std::max(widest, cv.text_width(s, kTickFont));
    cv.text(s, a.x - 7, a.py(v) + 4, kTickFont, Align::right);
  }
  if (x_labels && !xlabel.empty()) cv.text(xlabel, a.x + 0.5 * a.w, a.y + a.h + 36, kLabelFont, Align::centre);
  if (!ylabel.empty()) cv.text(ylabel, a.x - widest - 16, a.y + 0.5 * a.h, kLabelFont, Align::centre, -90.0);
}

void draw_series(Canvas& cv, const Axes& a, const Series& s) {
  cairo_t* cr = cv.cr();
  cairo_save(cr);
  cairo_rectangle(cr, a.x, a.y, a.w, a.h);
  cairo_clip(cr);
  cairo_set_source_rgb(cr, s.colour.r, s.colour.g, s.colour.b);
  cairo_set_line_width(cr, 1.5);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  if (s.dashed) {
    const double dash[] = {6.0, 3.0};
    cairo_set_dash(cr, dash, 2, 0.0);
  }
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (i == 0)
      cairo_move_to(cr, a.px(s.x[i]), a.py(s.y[i]));
    else
      cairo_line_to(cr, a.px(s.x[i]), a.py(s.y[i]));
  }
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0.0);
  if (s.markers)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      cairo_arc(cr, a.px(s.x[i]), a.py(s.y[i]), 3.0, 0.0, 2 * 3.14159265358979323846);
      cairo_fill(cr);
    }
  cairo_restore(cr);
}

// Legend on a white box in the inner corner that hides the fewest data points (or outside, to
// the right, when `outside`).
void draw_legend(Canvas& cv, const Axes& a, const std::vector<const Series*>& entries, bool outside) {
  if (entries.empty()) return;
  cairo_t* cr = cv.cr();
  double widest = 0.0;
  for (const Series* s : entries) widest = std::max(widest, cv.text_width(s->label, kTickFont));
  const double row = 16.0, w = widest + 42.0, h = row * static_cast<double>(entries.size()) + 8.0;
  double x = a.x + a.w + 12.0, y = a.y;
  if (!outside) {
    long fewest = -1;
    const double corners[4][2] = {{a.x + a.w - w - 8.0, a.y + 8.0},
                                  {a.x + 8.0, a.y + 8.0},
                                  {a.x + a.w - w - 8.0, a.y + a.h - h - 8.0},
                                  {a.x + 8.0, a.y + a.h - h - 8.0}};
    for (const auto& c : corners) {
      long hidden = 0;
      for (const Series* s : entries)
        for (std::size_t i = 0; i < s->x.size(); ++i) {
          const double X = a.px(s->x[i]), Y = a.py(s->y[i]);
          hidden += X >= c[0] - 4 && X <= c[0] + w + 4 && Y >= c[1] - 4 && Y <= c[1] + h + 4;
        }
      if (fewest < 0 || hidden < fewest) {
        fewest = hidden;
        x = c[0];
        y = c[1];
      }
    }
  }
  cairo_set_source_rgba(cr, 1, 1, 1, 0.88);
  cairo_rectangle(cr, x, y, w, h);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.7, 0.7, 0.7);
  cairo_set_line_width(cr, 0.8);
  cairo_stroke(cr);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Series& s = *entries[i];
    const double ly = y + 4.0 + row * (static_cast<double>(i) + 0.5);
    cairo_set_source_rgb(cr, s.colour.r, s.colour.g, s.colour.b);
    cairo_set_line_width(cr, 1.8);
    if (s.dashed) {
      const double dash[] = {6.0, 3.0};
      cairo_set_dash(cr, dash, 2, 0.0);
    }
    cairo_move_to(cr, x + 6, ly);
    cairo_line_to(cr, x + 30, ly);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
    if (s.markers) {
      cairo_arc(cr, x + 18, ly, 3.0, 0.0, 2 * 3.14159265358979323846);
      cairo_fill(cr);
    }
    cv.text(s.label, x + 36, ly + 4, kTickFont, Align::left);
  }
}

void data_range(const std::vector<Series>& series, double& x0, double& x1, double& y0, double& y1) {
  x0 = y0 = std::numeric_limits<double>::infinity();
  x1 = y1 = -std::numeric_limits<double>::infinity();
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
}

void check_plot_options(const PlotOptions& o) {
  if (o.width_px < 300 || o.width_px > 6000)
    throw PlotError("--width must be in [300, 6000] px, got " + std::to_string(o.width_px));
  if (o.height_px != 0 && (o.height_px < 200 || o.height_px > 6000))
    throw PlotError("--height must be 0 (automatic) or in [200, 6000] px, got " + std::to_string(o.height_px));
  if (!(o.start_s >= 0.0) || !(o.end_s > o.start_s)) throw PlotError("the time window needs 0 <= --start < --end");
}

void line_plot(const std::filesystem::path& out, const PlotOptions& o, const std::string& title,
               const std::string& xlabel, const std::string& ylabel, std::vector<Series>& series, bool zero_based_y) {
  const int H = o.height_px > 0 ? o.height_px : 460;
  Canvas cv(out, o.width_px, H);
  Axes a;
  a.x = 84;
  a.y = 42;
  a.w = o.width_px - a.x - 24;
  a.h = H - a.y - 58;
  data_range(series, a.x0, a.x1, a.y0, a.y1);
  if (zero_based_y) a.y0 = std::min(a.y0, 0.0);
  // Headroom: the highest point does not sit on the frame (the span halved: it may overflow).
  if (const double top = a.y1 + 0.08 * (0.5 * a.y1 - 0.5 * a.y0); std::isfinite(top)) a.y1 = top;
  round_range(a.y0, a.y1, 5);
  round_range(a.x0, a.x1, 6);
  cv.text(o.title.empty() ? title : o.title, 0.5 * o.width_px, 24, kTitleFont, Align::centre, 0.0, true);
  draw_axes(cv, a, xlabel, ylabel, true, 5);
  std::vector<const Series*> entries;
  for (const auto& s : series) {
    draw_series(cv, a, s);
    entries.push_back(&s);
  }
  draw_legend(cv, a, entries);
  cv.finish();
}

}  // namespace animat::tools::detail
