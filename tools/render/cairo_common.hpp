#pragma once
// What the strips and the plots share of cairo (private to animat_render): colours, the font,
// text alignment, owning pointers, and the copy of an RGB24 surface into an Image.
#include <cairo.h>

#include <memory>

#include "animat/tools/render.hpp"

namespace animat::tools::detail {

struct Colour {
  double r, g, b;
};
constexpr Colour colour(Rgb8 c) { return {c.r / 255.0, c.g / 255.0, c.b / 255.0}; }

inline constexpr const char* kFont = "DejaVu Sans";
enum class Align { left, centre, right };

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using CairoPtr = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

// An RGB24 image surface as an Image (rows from the top, 3 bytes per pixel).
Image surface_to_image(cairo_surface_t* surface);

}  // namespace animat::tools::detail
