// A trace frame as the drawn body: the trunk midline sampled along each link, its half-width
// through the links' widths, and the limbs as girdle-to-foot segments.
#include <algorithm>
#include <cmath>
#include <limits>

#include "strip.hpp"

namespace animat::tools::detail {
namespace {

constexpr int kSamplesPerLink = 8;
constexpr int kSnoutSamples = 10;

// Catmull-Rom through the links' half-widths at their centres: C1, and exact for a linear taper.
double half_width_between(const std::vector<double>& h, std::size_t i, double tau) {
  const std::size_t n = h.size();
  const double p0 = h[i == 0 ? 0 : i - 1], p1 = h[i], p2 = h[std::min(i + 1, n - 1)], p3 = h[std::min(i + 2, n - 1)];
  const double t2 = tau * tau, t3 = t2 * tau;
  const double v = 0.5 * (2.0 * p1 + (-p0 + p2) * tau + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2 +
                          (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t3);
  return std::max(0.0, v);
}

}  // namespace

BodyShape make_shape(const scenes::TraceHeader& header, const scenes::BodyFrame& frame) {
  BodyShape shape;
  std::vector<std::size_t> trunk;
  for (std::size_t i = 0; i < header.links.size(); ++i)
    if (header.links[i].kind == engine::LinkKind::Trunk) trunk.push_back(i);
  std::vector<double> centre_arc, centre_half;
  double arc = 0.0;
  for (std::size_t i : trunk) {
    centre_arc.push_back(arc + 0.5 * header.links[i].length_m);
    centre_half.push_back(0.5 * header.links[i].width_m);
    arc += header.links[i].length_m;
  }
  const double total = arc;
  std::vector<double> sample_arc;
  arc = 0.0;
  for (std::size_t k = 0; k < trunk.size(); ++k) {
    const scenes::TraceLink& link = header.links[trunk[k]];
    const scenes::LinkPose& p = frame.links[trunk[k]];
    const Vec2 dir{std::cos(p.theta_rad), std::sin(p.theta_rad)};
    const Vec2 c{p.x_m, p.y_m};
    const Vec2 front = c + (0.5 * link.length_m) * dir;
    const bool last = k + 1 == trunk.size();
    std::vector<double> us;
    if (k == 0) {
      // The snout is a quarter ellipse; sampling it at equal angles keeps the nose round.
      for (int s = 0; s < kSnoutSamples; ++s) us.push_back(0.5 * (1.0 - std::cos(0.5 * kPi * s / kSnoutSamples)));
      for (int s = kSamplesPerLink / 2; s < kSamplesPerLink; ++s)
        us.push_back(static_cast<double>(s) / kSamplesPerLink);
    } else {
      for (int s = 0; s < kSamplesPerLink; ++s) us.push_back(static_cast<double>(s) / kSamplesPerLink);
    }
    if (last) us.push_back(1.0);
    for (double u : us) {
      shape.mid.push_back(front - (u * link.length_m) * dir);
      sample_arc.push_back(arc + u * link.length_m);
    }
    arc += link.length_m;
  }
  const std::size_t n = shape.mid.size();
  for (std::size_t j = 0; j < n; ++j) {
    const double s = sample_arc[j];
    double h;
    if (s <= centre_arc.front()) {
      // The snout: a quarter ellipse from the head tip to the first link's centre.
      const double q = (centre_arc.front() - s) / centre_arc.front();
      h = centre_half.front() * std::sqrt(std::max(0.0, 1.0 - q * q));
    } else if (s >= centre_arc.back()) {
      const double rest = total - centre_arc.back();
      h = rest > 0.0 ? centre_half.back() * (total - s) / rest : 0.0;
    } else {
      std::size_t i = 0;
      while (i + 1 < centre_arc.size() && centre_arc[i + 1] < s) ++i;
      h = half_width_between(centre_half, i, (s - centre_arc[i]) / (centre_arc[i + 1] - centre_arc[i]));
    }
    shape.half.push_back(std::max(0.0, h));
    const Vec2 ahead = shape.mid[j == 0 ? 0 : j - 1];
    const Vec2 behind = shape.mid[std::min(j + 1, n - 1)];
    Vec2 d = ahead - behind;
    if (j == 0) d = shape.mid[0] - shape.mid[1];
    const double len = norm(d);
    d = len > 0.0 ? (1.0 / len) * d : Vec2{1.0, 0.0};
    shape.normal.push_back({-d.y, d.x});
  }
  std::vector<bool> has_limb_line(header.links.size(), false);
  for (const auto& limb : header.limbs) has_limb_line[static_cast<std::size_t>(limb.link)] = true;
  auto limb_shape = [&](std::size_t li, bool stance, bool foot) {
    const scenes::LinkPose& p = frame.links[li];
    const Vec2 dir{std::cos(p.theta_rad), std::sin(p.theta_rad)};
    const Vec2 c{p.x_m, p.y_m};
    const double half_len = 0.5 * header.links[li].length_m;
    shape.limbs.push_back({c - half_len * dir, c + half_len * dir, stance, foot});
  };
  for (std::size_t k = 0; k < header.limbs.size(); ++k)
    limb_shape(static_cast<std::size_t>(header.limbs[k].link), k < frame.stance.size() && frame.stance[k], true);
  // A limb link the header gives no '# limb=' line for has no known stance: a segment, no foot.
  for (std::size_t i = 0; i < header.links.size(); ++i)
    if (header.links[i].kind == engine::LinkKind::Limb && !has_limb_line[i]) limb_shape(i, false, false);
  shape.xmin = shape.ymin = std::numeric_limits<double>::infinity();
  shape.xmax = shape.ymax = -std::numeric_limits<double>::infinity();
  auto grow = [&](Vec2 p, double r) {
    shape.xmin = std::min(shape.xmin, p.x - r);
    shape.xmax = std::max(shape.xmax, p.x + r);
    shape.ymin = std::min(shape.ymin, p.y - r);
    shape.ymax = std::max(shape.ymax, p.y + r);
  };
  Vec2 sum;
  for (std::size_t j = 0; j < n; ++j) {
    grow(shape.mid[j], shape.half[j]);
    sum = sum + shape.mid[j];
  }
  shape.centroid = (1.0 / static_cast<double>(n)) * sum;
  for (const auto& l : shape.limbs) {
    grow(l.girdle, 0.0);
    grow(l.foot, kFootRadius_m);
  }
  return shape;
}

}  // namespace animat::tools::detail
