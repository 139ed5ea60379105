#pragma once
// OSMesa (software GL, no display) for the strips and videos (private to animat_render): the
// context and its buffer, the drawing primitives in final-pixel coordinates (y down) scaled by
// the supersampling factor, and the box filter that downsizes the buffer into a cairo surface.
#include <GL/gl.h>
#include <GL/osmesa.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "strip.hpp"

namespace animat::tools::detail {

// OSMesa contexts are not safe to share between threads; one lock serialises every entry point.
std::mutex& render_mutex();

class GlContext {
 public:
  // An off-screen RGBA buffer of width x height with y-down pixel coordinates; throws RenderError
  // when OSMesa cannot provide it.
  GlContext(int width, int height);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;
  int width() const { return width_; }
  int height() const { return height_; }
  // Pixel of GL row r (from the top): OSMesa stores the bottom row first.
  const std::uint8_t* row_from_top(int r) const {
    return buffer_.get() + 4 * static_cast<std::size_t>(height_ - 1 - r) * static_cast<std::size_t>(width_);
  }

 private:
  OSMesaContext ctx_ = nullptr;
  int width_, height_;
  std::unique_ptr<std::uint8_t[]> buffer_;
};

class Painter {
 public:
  Painter(int ss, int gl_height) : ss_(ss), gl_height_(gl_height) {}
  void set_colour(Colour c) const { glColor3d(c.r, c.g, c.b); }
  void vertex(Vec2 p) const { glVertex2d(ss_ * p.x, ss_ * p.y); }
  void clear(Colour c) const {
    glClearColor(static_cast<GLclampf>(c.r), static_cast<GLclampf>(c.g), static_cast<GLclampf>(c.b), 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
  }
  void rect(double x, double y, double w, double h, Colour c) const {
    set_colour(c);
    glBegin(GL_QUADS);
    vertex({x, y});
    vertex({x + w, y});
    vertex({x + w, y + h});
    vertex({x, y + h});
    glEnd();
  }
  void scissor(double x, double y, double w, double h) const {
    glEnable(GL_SCISSOR_TEST);
    const auto X = static_cast<GLint>(std::floor(x * ss_)), Y = static_cast<GLint>(std::floor((y + h) * ss_));
    glScissor(X, gl_height_ - Y, static_cast<GLsizei>(std::ceil(w * ss_)), static_cast<GLsizei>(std::ceil(h * ss_)));
  }
  void no_scissor() const { glDisable(GL_SCISSOR_TEST); }
  void segment(Vec2 a, Vec2 b, double width, Colour c) const {
    Vec2 d = b - a;
    const double len = norm(d);
    if (len <= 0.0) return;
    const Vec2 n = (0.5 * width / len) * Vec2{-d.y, d.x};
    set_colour(c);
    glBegin(GL_QUADS);
    vertex(a + n);
    vertex(b + n);
    vertex(b - n);
    vertex(a - n);
    glEnd();
  }
  void disc(Vec2 c, double r, Colour col) const {
    set_colour(col);
    glBegin(GL_TRIANGLE_FAN);
    vertex(c);
    for (int i = 0; i <= kCircleSegments; ++i) vertex(c + r * unit(i));
    glEnd();
  }
  void ring(Vec2 c, double r, double thickness, Colour col) const {
    set_colour(col);
    glBegin(GL_TRIANGLE_STRIP);
    for (int i = 0; i <= kCircleSegments; ++i) {
      vertex(c + (r + 0.5 * thickness) * unit(i));
      vertex(c + (r - 0.5 * thickness) * unit(i));
    }
    glEnd();
  }
  void strip(const std::vector<Vec2>& left, const std::vector<Vec2>& right, Colour col) const {
    set_colour(col);
    glBegin(GL_TRIANGLE_STRIP);
    for (std::size_t i = 0; i < left.size(); ++i) {
      vertex(left[i]);
      vertex(right[i]);
    }
    glEnd();
  }
  // A dotted vertical line, dots fixed to a pixel phase so neighbouring strips line up.
  void dotted_vertical(double x, double y0, double y1, Colour col) const {
    set_colour(col);
    glBegin(GL_QUADS);
    for (double y = std::ceil(y0 / kGridPeriodPx) * kGridPeriodPx; y + kGridDotPx <= y1; y += kGridPeriodPx) {
      vertex({x - 0.5 * kGridDotPx, y});
      vertex({x + 0.5 * kGridDotPx, y});
      vertex({x + 0.5 * kGridDotPx, y + kGridDotPx});
      vertex({x - 0.5 * kGridDotPx, y + kGridDotPx});
    }
    glEnd();
  }

 private:
  static constexpr int kCircleSegments = 40;
  static Vec2 unit(int i) {
    const double a = 2.0 * kPi * i / kCircleSegments;
    return {std::cos(a), std::sin(a)};
  }
  int ss_;
  int gl_height_;
};

// The GL buffer averaged over ss x ss blocks into a width x height RGB24 surface.
SurfacePtr downsample_to_surface(const GlContext& gl, int ss, int width, int height);

}  // namespace animat::tools::detail
