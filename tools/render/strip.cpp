// Off-screen strips: OSMesa (software GL) draws the bodies, the grid and the feet into a
// supersampled buffer; a box filter downsizes it into a cairo surface, where the text goes.
#include "strip.hpp"

#include <algorithm>

#include "animat/scenes/output.hpp"
#include "gl_context.hpp"
#include "png_output.hpp"

namespace animat::tools {
using namespace detail;

RenderedStrip render_strip_image(const std::vector<std::filesystem::path>& traces, const RenderOptions& given) {
  check_options(given);
  if (traces.empty()) throw RenderError("no trace given");
  std::vector<Section> sections;
  for (const auto& t : traces) sections.push_back(load_section(t, given));
  RenderOptions options = given;
  StripPlan plan = plan_sections(sections, options);
  // A slow walker fills the width with a short stretch of world, so the automatic height of
  // many snapshots can grow without bound: past twice the width, shrink the scale instead.
  const int tallest = std::min(2 * options.width_px, RenderOptions::kMaxPixels);
  if (options.height_px == 0 && plan.height_px > tallest) {
    options.height_px = tallest;
    plan = plan_sections(sections, options);
  }

  std::lock_guard<std::mutex> lock(render_mutex());
  // Very tall figures get less supersampling, so the GL buffer stays within ~100 MB.
  int ss = options.supersample;
  while (ss > 1 && static_cast<double>(plan.width_px) * plan.height_px * ss * ss > kMaxSupersampledPixels) --ss;
  GlContext gl(plan.width_px * ss, plan.height_px * ss);
  const Painter painter(ss, gl.height());
  draw_sections_gl(sections, plan, options, painter);
  SurfacePtr surface = downsample_to_surface(gl, ss, plan.width_px, plan.height_px);
  {
    CairoPtr cr(cairo_create(surface.get()), &cairo_destroy);
    draw_sections_text(cr.get(), sections, plan, options);
    if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS)
      throw RenderError(std::string("cairo: ") + cairo_status_to_string(cairo_status(cr.get())));
  }
  return {surface_to_image(surface.get()), std::move(plan)};
}

void render_strip(const std::filesystem::path& trace, const std::filesystem::path& png, const RenderOptions& options) {
  render_figure({trace}, png, options);
}

void render_figure(const std::vector<std::filesystem::path>& traces, const std::filesystem::path& png,
                   const RenderOptions& options) {
  // Created first, so an unwritable output fails before the work.
  scenes::PendingFile out(png);
  const RenderedStrip strip = render_strip_image(traces, options);
  detail::write_png(out, strip.image);
  out.commit();
}

}  // namespace animat::tools
