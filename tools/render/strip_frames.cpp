// Which rows of a trace become snapshots: options checked, the time window, and the rows picked
// while streaming (only their time is parsed until one is wanted).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "strip.hpp"

namespace animat::tools::detail {

void check_options(const RenderOptions& o) {
  auto bad = [](const std::string& m) { throw RenderError(m); };
  if (o.width_px < 200 || o.width_px > RenderOptions::kMaxPixels)
    bad("--width must be in [200, " + std::to_string(RenderOptions::kMaxPixels) + "] px, got " +
        std::to_string(o.width_px));
  if (o.height_px != 0 && (o.height_px < 80 || o.height_px > RenderOptions::kMaxPixels))
    bad("--height must be 0 (automatic) or in [80, " + std::to_string(RenderOptions::kMaxPixels) + "] px, got " +
        std::to_string(o.height_px));
  if (!(o.every_s >= 0.0) || !std::isfinite(o.every_s)) bad("--every must be > 0 s");
  if (o.frames < 0 || o.frames > RenderOptions::kMaxFrames)
    bad("--frames must be in [1, " + std::to_string(RenderOptions::kMaxFrames) + "], got " + std::to_string(o.frames));
  if (!(o.start_s >= 0.0) || !std::isfinite(o.start_s)) bad("--start must be a time >= 0 s");
  if (!(o.end_s > o.start_s)) bad("--end must be later than --start");
  if (o.supersample < 1 || o.supersample > 4)
    bad("--supersample must be in [1, 4], got " + std::to_string(o.supersample));
  if (!(o.grid_spacing_m > 0.0) || !(o.scale_bar_m > 0.0)) bad("grid spacing and scale bar must be > 0 m");
}

Section load_section(const std::filesystem::path& path, const RenderOptions& o) {
  Section sec;
  sec.trace = path;
  // Opened first, so a trace without poses fails before the duration pass reads it all.
  scenes::TraceReader reader(path);
  sec.header = reader.header();
  const scenes::PoseColumns poses(reader);
  std::vector<double> targets;
  bool open_ended = false;
  if (o.every_s > 0.0) {
    sec.every_s = o.every_s;
    if (o.frames > 0) {
      for (int k = 0; k < o.frames; ++k) targets.push_back(o.start_s + k * o.every_s);
    } else {
      open_ended = true;
    }
  } else {
    // Spreading N snapshots evenly needs the duration: a cheap first pass over the time column.
    const scenes::TraceTimeSpan span = scenes::scan_time_span(reader.path());
    if (span.rows == 0) throw scenes::TraceError(path.string() + ": the trace has a header but no data rows");
    const double first = std::max(o.start_s, span.first_s);
    const double last = std::min(o.end_s, span.last_s);
    if (first > last)
      throw RenderError(path.string() + ": no samples in the chosen time window (the trace covers " +
                        std::to_string(span.first_s) + " to " + std::to_string(span.last_s) + " s)");
    if (o.frames > 0) {
      const int n = o.frames;
      for (int k = 0; k < n; ++k) targets.push_back(n == 1 ? first : first + (last - first) * k / (n - 1));
    } else {
      // Eight or more snapshots at the largest round interval (1, 2 or 5 times a power of ten, or 2.5).
      const double raw = (last - first) / 7.0;
      double step = raw > 0.0 ? std::pow(10.0, std::floor(std::log10(raw))) : 1.0;
      for (double m : {10.0, 5.0, 2.5, 2.0, 1.0})
        if (m * step <= raw * 1.001) {
          step *= m;
          break;
        }
      sec.every_s = raw > 0.0 ? step : 0.0;
      for (int k = 0; first + k * step <= last + 1e-9 * step && k < RenderOptions::kMaxFrames; ++k) {
        targets.push_back(first + k * step);
        if (raw <= 0.0) break;
      }
    }
  }

  double tolerance = 0.5 * sec.header.sample_interval_s;
  double previous_t = std::numeric_limits<double>::quiet_NaN();
  // The listed targets are walked by index (at most kMaxFrames of them). An open-ended --every
  // keeps the next snapshot's time instead, computed from the row's time directly: an index could
  // exceed any integer (t = 1e20 s, --every 1e-20 s), and stepping it would be a near-endless loop.
  // Each row gives at most one snapshot, so the frame cap below ends any run of too many.
  std::size_t next_target = 0;
  double next_time = o.start_s;
  auto target = [&] { return open_ended ? next_time : targets[next_target]; };
  auto more = [&] { return open_ended || next_target < targets.size(); };
  // Rows between snapshots are only split far enough to read their time.
  while (reader.next_time_only()) {
    const double t = reader.time();
    if (tolerance <= 0.0 && std::isfinite(previous_t)) tolerance = 0.5 * (t - previous_t);
    previous_t = t;
    const double tol = std::max(tolerance, 0.0);
    if (t > o.end_s + tol) break;
    if (!more()) break;  // every snapshot taken: the rest of the file is not needed
    if (t < target() - tol) continue;
    reader.parse_row();
    scenes::BodyFrame frame = poses.read(reader);
    if (!frame.finite()) {
      sec.diverged_at = t;
      break;  // a diverged run: nothing after this is meaningful
    }
    if (open_ended)
      next_time = o.start_s + (std::floor((t + tol - o.start_s) / o.every_s) + 1.0) * o.every_s;
    else
      while (more() && t >= target() - tol) ++next_target;
    if (static_cast<int>(sec.frames.size()) >= RenderOptions::kMaxFrames)
      throw RenderError(path.string() + ": more than " + std::to_string(RenderOptions::kMaxFrames) +
                        " snapshots; raise --every or set --frames");
    sec.frames.push_back(std::move(frame));
  }
  if (sec.frames.empty())
    throw RenderError(
        path.string() + ": no snapshot in the chosen time window (start " + std::to_string(o.start_s) + " s)" +
        (sec.diverged_at >= 0.0 ? "; the run diverged at t = " + std::to_string(sec.diverged_at) + " s" : ""));
  // Rigid links joined end to end span at most the sum of their lengths and widths. A snapshot
  // far wider than that is not a body but corrupt positions (1e300 m, say), which would only
  // give a picture of nothing at an absurd scale.
  double reach_m = 0.0;
  for (const auto& l : sec.header.links) reach_m += l.length_m + l.width_m;
  for (std::size_t k = 0; k < sec.frames.size(); ++k) {
    sec.shapes.push_back(make_shape(sec.header, sec.frames[k]));
    const BodyShape& b = sec.shapes.back();
    const double span = std::max(b.xmax - b.xmin, b.ymax - b.ymin);
    if (reach_m > 0.0 && !(span <= 2.0 * reach_m)) {
      char msg[256];
      std::snprintf(msg, sizeof msg,
                    ": at t = %g s the link positions span %g m, more than the body's links can reach (%g m)",
                    sec.frames[k].t_s, span, reach_m);
      throw RenderError(path.string() + msg + "; the trace's pose columns are not a body");
    }
  }
  return sec;
}

}  // namespace animat::tools::detail
