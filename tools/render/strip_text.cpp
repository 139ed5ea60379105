// The strip's text with cairo, over the downsized GL image: captions, time labels, the key to
// the feet and the scale bar.
#include <cmath>
#include <cstdio>

#include "strip.hpp"

namespace animat::tools::detail {

void text(cairo_t* cr, const std::string& s, double x, double y, double size, Align align, Colour c) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  const double dx = align == Align::left ? 0.0 : align == Align::centre ? -0.5 * e.x_advance : -e.x_advance;
  cairo_set_source_rgb(cr, c.r, c.g, c.b);
  cairo_move_to(cr, x + dx, y);
  cairo_show_text(cr, s.c_str());
}

std::string format_seconds(double t) {
  char buf[32];
  // Enough digits for the sampling (5 ms), without trailing noise.
  std::snprintf(buf, sizeof buf, "%.2f s", t);
  if (std::fabs(t * 100.0 - std::round(t * 100.0)) > 1e-6) std::snprintf(buf, sizeof buf, "%.3f s", t);
  return buf;
}

std::string format_length(double m) {
  char buf[32];
  if (m < 1.0)
    std::snprintf(buf, sizeof buf, "%g mm", std::round(m * 1e4) / 10.0);
  else
    std::snprintf(buf, sizeof buf, "%g m", m);
  return buf;
}

void draw_scale_bar(cairo_t* cr, double x_right, double y, double scale, double bar_m) {
  const double len = bar_m * scale;
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 2.0);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  cairo_move_to(cr, x_right - len, y);
  cairo_line_to(cr, x_right, y);
  cairo_move_to(cr, x_right - len, y - 4);
  cairo_line_to(cr, x_right - len, y + 4);
  cairo_move_to(cr, x_right, y - 4);
  cairo_line_to(cr, x_right, y + 4);
  cairo_stroke(cr);
  text(cr, format_length(bar_m), x_right - len - 8, y + 4, 12, Align::right);
}

std::string section_title(const Section& sec) {
  std::string name = sec.header.scene.empty() ? sec.trace.filename().string()
                                              : std::filesystem::path(sec.header.scene).filename().string();
  std::string what = sec.header.medium == "water" ? "swimming" : sec.header.medium == "ground" ? "walking" : "body";
  return what + " (" + name + ")";
}

void draw_sections_text(cairo_t* cr, const std::vector<Section>& sections, const StripPlan& plan,
                        const RenderOptions& o) {
  const bool stack = o.layout == StripLayout::stack;
  for (const Section& sec : sections) {
    const std::size_t n = sec.frames.size();
    double dt = sec.every_s;
    if (dt <= 0.0 && n > 1) dt = (sec.frames.back().t_s - sec.frames.front().t_s) / static_cast<double>(n - 1);
    // The caption's parts in order of importance; those that do not fit the width are dropped.
    std::vector<std::string> parts{section_title(sec)};
    if (sec.diverged_at >= 0.0) parts.push_back("(diverged at " + format_seconds(sec.diverged_at) + ")");
    if (n > 1) parts.push_back("\u0394t = " + format_seconds(dt) + " between snapshots");
    parts.push_back("dotted lines every " + format_length(o.grid_spacing_m));
    std::string caption;
    cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 13);
    for (const auto& part : parts) {
      const std::string longer = caption.empty() ? part : caption + "   " + part;
      cairo_text_extents_t e;
      cairo_text_extents(cr, longer.c_str(), &e);
      if (!caption.empty() && sec.margin_left + e.x_advance > o.width_px - kMarginRight) break;
      caption = longer;
    }
    text(cr, caption, sec.margin_left, sec.top + 18, 13, Align::left);
    if (!sec.header.limbs.empty()) {
      // Key to the feet, bottom left, drawn as the feet are.
      const double y = sec.top + sec.height - 14, x = sec.margin_left + 6;
      const Colour f = kFoot;
      cairo_set_source_rgb(cr, f.r, f.g, f.b);
      cairo_new_path(cr);  // show_text leaves a current point; the arc must not join it
      cairo_arc(cr, x, y, 4.0, 0.0, 2 * kPi);
      cairo_fill(cr);
      text(cr, "stance foot", x + 9, y + 4, 12, Align::left);
      cairo_set_source_rgb(cr, f.r, f.g, f.b);
      cairo_set_line_width(cr, 1.4);
      cairo_new_path(cr);
      cairo_arc(cr, x + 104, y, 3.3, 0.0, 2 * kPi);
      cairo_stroke(cr);
      text(cr, "swing foot", x + 113, y + 4, 12, Align::left);
    }
    for (std::size_t k = 0; k < n; ++k) {
      const SnapshotView& v = plan.snapshots[sec.first_view + k];
      if (stack)
        text(cr, format_seconds(v.t_s), sec.margin_left - 8, v.origin_y_px + 4, 12, Align::right);
      else
        text(cr, format_seconds(v.t_s), v.clip_x_px + 0.5 * v.clip_w_px, v.clip_y_px + v.clip_h_px + 15, 12,
             Align::centre);
    }
    draw_scale_bar(cr, o.width_px - kMarginRight, sec.top + sec.height - 14, plan.scale_px_per_m, o.scale_bar_m);
  }
}

}  // namespace animat::tools::detail
