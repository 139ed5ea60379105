// The strip's GL drawing: medium background, world grid, bodies, limbs and feet.
#include <algorithm>
#include <cmath>

#include "gl_context.hpp"

namespace animat::tools::detail {
namespace {
Vec2 to_px(const SnapshotView& v, double scale, Vec2 w) {
  return {v.origin_x_px + (w.x - v.x0_m) * scale, v.origin_y_px - (w.y - v.y0_m) * scale};
}
}  // namespace

void draw_body(const Painter& p, const BodyShape& b, const SnapshotView& v, double scale) {
  const double foot_r = std::max(kFootMinPx, kFootRadius_m * scale);
  for (const auto& l : b.limbs) {
    const Vec2 g = to_px(v, scale, l.girdle), f = to_px(v, scale, l.foot);
    const Vec2 d = f - g;
    const double len = norm(d);
    // The segment stops at the foot circle, so an open (swing) foot stays open.
    const double stop = l.has_foot ? foot_r : 0.0;
    if (len > stop) p.segment(g, g + ((len - stop) / len) * d, kLimbPx, kLimb);
  }
  std::vector<Vec2> left, right, left_out, right_out;
  for (std::size_t j = 0; j < b.mid.size(); ++j) {
    const Vec2 m = to_px(v, scale, b.mid[j]);
    // World left (+y normal) is up in the image: to_px flips y, so flip the normal the same way.
    const Vec2 n{b.normal[j].x, -b.normal[j].y};
    const double h = b.half[j] * scale;
    left.push_back(m + h * n);
    right.push_back(m - h * n);
    left_out.push_back(m + (h + kOutlinePx) * n);
    right_out.push_back(m - (h + kOutlinePx) * n);
  }
  // Outline: the same strip widened, drawn first; the head tip and the tail get a cap.
  p.strip(left_out, right_out, kBodyOutline);
  p.disc(to_px(v, scale, b.mid.front()), kOutlinePx, kBodyOutline);
  p.disc(to_px(v, scale, b.mid.back()), kOutlinePx, kBodyOutline);
  p.strip(left, right, kBodyFill);
  for (const auto& l : b.limbs) {
    if (!l.has_foot) continue;
    const Vec2 f = to_px(v, scale, l.foot);
    if (l.stance)
      p.disc(f, foot_r, kFoot);
    else
      p.ring(f, foot_r - 0.5 * kFootRingPx, kFootRingPx, kFoot);
  }
}

void draw_grid(const Painter& p, const SnapshotView& v, double scale, double spacing, double x_left, double x_right,
               double y_top, double y_bottom, Colour col) {
  const double wx_left = v.x0_m + (x_left - v.origin_x_px) / scale;
  const double wx_right = v.x0_m + (x_right - v.origin_x_px) / scale;
  // More lines than pixel columns would be a solid fill, and a long or endless loop at an
  // extreme scale: no grid then.
  if (!((wx_right - wx_left) / spacing <= x_right - x_left)) return;
  for (double k = std::ceil(wx_left / spacing); k * spacing <= wx_right; k += 1.0) {
    const double px = v.origin_x_px + (k * spacing - v.x0_m) * scale;
    p.dotted_vertical(px, y_top, y_bottom, col);
  }
}

void draw_sections_gl(const std::vector<Section>& sections, const StripPlan& plan, const RenderOptions& o,
                      const Painter& p) {
  const bool stack = o.layout == StripLayout::stack;
  p.clear({1.0, 1.0, 1.0});
  for (const Section& sec : sections) {
    const Palette& pal = palette_for(sec.header.medium);
    const double area_top = sec.top + kCaption;
    const double area_bottom = sec.top + sec.height - sec.margin_bottom;
    const double x_left = sec.margin_left, x_right = o.width_px - kMarginRight;
    const std::size_t n = sec.frames.size();
    if (stack) {
      p.rect(x_left, area_top, x_right - x_left, area_bottom - area_top, pal.background);
      draw_grid(p, plan.snapshots[sec.first_view], plan.scale_px_per_m, o.grid_spacing_m, x_left, x_right, area_top,
                area_bottom, pal.grid);
      p.scissor(x_left, area_top, x_right - x_left, area_bottom - area_top);
      for (std::size_t k = 0; k < n; ++k)
        draw_body(p, sec.shapes[k], plan.snapshots[sec.first_view + k], plan.scale_px_per_m);
      p.no_scissor();
    } else {
      for (std::size_t k = 0; k < n; ++k) {
        const SnapshotView& v = plan.snapshots[sec.first_view + k];
        p.rect(v.clip_x_px - 1, v.clip_y_px - 1, v.clip_w_px + 2, v.clip_h_px + 2, kCellFrame);
        p.rect(v.clip_x_px, v.clip_y_px, v.clip_w_px, v.clip_h_px, pal.background);
        p.scissor(v.clip_x_px, v.clip_y_px, v.clip_w_px, v.clip_h_px);
        draw_grid(p, v, plan.scale_px_per_m, o.grid_spacing_m, v.clip_x_px, v.clip_x_px + v.clip_w_px, v.clip_y_px,
                  v.clip_y_px + v.clip_h_px, pal.grid);
        draw_body(p, sec.shapes[k], v, plan.scale_px_per_m);
        p.no_scissor();
      }
    }
  }
  glFinish();
  if (const GLenum e = glGetError(); e != GL_NO_ERROR)
    throw RenderError("OpenGL error " + std::to_string(e) + " while drawing the strip");
}

}  // namespace animat::tools::detail
