// Paper-style plots with cairo. An SVG keeps its text as glyph outlines (cairo's SVG surface), so
// an invisible text layer with the same strings is added: the labels stay searchable and selectable.
#include "animat/tools/plot.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "animat/scenes/trace_columns.hpp"
#include "animat/tools/render.hpp"
#include "animat/tools/study.hpp"
#include "animat/tools/trace_reader.hpp"
#include "detail.hpp"

namespace animat::tools {
namespace {
namespace cols = animat::scenes::trace_columns;

struct Colour {
  double r, g, b;
};
// Tableau-like categorical colours, distinct in print and for common colour blindness.
constexpr Colour kBlue{0.122, 0.467, 0.706}, kRed{0.839, 0.153, 0.157}, kOrange{1.0, 0.498, 0.055}, kGreen{0.173, 0.627, 0.173},
    kPurple{0.580, 0.404, 0.741}, kBrown{0.549, 0.337, 0.294}, kPink{0.890, 0.467, 0.761}, kGrey{0.498, 0.498, 0.498},
    kOlive{0.737, 0.741, 0.133}, kCyan{0.090, 0.745, 0.812};
const std::vector<Colour>& categorical() {
  static const std::vector<Colour> c{kBlue, kRed, kGreen, kOrange, kPurple, kBrown, kPink, kGrey, kOlive, kCyan};
  return c;
}
// Viridis, sampled at ten points: perceptually uniform and readable in grey.
Colour viridis(double v) {
  static const Colour k[] = {{0.267, 0.005, 0.329}, {0.283, 0.141, 0.458}, {0.254, 0.265, 0.530}, {0.207, 0.372, 0.553},
                             {0.164, 0.471, 0.558}, {0.128, 0.567, 0.551}, {0.135, 0.659, 0.518}, {0.267, 0.749, 0.441},
                             {0.478, 0.821, 0.318}, {0.741, 0.873, 0.150}, {0.993, 0.906, 0.144}};
  v = std::clamp(v, 0.0, 1.0) * 10.0;
  const int i = std::min(9, static_cast<int>(v));
  const double f = v - i;
  return {k[i].r + f * (k[i + 1].r - k[i].r), k[i].g + f * (k[i + 1].g - k[i].g), k[i].b + f * (k[i + 1].b - k[i].b)};
}

const char* const kFont = "DejaVu Sans";
enum class Align { left, centre, right };

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using CairoPtr = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

// A PNG or SVG drawing surface chosen by the output file's extension.
class Canvas {
 public:
  Canvas(const std::filesystem::path& out, int width, int height)
      : out_(out), width_(width), height_(height), surface_(nullptr, &cairo_surface_destroy), cr_(nullptr, &cairo_destroy) {
    std::string ext = out.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext != ".png" && ext != ".svg")
      throw PlotError("cannot write '" + out.string() + "': unknown image type '" + ext + "'; use .png or .svg");
    svg_ = ext == ".svg";
    atomic_ = std::make_unique<detail::AtomicOutput>(out);  // an unwritable path fails here, before any work
    if (svg_) {
      atomic_->close();
      surface_.reset(cairo_svg_surface_create(atomic_->temp_path().c_str(), width, height));
    } else {
      surface_.reset(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height));
    }
    if (cairo_surface_status(surface_.get()) != CAIRO_STATUS_SUCCESS) throw PlotError("cairo: cannot create a surface for '" + out.string() + "'");
    cr_.reset(cairo_create(surface_.get()));
    cairo_set_source_rgb(cr_.get(), 1, 1, 1);
    cairo_paint(cr_.get());
  }
  cairo_t* cr() { return cr_.get(); }
  int width() const { return width_; }
  int height() const { return height_; }

