#pragma once
// Plain planar geometry, with no dependency on the body, the medium or a backend: the renderer
// and the trace reader use it without pulling in the mechanics. World axes as in mechanics.hpp:
// x forward (the initial heading), y to the left.
#include <cmath>

namespace animat::engine {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline double norm(Vec2 a) { return std::hypot(a.x, a.y); }

// Planar pose of a link: centre position (m) and heading of its local +x axis (rad).
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double theta_rad = 0.0;  // continuous (not wrapped)
};

}  // namespace animat::engine
