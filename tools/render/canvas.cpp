#include "canvas.hpp"

#include <cairo-svg.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "animat/scenes/io/read_file.hpp"
#include "animat/tools/plot.hpp"
#include "png_output.hpp"

namespace animat::tools::detail {
namespace {

// A plot's SVG is a few hundred KB; the largest canvas (8000 px a side, every trace point a path
// node) stays far below this.
constexpr std::uintmax_t kMaxSvgBytes = 1ull << 30;
std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}
}  // namespace

Canvas::Canvas(const std::filesystem::path& out, int width, int height)
    : out_(out),
      width_(width),
      height_(height),
      surface_(nullptr, &cairo_surface_destroy),
      cr_(nullptr, &cairo_destroy) {
  std::string ext = out.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".png" && ext != ".svg")
    throw PlotError("cannot write '" + out.string() + "': unknown image type '" + ext + "'; use .png or .svg");
  svg_ = ext == ".svg";
  out_file_ = std::make_unique<scenes::PendingFile>(out);  // an unwritable path fails here, before any work
  if (svg_) {
    out_file_->close();
    surface_.reset(cairo_svg_surface_create(out_file_->temp_path().c_str(), width, height));
  } else {
    surface_.reset(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height));
  }
  if (cairo_surface_status(surface_.get()) != CAIRO_STATUS_SUCCESS)
    throw PlotError("cairo: cannot create a surface for '" + out.string() + "'");
  cr_.reset(cairo_create(surface_.get()));
  cairo_set_source_rgb(cr_.get(), 1, 1, 1);
  cairo_paint(cr_.get());
}
void Canvas::text(const std::string& s, double x, double y, double size, Align align, double angle_deg, bool bold,
                  Colour colour) {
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
double Canvas::text_width(const std::string& s, double size) {
  cairo_select_font_face(cr_.get(), kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr_.get(), size);
  cairo_text_extents_t e;
  cairo_text_extents(cr_.get(), s.c_str(), &e);
  return e.x_advance;
}

void Canvas::finish() {
  if (cairo_status(cr_.get()) != CAIRO_STATUS_SUCCESS)
    throw PlotError(std::string("cairo: ") + cairo_status_to_string(cairo_status(cr_.get())) + " drawing '" +
                    out_.string() + "'");
  cr_.reset();
  if (!svg_) {
    const Image img = surface_to_image(surface_.get());
    surface_.reset();
    detail::write_png(*out_file_, img);
    out_file_->commit();
    return;
  }
  cairo_surface_finish(surface_.get());
  const cairo_status_t status = cairo_surface_status(surface_.get());
  surface_.reset();
  if (status != CAIRO_STATUS_SUCCESS)
    throw PlotError("cannot write '" + out_.string() + "': " + cairo_status_to_string(status));
  std::string svg;
  try {
    // cairo's own output, read back to add the text layer: bounded like any input.
    svg = scenes::io::read_file(out_file_->temp_path(), kMaxSvgBytes, "SVG written by cairo");
  } catch (const scenes::io::ReadError& e) {
    throw PlotError("cannot write '" + out_.string() + "': " + e.what());
  }
  const auto end = svg.rfind("</svg>");
  if (end == std::string::npos) throw PlotError("cannot write '" + out_.string() + "': cairo wrote an incomplete SVG");
  std::string layer = "<g id=\"text-layer\" fill-opacity=\"0\" stroke=\"none\" font-family=\"DejaVu Sans\">\n";
  char buf[160];
  for (const auto& t : texts_) {
    std::snprintf(buf, sizeof buf, "<text x=\"%.2f\" y=\"%.2f\" font-size=\"%.1f\" text-anchor=\"%s\"%s", t.x, t.y,
                  t.size,
                  t.align == Align::left     ? "start"
                  : t.align == Align::centre ? "middle"
                                             : "end",
                  t.bold ? " font-weight=\"bold\"" : "");
    layer += buf;
    if (t.angle != 0.0) {
      std::snprintf(buf, sizeof buf, " transform=\"rotate(%.1f %.2f %.2f)\"", t.angle, t.x, t.y);
      layer += buf;
    }
    // Appended piecewise: GCC 12 reports a false -Wrestrict on a chain of string operator+.
    layer.append(">").append(xml_escape(t.s)).append("</text>\n");
  }
  layer += "</g>\n";
  svg.insert(end, layer);
  {
    std::ofstream o(out_file_->temp_path(), std::ios::binary | std::ios::trunc);
    o << svg;
    if (!o) throw PlotError("cannot write '" + out_.string() + "': write error");
  }
  out_file_->commit();
}

}  // namespace animat::tools::detail
