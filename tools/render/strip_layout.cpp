// The figure's layout: one scale for every section, and where each snapshot lands.
#include <algorithm>
#include <cmath>
#include <limits>

#include "strip.hpp"

namespace animat::tools::detail {
namespace {

struct Extents {
  double union_xmin, union_xmax;  // stack: all snapshots share the world x axis
  double max_w, max_h;            // largest single body
};
Extents extents(const Section& s) {
  Extents e{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), 0.0, 0.0};
  for (const auto& b : s.shapes) {
    e.union_xmin = std::min(e.union_xmin, b.xmin);
    e.union_xmax = std::max(e.union_xmax, b.xmax);
    e.max_w = std::max(e.max_w, b.xmax - b.xmin);
    e.max_h = std::max(e.max_h, b.ymax - b.ymin);
  }
  return e;
}

}  // namespace

StripPlan plan_sections(std::vector<Section>& sections, const RenderOptions& o) {
  const bool stack = o.layout == StripLayout::stack;
  const int W = o.width_px;
  const int nsec = static_cast<int>(sections.size());
  const int bottom = stack ? kBottomStack : kBottomRow;
  const int left = stack ? kMarginLeftStack : kMarginLeftRow;
  const double avail_w = W - left - kMarginRight;
  // One scale for the whole figure, so one scale bar serves every section.
  double scale = std::numeric_limits<double>::infinity();
  std::vector<Extents> ext;
  for (int s = 0; s < nsec; ++s) {
    const Section& sec = sections[s];
    const Extents e = extents(sec);
    ext.push_back(e);
    const double n = static_cast<double>(sec.frames.size());
    double sx, sy;
    if (stack) {
      sx = avail_w / (e.union_xmax - e.union_xmin + 2 * kPadX_m);
    } else {
      sx = (avail_w - (n - 1) * kCellGap) / (n * (e.max_w + 2 * kPadX_m));
    }
    // An automatic height is bounded like a given one: a tall, narrow body (swimming along y)
    // at the width's scale would otherwise ask for an image of any height.
    const int height_px = o.height_px > 0 ? o.height_px : RenderOptions::kMaxPixels;
    const double hs = static_cast<double>(height_px) / nsec - kCaption - bottom;
    if (hs < 10)
      throw RenderError("--height " + std::to_string(height_px) + " px leaves no room for " + std::to_string(nsec) +
                        " strips");
    sy = stack ? hs / (n * (e.max_h + 2 * kPadY_m)) : hs / (e.max_h + 2 * kPadY_m);
    scale = std::min({scale, sx, sy});
  }
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    std::string traces;
    for (const auto& sec : sections) traces += (traces.empty() ? "" : ", ") + sec.trace.string();
    throw RenderError(traces +
                      ": the bodies have no extent that fits a picture (link sizes or positions out of any scale)");
  }

  StripPlan plan;
  plan.width_px = W;
  plan.scale_px_per_m = scale;
  int top = 0;
  for (int s = 0; s < nsec; ++s) {
    Section& sec = sections[s];
    const Extents& e = ext[s];
    const std::size_t n = sec.frames.size();
    int h;
    if (o.height_px > 0) {
      h = o.height_px / nsec + (s == nsec - 1 ? o.height_px % nsec : 0);
    } else {
      const double body_h =
          stack ? static_cast<double>(n) * (e.max_h + 2 * kPadY_m) * scale : (e.max_h + 2 * kPadY_m) * scale;
      h = kCaption + bottom + static_cast<int>(std::ceil(body_h));
    }
    sec.top = top;
    sec.height = h;
    sec.margin_left = left;
    sec.margin_bottom = bottom;
    sec.first_view = plan.snapshots.size();
    const double area_top = top + kCaption;
    const double area_h = h - kCaption - bottom;
    if (stack) {
      const double content_w = (e.union_xmax - e.union_xmin + 2 * kPadX_m) * scale;
      const double offset = left + 0.5 * (avail_w - content_w);
      const double pitch = area_h / static_cast<double>(n);
      for (std::size_t k = 0; k < n; ++k) {
        SnapshotView v;
        v.t_s = sec.frames[k].t_s;
        v.x0_m = e.union_xmin;
        v.origin_x_px = offset + kPadX_m * scale;
        // Each body is centred in its band: the strip shows progress along x, not lateral drift.
        v.y0_m = 0.5 * (sec.shapes[k].ymin + sec.shapes[k].ymax);
        v.origin_y_px = area_top + (static_cast<double>(k) + 0.5) * pitch;
        v.clip_x_px = left;
        v.clip_y_px = area_top + static_cast<double>(k) * pitch;
        v.clip_w_px = avail_w;
        v.clip_h_px = pitch;
        plan.snapshots.push_back(v);
      }
    } else {
      const double cell_w = (avail_w - static_cast<double>(n - 1) * kCellGap) / static_cast<double>(n);
      for (std::size_t k = 0; k < n; ++k) {
        SnapshotView v;
        v.t_s = sec.frames[k].t_s;
        v.clip_x_px = left + static_cast<double>(k) * (cell_w + kCellGap);
        v.clip_y_px = area_top;
        v.clip_w_px = cell_w;
        v.clip_h_px = area_h;
        v.x0_m = 0.5 * (sec.shapes[k].xmin + sec.shapes[k].xmax);
        v.y0_m = 0.5 * (sec.shapes[k].ymin + sec.shapes[k].ymax);
        v.origin_x_px = v.clip_x_px + 0.5 * cell_w;
        v.origin_y_px = area_top + 0.5 * area_h;
        plan.snapshots.push_back(v);
      }
    }
    top += h;
  }
  plan.height_px = top;
  return plan;
}

}  // namespace animat::tools::detail

namespace animat::tools {

StripPlan::Point StripPlan::to_pixel(std::size_t snapshot, double x_m, double y_m) const {
  const SnapshotView& v = snapshots.at(snapshot);
  return {v.origin_x_px + (x_m - v.x0_m) * scale_px_per_m, v.origin_y_px - (y_m - v.y0_m) * scale_px_per_m};
}

}  // namespace animat::tools