  void text(const std::string& s, double x, double y, double size, Align align, double angle_deg = 0.0, bool bold = false,
            Colour colour = {0.0, 0.0, 0.0}) {
    cairo_t* c = cr_.get();
    cairo_save(c);
    cairo_select_font_face(c, kFont, CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(c, size);
    cairo_text_extents_t e;
    cairo_text_extents(c, s.c_str(), &e);
    const double dx = align == Align::left ? 0.0 : align == Align::centre ? -0.5 * e.x_advance : -e.x_advance;
    cairo_translate(c, x, y);
    cairo_rotate(c, angle_deg * 3.14159265358979323846 / 180.0);
    cairo_move_to(c, dx, 0.0);
    cairo_set_source_rgb(c, colour.r, colour.g, colour.b);
    cairo_show_text(c, s.c_str());
    cairo_restore(c);
    texts_.push_back({s, x, y, size, align, angle_deg, bold});
  }
  double text_width(const std::string& s, double size) {
    cairo_select_font_face(cr_.get(), kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_.get(), size);
    cairo_text_extents_t e;
    cairo_text_extents(cr_.get(), s.c_str(), &e);
    return e.x_advance;
  }

  void finish() {
    if (cairo_status(cr_.get()) != CAIRO_STATUS_SUCCESS)
      throw PlotError(std::string("cairo: ") + cairo_status_to_string(cairo_status(cr_.get())) + " drawing '" + out_.string() + "'");
    cr_.reset();
    if (!svg_) {
      cairo_surface_flush(surface_.get());
      Image img;
      img.width = width_;
      img.height = height_;
      img.rgb.resize(3 * static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_));
      const unsigned char* data = cairo_image_surface_get_data(surface_.get());
      const int stride = cairo_image_surface_get_stride(surface_.get());
      std::size_t o = 0;
      for (int y = 0; y < height_; ++y) {
        const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
        for (int x = 0; x < width_; ++x) {
          img.rgb[o++] = static_cast<std::uint8_t>((row[x] >> 16) & 0xff);
          img.rgb[o++] = static_cast<std::uint8_t>((row[x] >> 8) & 0xff);
          img.rgb[o++] = static_cast<std::uint8_t>(row[x] & 0xff);
        }
      }
      surface_.reset();
      atomic_.reset();  // write_png makes its own temporary file
      write_png(out_, img);
      return;
    }
    cairo_surface_finish(surface_.get());
    const cairo_status_t status = cairo_surface_status(surface_.get());
    surface_.reset();
    if (status != CAIRO_STATUS_SUCCESS) throw PlotError("cannot write '" + out_.string() + "': " + cairo_status_to_string(status));
    std::string svg;
    {
      std::ifstream in(atomic_->temp_path(), std::ios::binary);
      std::stringstream s;
      s << in.rdbuf();
      svg = s.str();
    }
    const auto end = svg.rfind("</svg>");
    if (end == std::string::npos) throw PlotError("cannot write '" + out_.string() + "': cairo wrote an incomplete SVG");
    std::string layer = "<g id=\"text-layer\" fill-opacity=\"0\" stroke=\"none\" font-family=\"DejaVu Sans\">\n";
    char buf[160];
    for (const auto& t : texts_) {
      std::snprintf(buf, sizeof buf, "<text x=\"%.2f\" y=\"%.2f\" font-size=\"%.1f\" text-anchor=\"%s\"%s", t.x, t.y, t.size,
                    t.align == Align::left ? "start" : t.align == Align::centre ? "middle" : "end", t.bold ? " font-weight=\"bold\"" : "");
      layer += buf;
      if (t.angle != 0.0) {
        std::snprintf(buf, sizeof buf, " transform=\"rotate(%.1f %.2f %.2f)\"", t.angle, t.x, t.y);
        layer += buf;
      }
      layer += ">" + xml_escape(t.s) + "</text>\n";
    }
    layer += "</g>\n";
    svg.insert(end, layer);
    {
      std::ofstream o(atomic_->temp_path(), std::ios::binary | std::ios::trunc);
      o << svg;
      if (!o) throw PlotError("cannot write '" + out_.string() + "': write error");
    }
    atomic_->commit();
  }

 private:
  struct TextItem {
    std::string s;
    double x, y, size;
    Align align;
    double angle;
    bool bold;
  };
  std::filesystem::path out_;
  int width_, height_;
  bool svg_ = false;
  std::unique_ptr<detail::AtomicOutput> atomic_;
  SurfacePtr surface_;
  CairoPtr cr_;
  std::vector<TextItem> texts_;
};

// ---------------------------------------------------------------------------------------------
// Axes.

