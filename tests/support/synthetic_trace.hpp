#pragma once
// Small traces written in the exact trace.csv format (docs/trace-format.md) from closed-form
// kinematics, so the renderer and plot tests do not depend on the simulator. Header-only: the
// benchmark binary uses it too without linking GoogleTest.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "animat/scenes/trace.hpp"

namespace animat::test {

enum class SyntheticBody { lamprey, salamander, neural_only };

struct SyntheticTraceSpec {
  SyntheticBody body = SyntheticBody::lamprey;
  double duration_s = 2.0;           // s
  double sample_interval_s = 0.005;  // s
  double speed_m_s = 0.15;           // m/s, forward speed of the head along +x
  double frequency_hz = 2.0;         // Hz, undulation and step frequency
  double wavelength_m = 0.3;         // m, body wave (one body length)
  double head_amplitude_m = 0.005;   // m, lateral amplitude at the head; 0 with tail 0 = straight
  double tail_amplitude_m = 0.04;    // m, lateral amplitude at the tail
  double limb_swing_rad = 0.5;       // rad, limb swing amplitude about the perpendicular
  int segments = 100;                // MN columns per side
  double x0_m = 0.0;                 // m, head tip x at t = 0
};

struct SyntheticPose {
  double x, y, theta;
};

// The model's trunk (paper §4.1): 10 links of 30 mm; widths 20 mm for links 1-4 tapering to 1.7 mm.
inline constexpr double kLinkLength_m = 0.030;  // 30 mm
inline const std::vector<double>& trunk_widths_m() {
  static const std::vector<double> w{0.020, 0.020, 0.020, 0.020, 0.0172, 0.0141, 0.0110, 0.0079, 0.0048, 0.0017};
  return w;
}
inline constexpr double kLimbLength_m = 0.040;  // 40 mm (paper Table 2, preferred candidate)
inline constexpr double kLimbWidth_m = 0.010;   // 10 mm
constexpr double kPi = 3.14159265358979323846;

inline int synthetic_link_count(const SyntheticTraceSpec& s) {
  return s.body == SyntheticBody::neural_only ? 0 : s.body == SyntheticBody::salamander ? 14 : 10;
}

// Limb k: 0 left fore, 1 right fore, 2 left hind, 3 right hind. Trot: diagonal pairs in phase.
inline double limb_phase(int k) { return (k == 0 || k == 3) ? 0.0 : kPi; }
inline bool synthetic_stance(const SyntheticTraceSpec& s, int k, double t) {
  return std::cos(2.0 * kPi * s.frequency_hz * t + limb_phase(k)) > 0.0;
}

// Midline point at arc length `arc` behind the head tip.
inline void midline(const SyntheticTraceSpec& s, double t, double arc, double& x, double& y) {
  const double body = kLinkLength_m * 10.0;
  const double amp = s.head_amplitude_m + (s.tail_amplitude_m - s.head_amplitude_m) * arc / body;
  x = s.x0_m + s.speed_m_s * t - arc;
  y = amp * std::sin(2.0 * kPi * (s.frequency_hz * t - arc / s.wavelength_m));
}

inline std::vector<SyntheticPose> synthetic_links(const SyntheticTraceSpec& s, double t) {
  std::vector<SyntheticPose> links;
  if (s.body == SyntheticBody::neural_only) return links;
  for (int i = 0; i < 10; ++i) {
    double xf, yf, xr, yr;
    midline(s, t, i * kLinkLength_m, xf, yf);
    midline(s, t, (i + 1) * kLinkLength_m, xr, yr);
    links.push_back({0.5 * (xf + xr), 0.5 * (yf + yr), std::atan2(yf - yr, xf - xr)});
  }
  if (s.body == SyntheticBody::salamander) {
    for (int k = 0; k < 4; ++k) {
      const bool left = (k % 2) == 0;
      const int girdle_link = k < 2 ? 0 : 3;  // fore at joint 0 (1st joint), hind at joint 3 (4th joint)
      const SyntheticPose& g = links[girdle_link];
      const double gx = g.x - 0.5 * kLinkLength_m * std::cos(g.theta);
      const double gy = g.y - 0.5 * kLinkLength_m * std::sin(g.theta);
      const double swing = s.limb_swing_rad * std::sin(2.0 * kPi * s.frequency_hz * t + limb_phase(k));
      const double th = left ? g.theta + kPi / 2 - swing : g.theta - kPi / 2 + swing;
      links.push_back({gx + 0.5 * kLimbLength_m * std::cos(th), gy + 0.5 * kLimbLength_m * std::sin(th), th});
    }
  }
  return links;
}

inline void write_synthetic_trace(const std::filesystem::path& path, const SyntheticTraceSpec& s) {
  namespace c = animat::scenes::trace_columns;
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << c::kMagic << "\n";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", s.sample_interval_s);
  out << "# sample_interval_s=" << buf << "\n";
  out << "# scene=synthetic_" << (s.body == SyntheticBody::salamander ? "walk" : "swim") << ".toml\n";
  const int nlinks = synthetic_link_count(s);
  if (nlinks > 0) {
    out << "# backend=ode\n# medium=" << (s.body == SyntheticBody::salamander ? "ground" : "water") << "\n";
    for (int i = 0; i < nlinks; ++i) {
      const bool limb = i >= 10;
      std::snprintf(buf, sizeof buf, "%d,%s,%.9g,%.9g", i, limb ? "limb" : "trunk",
                    limb ? kLimbLength_m : kLinkLength_m, limb ? kLimbWidth_m : trunk_widths_m()[i]);
      out << "# link=" << buf << "\n";
    }
    if (s.body == SyntheticBody::salamander)
      for (int k = 0; k < 4; ++k)
        out << "# limb=" << k << "," << 10 + k << "," << (k % 2 == 0 ? "left" : "right") << ","
            << (k < 2 ? "fore" : "hind") << "\n";
  }
  out << c::kTime;
  for (int j = 0; j < s.segments; ++j) out << "," << c::mn_left(j) << "," << c::mn_right(j);
  for (int i = 0; i < nlinks; ++i) out << "," << c::link_x(i) << "," << c::link_y(i) << "," << c::link_theta(i);
  if (nlinks > 0)
    for (int j = 0; j < 9; ++j) out << "," << c::joint_angle(j);
  if (s.body == SyntheticBody::salamander)
    for (int k = 0; k < 4; ++k) out << "," << c::limb_stance(k);
  out << "\n";
  const long rows = std::lround(s.duration_s / s.sample_interval_s) + 1;
  for (long r = 0; r < rows; ++r) {
    const double t = static_cast<double>(r) * s.sample_interval_s;
    std::snprintf(buf, sizeof buf, "%.6f", t);
    out << buf;
    for (int j = 0; j < s.segments; ++j) {
      const double phase =
          2.0 * kPi * (s.frequency_hz * t - (j + 0.5) / s.segments * 10.0 * kLinkLength_m / s.wavelength_m);
      std::snprintf(buf, sizeof buf, ",%.6g,%.6g", std::max(0.0, std::sin(phase)), std::max(0.0, -std::sin(phase)));
      out << buf;
    }
    const auto links = synthetic_links(s, t);
    for (const auto& p : links) {
      std::snprintf(buf, sizeof buf, ",%.9g,%.9g,%.9g", p.x, p.y, p.theta);
      out << buf;
    }
    if (nlinks > 0)
      for (int j = 0; j < 9; ++j) {
        std::snprintf(buf, sizeof buf, ",%.9g", links[j].theta - links[j + 1].theta);
        out << buf;
      }
    if (s.body == SyntheticBody::salamander)
      for (int k = 0; k < 4; ++k) out << "," << (synthetic_stance(s, k, t) ? 1 : 0);
    out << "\n";
  }
  if (!out) throw std::runtime_error("write failed: " + path.string());
}

}  // namespace animat::test
