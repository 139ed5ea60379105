#include "gl_context.hpp"

#include <algorithm>

namespace animat::tools::detail {

std::mutex& render_mutex() {
  static std::mutex m;
  return m;
}

GlContext::GlContext(int width, int height) : width_(width), height_(height) {
  ctx_ = OSMesaCreateContextExt(OSMESA_RGBA, 0, 0, 0, nullptr);
  if (!ctx_) throw RenderError("OSMesa: cannot create an off-screen GL context");
  GLint max_w = 0, max_h = 0;
  // Not zero-filled: GL clears it, and touching 100 MB twice costs more than the drawing.
  buffer_.reset(new std::uint8_t[4 * static_cast<std::size_t>(width) * static_cast<std::size_t>(height)]);
  if (!OSMesaMakeCurrent(ctx_, buffer_.get(), GL_UNSIGNED_BYTE, width, height)) {
    OSMesaDestroyContext(ctx_);
    throw RenderError("OSMesa: cannot bind a " + std::to_string(width) + "x" + std::to_string(height) + " buffer");
  }
  OSMesaGetIntegerv(OSMESA_MAX_WIDTH, &max_w);
  OSMesaGetIntegerv(OSMESA_MAX_HEIGHT, &max_h);
  if (width > max_w || height > max_h) {
    OSMesaDestroyContext(ctx_);
    throw RenderError("OSMesa: buffer " + std::to_string(width) + "x" + std::to_string(height) +
                      " exceeds the maximum " + std::to_string(max_w) + "x" + std::to_string(max_h) +
                      "; lower --supersample or the size");
  }
  glViewport(0, 0, width, height);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0.0, width, height, 0.0, -1.0, 1.0);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_DITHER);  // dithering would make flat colours noisy (and harder to compare)
  glShadeModel(GL_FLAT);
}

GlContext::~GlContext() { OSMesaDestroyContext(ctx_); }

SurfacePtr downsample_to_surface(const GlContext& gl, int ss, int width, int height) {
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height), &cairo_surface_destroy);
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
    throw RenderError("cairo: cannot create the image surface");
  cairo_surface_flush(surface.get());
  unsigned char* data = cairo_image_surface_get_data(surface.get());
  const int stride = cairo_image_surface_get_stride(surface.get());
  const unsigned n = static_cast<unsigned>(ss * ss);
  std::vector<unsigned> acc(3 * static_cast<std::size_t>(width));
  for (int y = 0; y < height; ++y) {
    std::fill(acc.begin(), acc.end(), 0u);
    for (int sy = 0; sy < ss; ++sy) {
      const std::uint8_t* src = gl.row_from_top(y * ss + sy);
      for (int x = 0; x < width; ++x) {
        unsigned* a = &acc[3 * static_cast<std::size_t>(x)];
        const std::uint8_t* s = src + 4 * static_cast<std::size_t>(x * ss);
        for (int sx = 0; sx < ss; ++sx, s += 4) {
          a[0] += s[0];
          a[1] += s[1];
          a[2] += s[2];
        }
      }
    }
    auto* dst = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    for (int x = 0; x < width; ++x) {
      const unsigned* a = &acc[3 * static_cast<std::size_t>(x)];
      dst[x] = ((a[0] + n / 2) / n) << 16 | ((a[1] + n / 2) / n) << 8 | ((a[2] + n / 2) / n);
    }
  }
  cairo_surface_mark_dirty(surface.get());
  return surface;
}

}  // namespace animat::tools::detail