struct Ticks {
  std::vector<double> values;
  int decimals = 0;
};
Ticks nice_ticks(double lo, double hi, int target) {
  Ticks t;
  if (lo > hi) std::swap(lo, hi);
  if (!(hi > lo)) hi = lo + 1.0;
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  t.decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  if (std::fabs(step / std::pow(10.0, -t.decimals) - std::round(step / std::pow(10.0, -t.decimals))) > 1e-6) ++t.decimals;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1.0) t.values.push_back(k * step);
  return t;
}
std::string tick_label(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s.find_first_not_of("-0.") == std::string::npos && s.front() == '-') s.erase(0, 1);  // no "-0"
  return s;
}
// Extends [lo, hi] outwards to the nearest ticks, so the data sit inside a round frame.
void round_range(double& lo, double& hi, int target) {
  if (!(hi > lo)) {
    const double pad = lo == 0.0 ? 1.0 : 0.1 * std::fabs(lo);
    lo -= pad;
    hi += pad;
  }
  const Ticks t = nice_ticks(lo, hi, target);
  const double step = t.values.size() > 1 ? t.values[1] - t.values[0] : (hi - lo);
  lo = std::floor(lo / step + 1e-9) * step;
  hi = std::ceil(hi / step - 1e-9) * step;
}

struct Axes {
  double x = 0, y = 0, w = 0, h = 0;      // plotting area, px
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;  // data range
  double px(double v) const { return x + (v - x0) / (x1 - x0) * w; }
  double py(double v) const { return y + h - (v - y0) / (y1 - y0) * h; }
};

constexpr double kTickFont = 11.0, kLabelFont = 12.5, kTitleFont = 14.0;

