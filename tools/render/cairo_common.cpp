#include "cairo_common.hpp"

#include <cstdint>

namespace animat::tools::detail {

Image surface_to_image(cairo_surface_t* surface) {
  cairo_surface_flush(surface);
  Image img;
  img.width = cairo_image_surface_get_width(surface);
  img.height = cairo_image_surface_get_height(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  const unsigned char* data = cairo_image_surface_get_data(surface);
  img.rgb.resize(3 * static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height));
  std::size_t o = 0;
  for (int y = 0; y < img.height; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    for (int x = 0; x < img.width; ++x) {
      img.rgb[o++] = static_cast<std::uint8_t>((row[x] >> 16) & 0xff);
      img.rgb[o++] = static_cast<std::uint8_t>((row[x] >> 8) & 0xff);
      img.rgb[o++] = static_cast<std::uint8_t>(row[x] & 0xff);
    }
  }
  return img;
}

}  // namespace animat::tools::detail
