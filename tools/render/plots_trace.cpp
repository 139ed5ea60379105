// The plots of one trace: MN activity of chosen segments, the segment-by-time heat map, and the
// joint angles. The trace is streamed through scenes/trace.hpp; only plotted columns are kept.
#include <algorithm>
#include <cmath>

#include "animat/scenes/trace.hpp"
#include "plot_parts.hpp"

namespace animat::tools {
namespace {
using namespace detail;
namespace cols = animat::scenes::trace_columns;
using scenes::TraceError;
using scenes::TraceReader;
using scenes::TraceTimeSpan;

std::string scene_name(const TraceReader& r) {
  return r.header().scene.empty() ? r.path().filename().string()
                                  : std::filesystem::path(r.header().scene).filename().string();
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
      throw PlotError("--segments: segment " + std::to_string(s) + " is not in the trace '" + r.path().string() +
                      "' (it has segments 0-" + std::to_string(nseg - 1) + ")");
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
  cv.text(o.title.empty() ? "Motoneuron activity (" + scene_name(r) + ")" : o.title, 0.5 * o.width_px, 24, kTitleFont,
          Align::centre, 0.0, true);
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
  const TraceTimeSpan span = scenes::scan_time_span(r.path());
  const double t0 = std::max(o.start_s, span.first_s), t1 = std::min(o.end_s, span.last_s);
  if (span.rows == 0 || !(t1 > t0))
    throw PlotError(r.path().string() + ": fewer than two samples in the chosen time window");
  const int H = o.height_px > 0 ? o.height_px : 560;
  Canvas cv(out, o.width_px, H);
  Axes a;
  a.x = 78;
  a.w = o.width_px - a.x - 110;
  const double top = 42, bottom = 56, gap = 16;
  const double panel_h = (H - top - bottom - gap) / 2.0;
  // One bin per pixel column at most: memory is segments x width, whatever the trace length.
  const double dt = (span.last_s - span.first_s) / static_cast<double>(std::max(1L, span.rows - 1));
  // Compared as a double: the ratio may exceed any integer type.
  const double rows_in_window = std::ceil((t1 - t0) / std::max(1e-12, dt)) + 1.0;
  const int bins = static_cast<int>(std::clamp(rows_in_window, 2.0, std::max(2.0, a.w)));
  std::vector<double> sum(2 * static_cast<std::size_t>(nseg) * static_cast<std::size_t>(bins), 0.0);
  std::vector<int> count(static_cast<std::size_t>(bins), 0);
  std::vector<std::size_t> lcol, rcol;
  for (int s = 0; s < nseg; ++s) {
    lcol.push_back(r.column(cols::mn_left(s)));
    rcol.push_back(r.column(cols::mn_right(s)));
  }
  auto at = [&](int side, int seg, int bin) -> double& {
    return sum[(static_cast<std::size_t>(side) * static_cast<std::size_t>(nseg) + static_cast<std::size_t>(seg)) *
                   static_cast<std::size_t>(bins) +
               static_cast<std::size_t>(bin)];
  };
  while (r.next()) {
    const double t = r.time();
    if (t < t0) continue;
    if (t > t1) break;
    const int b = static_cast<int>(std::clamp((t - t0) / (t1 - t0) * bins, 0.0, static_cast<double>(bins - 1)));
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
  cv.text(o.title.empty() ? "Motoneuron activity along the body (" + scene_name(r) + ")" : o.title, 0.5 * o.width_px,
          24, kTitleFont, Align::centre, 0.0, true);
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
        const Colour c = viridis((0.5 * v - 0.5 * vmin) / (0.5 * vmax - 0.5 * vmin));  // halves: no overflow
        row[b] = static_cast<std::uint32_t>(std::lround(c.r * 255)) << 16 |
                 static_cast<std::uint32_t>(std::lround(c.g * 255)) << 8 |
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
  for (double v : bt.values)
    cv.text(tick_label(v, bt.decimals), bar.x + bar.w + 5, bar.py(v) + 4, kTickFont, Align::left);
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
      throw PlotError("--joints: joint " + std::to_string(j) + " is not in the trace '" + r.path().string() +
                      "' (it has joints 0-" + std::to_string(njoint - 1) + ")");
    jc.push_back(r.column(cols::joint_angle(j)));
    Series s;
    s.label = "joint " + std::to_string(j);
    // Head to tail from dark to light, so the travelling wave reads as a colour sweep.
    s.colour =
        viridis(joints.size() == 1 ? 0.2 : 0.9 * static_cast<double>(i) / static_cast<double>(joints.size() - 1));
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
  cv.text(o.title.empty() ? "Joint angles (" + scene_name(r) + ")" : o.title, 0.5 * o.width_px, 24, kTitleFont,
          Align::centre, 0.0, true);
  draw_axes(cv, a, "time (s)", "joint angle (rad)", true, 6);
  std::vector<const Series*> entries;
  for (const auto& s : series) {
    draw_series(cv, a, s);
    entries.push_back(&s);
  }
  draw_legend(cv, a, entries, true);
  cv.finish();
}

// The paper's gait diagram: one row per limb, a bar while its foot is on the ground (stance).
void plot_gait(TraceReader& r, const std::filesystem::path& out, const PlotOptions& o) {
  static const char* kNames[] = {"fore-left", "fore-right", "hind-left", "hind-right"};
  std::vector<std::size_t> sc;
  while (r.find_column(cols::limb_stance(static_cast<int>(sc.size()))))
    sc.push_back(r.column(cols::limb_stance(static_cast<int>(sc.size()))));
  if (sc.empty())
    throw TraceError(r.path().string() + ": the trace has no limb stance columns (" + cols::limb_stance(0) +
                     ", ...); it was written by a body without limbs");
  const std::size_t n = sc.size();
  std::vector<double> t;
  std::vector<std::vector<bool>> stance(n);
  while (r.next()) {
    const double time = r.time();
    if (time < o.start_s) continue;
    if (time > o.end_s) break;
    t.push_back(time);
    for (std::size_t k = 0; k < n; ++k) stance[k].push_back(r.value(sc[k]) > 0.5);
  }
  if (t.size() < 2) throw PlotError(r.path().string() + ": fewer than two samples in the chosen time window");
  const int H = o.height_px > 0 ? o.height_px : static_cast<int>(100 + 34 * n);
  Canvas cv(out, o.width_px, H);
  Axes a;
  a.x = 96;
  a.y = 42;
  a.w = o.width_px - a.x - 30;
  a.h = H - a.y - 56;
  a.x0 = t.front();
  a.x1 = t.back();
  a.y0 = 0;
  a.y1 = static_cast<double>(n);
  cv.text(o.title.empty() ? "Gait diagram: stance phases (" + scene_name(r) + ")" : o.title, 0.5 * o.width_px, 24,
          kTitleFont, Align::centre, 0.0, true);
  cairo_t* cr = cv.cr();
  const double row_h = a.h / static_cast<double>(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double y = a.y + row_h * static_cast<double>(k) + 0.2 * row_h;
    cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
    for (std::size_t i = 0; i + 1 < t.size(); ++i) {
      if (!stance[k][i]) continue;
      std::size_t j = i;
      while (j + 1 < t.size() && stance[k][j + 1]) ++j;
      const double x0 = a.px(t[i]), x1 = a.px(j + 1 < t.size() ? t[j + 1] : t[j]);
      cairo_rectangle(cr, x0, y, std::max(1.0, x1 - x0), 0.6 * row_h);
      i = j;
    }
    cairo_fill(cr);
    cv.text(k < 4 ? kNames[k] : "limb " + std::to_string(k), a.x - 8, y + 0.3 * row_h + 4, kTickFont, Align::right);
  }
  a.y0 = 0;
  draw_axes(cv, a, "time (s)", "", true, 0, false);
  cv.finish();
}
}  // namespace

void plot_trace(const std::filesystem::path& trace, TracePlot kind, const std::filesystem::path& out,
                const PlotOptions& options) {
  check_plot_options(options);
  TraceReader reader(trace);
  switch (kind) {
    case TracePlot::activity:
      plot_activity(reader, out, options);
      break;
    case TracePlot::heatmap:
      plot_heatmap(reader, out, options);
      break;
    case TracePlot::joints:
      plot_joints(reader, out, options);
      break;
    case TracePlot::gait:
      plot_gait(reader, out, options);
      break;
  }
}

}  // namespace animat::tools