void draw_axes(Canvas& cv, const Axes& a, const std::string& xlabel, const std::string& ylabel, bool x_labels = true, int yticks = 5,
               bool grid = true) {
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

struct Series {
  std::string label;
  Colour colour;
  bool dashed = false;
  bool markers = false;
  std::vector<double> x, y;
};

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
void draw_legend(Canvas& cv, const Axes& a, const std::vector<const Series*>& entries, bool outside = false) {
  if (entries.empty()) return;
  cairo_t* cr = cv.cr();
  double widest = 0.0;
  for (const Series* s : entries) widest = std::max(widest, cv.text_width(s->label, kTickFont));
  const double row = 16.0, w = widest + 42.0, h = row * static_cast<double>(entries.size()) + 8.0;
  double x = a.x + a.w + 12.0, y = a.y;
  if (!outside) {
    long fewest = -1;
    const double corners[4][2] = {{a.x + a.w - w - 8.0, a.y + 8.0}, {a.x + 8.0, a.y + 8.0}, {a.x + a.w - w - 8.0, a.y + a.h - h - 8.0},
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
  if (o.width_px < 300 || o.width_px > 6000) throw PlotError("--width must be in [300, 6000] px, got " + std::to_string(o.width_px));
  if (o.height_px != 0 && (o.height_px < 200 || o.height_px > 6000))
    throw PlotError("--height must be 0 (automatic) or in [200, 6000] px, got " + std::to_string(o.height_px));
  if (!(o.start_s >= 0.0) || !(o.end_s > o.start_s)) throw PlotError("the time window needs 0 <= --start < --end");
}

std::string scene_name(const TraceReader& r) {
  return r.header().scene.empty() ? r.path().filename().string() : std::filesystem::path(r.header().scene).filename().string();
}

int segment_count(const TraceReader& r) {
  int n = 0;
  while (r.find_column(cols::mn_left(n))) ++n;
  return n;
}

// ---------------------------------------------------------------------------------------------

void plot_activity(TraceReader& r, const std::filesystem::path& out, const PlotOptions& o) {
  const int nseg = segment_count(r);
  if (nseg == 0) throw TraceError(r.path().string() + ": the trace has no MN columns (" + cols::mn_left(0) + ", ...)");
  if (o.segments.empty()) throw PlotError("--segments needs at least one segment");
  std::vector<std::size_t> lc, rc;
  for (int s : o.segments) {
    if (s < 0 || s >= nseg)
      throw PlotError("--segments: segment " + std::to_string(s) + " is not in the trace '" + r.path().string() + "' (it has segments 0-" +
                      std::to_string(nseg - 1) + ")");
    lc.push_back(r.column(cols::mn_left(s)));
    rc.push_back(r.column(cols::mn_right(s)));
  }
  const std::size_t n = o.segments.size();
  const int H = o.height_px > 0 ? o.height_px : static_cast<int>(110 + 130 * n);
  Canvas cv(out, o.width_px, H);
  std::vector<Series> left(n), right(n);
  while (r.next()) {
    const double t = r.time();
    if (t < o.start_s) continue;
    if (t > o.end_s) break;
    for (std::size_t i = 0; i < n; ++i) {
      left[i].x.push_back(t);
      left[i].y.push_back(r.value(lc[i]));
      right[i].x.push_back(t);
      right[i].y.push_back(r.value(rc[i]));
    }
  }
  if (left[0].x.empty()) throw PlotError(r.path().string() + ": no samples in the chosen time window");
  const double top = 42, bottom = 56, gap = 14;
  const double panel_h = (H - top - bottom - gap * static_cast<double>(n - 1)) / static_cast<double>(n);
  cv.text(o.title.empty() ? "Motoneuron activity (" + scene_name(r) + ")" : o.title, 0.5 * o.width_px, 24, kTitleFont, Align::centre, 0.0, true);
  for (std::size_t i = 0; i < n; ++i) {
    left[i].label = "left MN";
    left[i].colour = kBlue;
    right[i].label = "right MN";
    right[i].colour = kRed;
    right[i].dashed = true;
    std::vector<Series> both{left[i], right[i]};
    Axes a;
    a.x = 78;
    a.w = o.width_px - a.x - 20;
    a.y = top + static_cast<double>(i) * (panel_h + gap);
    a.h = panel_h;
    data_range(both, a.x0, a.x1, a.y0, a.y1);
    a.y0 = std::min(a.y0, 0.0);
    round_range(a.y0, a.y1, 4);
    const bool last = i + 1 == n;
    draw_axes(cv, a, "time (s)", "MN output", last, 4);
    draw_series(cv, a, left[i]);
    draw_series(cv, a, right[i]);
    cv.text("segment " + std::to_string(o.segments[i]), a.x + 8, a.y + 16, kTickFont, Align::left, 0.0, true);
    if (i == 0) draw_legend(cv, a, {&left[i], &right[i]});
  }
  cv.finish();
}

void plot_heatmap(TraceReader& r, const std::filesystem::path& out, const PlotOptions& o) {
  const int nseg = segment_count(r);
  if (nseg == 0) throw TraceError(r.path().string() + ": the trace has no MN columns (" + cols::mn_left(0) + ", ...)");
  // The time axis needs the duration before binning: a cheap first pass over the time column.
  const TraceTimeSpan span = scan_time_span(r.path());
  const double t0 = std::max(o.start_s, span.first_s), t1 = std::min(o.end_s, span.last_s);
  if (span.rows == 0 || !(t1 > t0)) throw PlotError(r.path().string() + ": fewer than two samples in the chosen time window");
  const int H = o.height_px > 0 ? o.height_px : 560;
  Canvas cv(out, o.width_px, H);
  Axes a;
  a.x = 78;
  a.w = o.width_px - a.x - 110;
  const double top = 42, bottom = 56, gap = 16;
  const double panel_h = (H - top - bottom - gap) / 2.0;
  // One bin per pixel column at most: memory is segments x width, whatever the trace length.
  const double dt = (span.last_s - span.first_s) / static_cast<double>(std::max(1L, span.rows - 1));
  const long rows_in_window = static_cast<long>(std::ceil((t1 - t0) / std::max(1e-12, dt))) + 1;
  const int bins = static_cast<int>(std::clamp<long>(rows_in_window, 2, static_cast<long>(a.w)));
  std::vector<double> sum(2 * static_cast<std::size_t>(nseg) * static_cast<std::size_t>(bins), 0.0);
  std::vector<int> count(static_cast<std::size_t>(bins), 0);
  std::vector<std::size_t> lcol, rcol;
  for (int s = 0; s < nseg; ++s) {
    lcol.push_back(r.column(cols::mn_left(s)));
    rcol.push_back(r.column(cols::mn_right(s)));
  }
  auto at = [&](int side, int seg, int bin) -> double& {
    return sum[(static_cast<std::size_t>(side) * static_cast<std::size_t>(nseg) + static_cast<std::size_t>(seg)) * static_cast<std::size_t>(bins) +
               static_cast<std::size_t>(bin)];
  };
  while (r.next()) {
    const double t = r.time();
    if (t < t0) continue;
    if (t > t1) break;
    const int b = std::min(bins - 1, static_cast<int>((t - t0) / (t1 - t0) * bins));
    ++count[static_cast<std::size_t>(b)];
    for (int s = 0; s < nseg; ++s) {
      at(0, s, b) += r.value(lcol[static_cast<std::size_t>(s)]);
      at(1, s, b) += r.value(rcol[static_cast<std::size_t>(s)]);
    }
  }
  double vmax = 0.0;
  for (int side = 0; side < 2; ++side)
    for (int s = 0; s < nseg; ++s)
      for (int b = 0; b < bins; ++b) {
        const int c = count[static_cast<std::size_t>(b)];
        if (c > 0) vmax = std::max(vmax, at(side, s, b) / c);
      }
  double vmin = 0.0;
  round_range(vmin, vmax, 5);
  cv.text(o.title.empty() ? "Motoneuron activity along the body (" + scene_name(r) + ")" : o.title, 0.5 * o.width_px, 24, kTitleFont,
          Align::centre, 0.0, true);
  const char* names[] = {"left MN", "right MN"};
  for (int side = 0; side < 2; ++side) {
    a.y = top + side * (panel_h + gap);
    a.h = panel_h;
    a.x0 = t0;
    a.x1 = t1;
    // Segment 0 (head) at the top, as the body is read from head to tail.
    a.y0 = nseg - 0.5;
    a.y1 = -0.5;
    SurfacePtr img(cairo_image_surface_create(CAIRO_FORMAT_RGB24, bins, nseg), &cairo_surface_destroy);
    cairo_surface_flush(img.get());
    unsigned char* data = cairo_image_surface_get_data(img.get());
    const int stride = cairo_image_surface_get_stride(img.get());
    for (int s = 0; s < nseg; ++s) {
      auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(s) * stride);
      int last = -1;
      for (int b = 0; b < bins; ++b) {
        // A bin with no sample (trace coarser than the pixels) repeats the previous one.
        const int src = count[static_cast<std::size_t>(b)] > 0 ? b : last;
        if (count[static_cast<std::size_t>(b)] > 0) last = b;
        const double v = src >= 0 ? at(side, s, src) / count[static_cast<std::size_t>(src)] : 0.0;
        const Colour c = viridis((v - vmin) / (vmax - vmin));
        row[b] = static_cast<std::uint32_t>(std::lround(c.r * 255)) << 16 | static_cast<std::uint32_t>(std::lround(c.g * 255)) << 8 |
                 static_cast<std::uint32_t>(std::lround(c.b * 255));
      }
    }
    cairo_surface_mark_dirty(img.get());
    cairo_t* cr = cv.cr();
    cairo_save(cr);
    cairo_rectangle(cr, a.x, a.y, a.w, a.h);
    cairo_clip(cr);
    cairo_translate(cr, a.x, a.y);
    cairo_scale(cr, a.w / bins, a.h / nseg);
    cairo_set_source_surface(cr, img.get(), 0, 0);
    cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
    cairo_paint(cr);
    cairo_restore(cr);
    draw_axes(cv, a, "time (s)", "segment", side == 1, 5, false);
    cv.text(names[side], a.x + 8, a.y + 16, kTickFont, Align::left, 0.0, true, {1.0, 1.0, 1.0});
  }
  // Colour bar.
  Axes bar;
  bar.x = a.x + a.w + 22;
  bar.w = 16;
  bar.y = top;
  bar.h = 2 * panel_h + gap;
  bar.x0 = 0;
  bar.x1 = 1;
  bar.y0 = vmin;
  bar.y1 = vmax;
  cairo_t* cr = cv.cr();
  for (int i = 0; i < static_cast<int>(bar.h); ++i) {
    const Colour c = viridis(1.0 - i / bar.h);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_rectangle(cr, bar.x, bar.y + i, bar.w, 1.0);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, std::round(bar.x) + 0.5, std::round(bar.y) + 0.5, bar.w, std::round(bar.h));
  cairo_stroke(cr);
  const Ticks bt = nice_ticks(vmin, vmax, 5);
  for (double v : bt.values) cv.text(tick_label(v, bt.decimals), bar.x + bar.w + 5, bar.py(v) + 4, kTickFont, Align::left);
  cv.text("MN output", bar.x + bar.w + 46, bar.y + 0.5 * bar.h, kLabelFont, Align::centre, 90.0);
  cv.finish();
}

void plot_joints(TraceReader& r, const std::filesystem::path& out, const PlotOptions& o) {
  std::vector<int> joints = o.joints;
  int njoint = 0;
  while (r.find_column(cols::joint_angle(njoint))) ++njoint;
  if (njoint == 0)
    throw TraceError(r.path().string() + ": the trace has no joint angle columns (" + cols::joint_angle(0) +
                     ", ...); it was written by a scene without a body (neural-only?)");
  if (joints.empty())
    for (int j = 0; j < njoint; ++j) joints.push_back(j);
  std::vector<std::size_t> jc;
  std::vector<Series> series;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const int j = joints[i];
    if (j < 0 || j >= njoint)
      throw PlotError("--joints: joint " + std::to_string(j) + " is not in the trace '" + r.path().string() + "' (it has joints 0-" +
                      std::to_string(njoint - 1) + ")");
    jc.push_back(r.column(cols::joint_angle(j)));
    Series s;
    s.label = "joint " + std::to_string(j);
    // Head to tail from dark to light, so the travelling wave reads as a colour sweep.
    s.colour = viridis(joints.size() == 1 ? 0.2 : 0.9 * static_cast<double>(i) / static_cast<double>(joints.size() - 1));
    series.push_back(std::move(s));
  }
  const int H = o.height_px > 0 ? o.height_px : 420;
  Canvas cv(out, o.width_px, H);
  while (r.next()) {
    const double t = r.time();
    if (t < o.start_s) continue;
    if (t > o.end_s) break;
    for (std::size_t i = 0; i < jc.size(); ++i) {
      series[i].x.push_back(t);
      series[i].y.push_back(r.value(jc[i]));
    }
  }
  if (series[0].x.empty()) throw PlotError(r.path().string() + ": no samples in the chosen time window");
  Axes a;
  a.x = 78;
  a.y = 42;
  a.w = o.width_px - a.x - 110;
  a.h = H - a.y - 56;
  data_range(series, a.x0, a.x1, a.y0, a.y1);
  const double m = std::max(std::fabs(a.y0), std::fabs(a.y1));
  a.y0 = -m;  // symmetric: left and right bending read alike
  a.y1 = m;
  round_range(a.y0, a.y1, 6);
  cv.text(o.title.empty() ? "Joint angles (" + scene_name(r) + ")" : o.title, 0.5 * o.width_px, 24, kTitleFont, Align::centre, 0.0, true);
  draw_axes(cv, a, "time (s)", "joint angle (rad)", true, 6);
  std::vector<const Series*> entries;
  for (const auto& s : series) {
    draw_series(cv, a, s);
    entries.push_back(&s);
  }
  draw_legend(cv, a, entries, true);
  cv.finish();
}

void line_plot(const std::filesystem::path& out, const PlotOptions& o, const std::string& title, const std::string& xlabel,
               const std::string& ylabel, std::vector<Series>& series, bool zero_based_y) {
  const int H = o.height_px > 0 ? o.height_px : 460;
  Canvas cv(out, o.width_px, H);
  Axes a;
  a.x = 84;
  a.y = 42;
  a.w = o.width_px - a.x - 24;
  a.h = H - a.y - 58;
  data_range(series, a.x0, a.x1, a.y0, a.y1);
  if (zero_based_y) a.y0 = std::min(a.y0, 0.0);
  a.y1 += 0.04 * (a.y1 - a.y0);  // headroom: the highest point does not sit on the frame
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

std::string read_text(const std::filesystem::path& p, const char* what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec)) throw PlotError(std::string(what) + " '" + p.string() + "' does not exist");
  std::ifstream in(p, std::ios::binary);
  if (!in) throw PlotError(std::string("cannot open ") + what + " '" + p.string() + "'");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool parse_number(const std::string& text, double& v) {
  char* end = nullptr;
  v = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size() && std::isfinite(v);
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

}  // namespace

void plot_trace(const std::filesystem::path& trace, TracePlot kind, const std::filesystem::path& out, const PlotOptions& options) {
  check_plot_options(options);
  TraceReader reader(trace);
  switch (kind) {
    case TracePlot::activity: plot_activity(reader, out, options); break;
    case TracePlot::heatmap: plot_heatmap(reader, out, options); break;
    case TracePlot::joints: plot_joints(reader, out, options); break;
  }
}

void plot_speed_vs_frequency(const std::filesystem::path& sweep_csv, const std::vector<double>& waves_bl,
                             const std::filesystem::path& out, const PlotOptions& options) {
  check_plot_options(options);
  if (waves_bl.empty()) throw PlotError("speed against frequency: give at least one wave length");
  std::vector<Series> series;
  for (double w : waves_bl) {
    std::vector<WavePoint> pts;
    try {
      pts = speed_along_wave(sweep_csv, w);
    } catch (const StudyError& e) {
      throw PlotError(e.what());
    }
    if (pts.size() < 1) continue;
    Series s;
    std::ostringstream label;
    label << "wave " << w << " body lengths";
    s.label = label.str();
    s.markers = true;
    for (const WavePoint& p : pts) {
      s.x.push_back(p.frequency_hz);
      s.y.push_back(p.speed_m_s);
    }
    series.push_back(std::move(s));
  }
  if (series.empty()) throw PlotError(sweep_csv.string() + ": no drive level reaches any of the wave lengths asked for");
  for (std::size_t i = 0; i < series.size(); ++i) series[i].colour = categorical()[i % categorical().size()];
  line_plot(out, options, "Speed against frequency at constant wave length (" + sweep_csv.parent_path().filename().string() + ")",
            "frequency (Hz)", "speed (m/s)", series, true);
}

void plot_speed_vs_drive(const std::filesystem::path& table, const std::filesystem::path& out, const PlotOptions& options) {
  check_plot_options(options);
  const std::string text = read_text(table, "speed/drive table");
  std::map<std::string, Series> by_series;
  std::vector<std::string> order;
  auto add = [&](const std::string& name, double d, double v) {
    if (!by_series.count(name)) {
      order.push_back(name);
      by_series[name].label = name;
    }
    by_series[name].x.push_back(d);
    by_series[name].y.push_back(v);
  };
  std::string ext = table.extension().string();
  if (ext == ".json") {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      throw PlotError(table.string() + ": malformed JSON: " + e.what());
    }
    if (!j.is_array()) throw PlotError(table.string() + ": expected a JSON array of {\"drive\": d, \"speed_m_s\": v} objects");
    for (std::size_t i = 0; i < j.size(); ++i) {
      const auto& e = j[i];
      const std::string where = table.string() + ": entry " + std::to_string(i);
      if (!e.is_object()) throw PlotError(where + ": expected an object");
      for (const char* key : {"drive", "speed_m_s"})
        if (!e.contains(key) || !e[key].is_number()) throw PlotError(where + ": missing or non-numeric key '" + key + "'");
      std::string name = "speed";
      if (e.contains("series")) {
        if (!e["series"].is_string()) throw PlotError(where + ": key 'series' must be a string");
        name = e["series"].get<std::string>();
      }
      add(name, e["drive"].get<double>(), e["speed_m_s"].get<double>());
    }
  } else {
    std::stringstream in(text);
    std::string line;
    int line_no = 0;
    int drive_col = -1, speed_col = -1, series_col = -1;
    std::size_t ncols = 0;
    while (std::getline(in, line)) {
      ++line_no;
      line = trim(line);
      if (line.empty() || line[0] == '#') continue;
      std::vector<std::string> f;
      std::stringstream ls(line);
      std::string x;
      while (std::getline(ls, x, ',')) f.push_back(trim(x));
      if (!line.empty() && line.back() == ',') f.emplace_back();
      if (drive_col < 0) {
        for (std::size_t i = 0; i < f.size(); ++i) {
          if (f[i] == "drive") drive_col = static_cast<int>(i);
          if (f[i] == "speed_m_s") speed_col = static_cast<int>(i);
          if (f[i] == "series") series_col = static_cast<int>(i);
        }
        if (drive_col < 0 || speed_col < 0)
          throw PlotError(table.string() + ":" + std::to_string(line_no) + ": the header must name the columns 'drive' and 'speed_m_s' (and optionally 'series'), found '" + line + "'");
        ncols = f.size();
        continue;
      }
      const std::string where = table.string() + ":" + std::to_string(line_no);
      if (f.size() != ncols) throw PlotError(where + ": expected " + std::to_string(ncols) + " columns, found " + std::to_string(f.size()));
      double d, v;
      if (!parse_number(f[static_cast<std::size_t>(drive_col)], d)) throw PlotError(where + ": column 'drive': malformed number '" + f[static_cast<std::size_t>(drive_col)] + "'");
      if (!parse_number(f[static_cast<std::size_t>(speed_col)], v))
        throw PlotError(where + ": column 'speed_m_s': malformed number '" + f[static_cast<std::size_t>(speed_col)] + "'");
      add(series_col >= 0 ? f[static_cast<std::size_t>(series_col)] : "speed", d, v);
    }
    if (drive_col < 0) throw PlotError(table.string() + ": empty table (expected a header 'drive,speed_m_s')");
  }
  if (order.empty()) throw PlotError(table.string() + ": no (drive, speed) pairs");
  std::vector<Series> series;
  for (std::size_t i = 0; i < order.size(); ++i) {
    Series s = by_series[order[i]];
    // Sorted by drive, so the connecting line reads as a curve.
    std::vector<std::size_t> idx(s.x.size());
    for (std::size_t k = 0; k < idx.size(); ++k) idx[k] = k;
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return s.x[a] < s.x[b]; });
    Series sorted = s;
    for (std::size_t k = 0; k < idx.size(); ++k) {
      sorted.x[k] = s.x[idx[k]];
      sorted.y[k] = s.y[idx[k]];
    }
    sorted.colour = categorical()[i % categorical().size()];
    sorted.markers = true;
    series.push_back(std::move(sorted));
  }
  line_plot(out, options, "Speed against drive (" + table.filename().string() + ")", "drive (tonic excitation)", "speed (m/s)", series, true);
}

void plot_fitness(const std::filesystem::path& log, const std::filesystem::path& out, const PlotOptions& options) {
  check_plot_options(options);
  const std::string text = read_text(log, "evolution log");
  Series best, mean;
  best.label = "best fitness";
  best.colour = kBlue;
  mean.label = "mean fitness";
  mean.colour = kOrange;
  mean.dashed = true;
  std::stringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const std::string where = log.string() + ":" + std::to_string(line_no);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::parse_error& e) {
      throw PlotError(where + ": malformed JSON: " + e.what());
    }
    if (!j.is_object()) throw PlotError(where + ": expected one JSON object per line");
    for (const char* key : {"generation", "best_fitness", "mean_fitness"})
      if (!j.contains(key) || !j[key].is_number())
        throw PlotError(where + ": missing or non-numeric key '" + key + "' (each line needs generation, best_fitness, mean_fitness)");
    const double g = j["generation"].get<double>();
    best.x.push_back(g);
    best.y.push_back(j["best_fitness"].get<double>());
    mean.x.push_back(g);
    mean.y.push_back(j["mean_fitness"].get<double>());
  }
  if (best.x.empty()) throw PlotError(log.string() + ": no generations in the log");
  best.markers = best.x.size() <= 60;
  std::vector<Series> series{best, mean};
  line_plot(out, options, "Fitness during evolution (" + log.filename().string() + ")", "generation", "fitness", series, true);
}

}  // namespace animat::tools
