// Off-screen strips and videos: OSMesa (software GL) draws the bodies, the grid and the feet into
// a supersampled buffer; a box filter downsizes it into a cairo surface, where the text goes.
#include "animat/tools/render.hpp"

#include <GL/gl.h>
#include <GL/osmesa.h>
#include <cairo.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <sstream>

#include "animat/scenes/output.hpp"
#include "animat/scenes/trace.hpp"
#include "detail.hpp"

namespace animat::tools {
namespace {

// OSMesa contexts are not safe to share between threads; one lock serialises every entry point.
std::mutex& render_mutex() {
  static std::mutex m;
  return m;
}

constexpr double kPi = 3.14159265358979323846;

using engine::Vec2;
using scenes::BodyFrame;
using scenes::LinkPose;
using scenes::PoseColumns;
using scenes::TraceError;
using scenes::TraceHeader;
using scenes::TraceLink;
using scenes::TraceReader;
using scenes::TraceTimeSpan;

struct Colour {
  double r, g, b;
};
constexpr Colour colour(Rgb8 c) { return {c.r / 255.0, c.g / 255.0, c.b / 255.0}; }

// A restrained, print-like palette: pale medium, near-black body, one accent colour for feet.
struct Palette {
  Colour background, grid;
};
constexpr Palette kWater{colour(strip_colours::water), colour(strip_colours::water_grid)};
constexpr Palette kGround{colour(strip_colours::ground), colour(strip_colours::ground_grid)};
constexpr Palette kPlain{colour(strip_colours::plain), colour(strip_colours::plain_grid)};
constexpr Colour kBodyFill = colour(strip_colours::body);
constexpr Colour kBodyOutline = colour(strip_colours::outline);
constexpr Colour kLimb = colour(strip_colours::limb);
constexpr Colour kFoot = colour(strip_colours::foot);
constexpr Colour kText{0.0, 0.0, 0.0};
constexpr Colour kCellFrame = colour(strip_colours::cell_frame);

const Palette& palette_for(const std::string& medium) {
  if (medium == "water") return kWater;
  if (medium == "ground") return kGround;
  return kPlain;
}

// Sizes in final pixels unless the name says metres.
constexpr double kOutlinePx = 1.1;       // body outline thickness
constexpr double kLimbPx = 2.0;          // limb segment thickness
constexpr double kFootRadius_m = 0.005;  // m, foot circle radius (5 mm) in world units ...
constexpr double kFootMinPx = 3.0;       // ... but never smaller than this
constexpr double kFootRingPx = 1.4;      // ring thickness of a swing foot
constexpr double kGridDotPx = 1.2;
constexpr double kGridPeriodPx = 4.0;
constexpr double kPadX_m = 0.015;  // m, world margin around the bodies
constexpr double kPadY_m = 0.010;  // m
constexpr int kMarginRight = 14;
constexpr int kCaption = 26;
constexpr int kBottomStack = 34;
constexpr int kBottomRow = 52;
constexpr int kMarginLeftStack = 62;
constexpr int kMarginLeftRow = 14;
constexpr int kCellGap = 6;
constexpr int kSamplesPerLink = 8;
constexpr int kSnoutSamples = 10;
constexpr double kMaxSupersampledPixels = 25e6;
const char* const kFont = "DejaVu Sans";

// ---------------------------------------------------------------------------------------------
// Body geometry in world coordinates.

struct LimbShape {
  Vec2 girdle, foot;
  bool stance = false;
  bool has_foot = true;
};
struct BodyShape {
  std::vector<Vec2> mid;     // trunk midline, head tip first
  std::vector<Vec2> normal;  // unit normal to the left of travel at each midline point
  std::vector<double> half;  // half-width at each midline point
  std::vector<LimbShape> limbs;
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  Vec2 centroid;
};

// Catmull-Rom through the links' half-widths at their centres: C1, and exact for a linear taper.
double half_width_between(const std::vector<double>& h, std::size_t i, double tau) {
  const std::size_t n = h.size();
  const double p0 = h[i == 0 ? 0 : i - 1], p1 = h[i], p2 = h[std::min(i + 1, n - 1)], p3 = h[std::min(i + 2, n - 1)];
  const double t2 = tau * tau, t3 = t2 * tau;
  const double v = 0.5 * (2.0 * p1 + (-p0 + p2) * tau + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2 + (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t3);
  return std::max(0.0, v);
}

BodyShape make_shape(const TraceHeader& header, const BodyFrame& frame) {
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
    const TraceLink& link = header.links[trunk[k]];
    const LinkPose& p = frame.links[trunk[k]];
    const Vec2 dir{std::cos(p.theta_rad), std::sin(p.theta_rad)};
    const Vec2 c{p.x_m, p.y_m};
    const Vec2 front = c + (0.5 * link.length_m) * dir;
    const bool last = k + 1 == trunk.size();
    std::vector<double> us;
    if (k == 0) {
      // The snout is a quarter ellipse; sampling it at equal angles keeps the nose round.
      for (int s = 0; s < kSnoutSamples; ++s) us.push_back(0.5 * (1.0 - std::cos(0.5 * kPi * s / kSnoutSamples)));
      for (int s = kSamplesPerLink / 2; s < kSamplesPerLink; ++s) us.push_back(static_cast<double>(s) / kSamplesPerLink);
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
    const LinkPose& p = frame.links[li];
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

// ---------------------------------------------------------------------------------------------
// Frame selection while streaming.

struct Section {
  std::filesystem::path trace;
  TraceHeader header;
  std::vector<BodyFrame> frames;
  std::vector<BodyShape> shapes;
  double every_s = 0.0;      // as asked; 0 when frames were spread evenly
  double diverged_at = -1.0; // s, first non-finite pose (snapshots stop there), -1 if none
  // Layout (final pixels).
  int top = 0, height = 0, margin_left = 0, margin_bottom = 0;
  std::size_t first_view = 0;
};

void check_options(const RenderOptions& o) {
  auto bad = [](const std::string& m) { throw RenderError(m); };
  if (o.width_px < 200 || o.width_px > RenderOptions::kMaxPixels)
    bad("--width must be in [200, " + std::to_string(RenderOptions::kMaxPixels) + "] px, got " + std::to_string(o.width_px));
  if (o.height_px != 0 && (o.height_px < 80 || o.height_px > RenderOptions::kMaxPixels))
    bad("--height must be 0 (automatic) or in [80, " + std::to_string(RenderOptions::kMaxPixels) + "] px, got " + std::to_string(o.height_px));
  if (!(o.every_s >= 0.0) || !std::isfinite(o.every_s)) bad("--every must be > 0 s");
  if (o.frames < 0 || o.frames > RenderOptions::kMaxFrames)
    bad("--frames must be in [1, " + std::to_string(RenderOptions::kMaxFrames) + "], got " + std::to_string(o.frames));
  if (!(o.start_s >= 0.0) || !std::isfinite(o.start_s)) bad("--start must be a time >= 0 s");
  if (!(o.end_s > o.start_s)) bad("--end must be later than --start");
  if (o.supersample < 1 || o.supersample > 4) bad("--supersample must be in [1, 4], got " + std::to_string(o.supersample));
  if (!(o.grid_spacing_m > 0.0) || !(o.scale_bar_m > 0.0)) bad("grid spacing and scale bar must be > 0 m");
}

Section load_section(const std::filesystem::path& path, const RenderOptions& o) {
  Section sec;
  sec.trace = path;
  // Opened first, so a trace without poses fails before the duration pass reads it all.
  TraceReader reader(path);
  sec.header = reader.header();
  const PoseColumns poses(reader);
  std::vector<double> targets;
  bool open_ended = false;
  if (o.every_s > 0.0) {
    sec.every_s = o.every_s;
    if (o.frames > 0) {
      for (int k = 0; k < o.frames; ++k) targets.push_back(o.start_s + k * o.every_s);
    } else {
      open_ended = true;
    }
  } else {
    // Spreading N snapshots evenly needs the duration: a cheap first pass over the time column.
    const TraceTimeSpan span = scenes::scan_time_span(reader.path());
    if (span.rows == 0) throw TraceError(path.string() + ": the trace has a header but no data rows");
    const double first = std::max(o.start_s, span.first_s);
    const double last = std::min(o.end_s, span.last_s);
    if (first > last)
      throw RenderError(path.string() + ": no samples in the chosen time window (the trace covers " + std::to_string(span.first_s) +
                        " to " + std::to_string(span.last_s) + " s)");
    if (o.frames > 0) {
      const int n = o.frames;
      for (int k = 0; k < n; ++k) targets.push_back(n == 1 ? first : first + (last - first) * k / (n - 1));
    } else {
      // Eight or more snapshots at the largest round interval (1, 2 or 5 times a power of ten, or 2.5).
      const double raw = (last - first) / 7.0;
      double step = raw > 0.0 ? std::pow(10.0, std::floor(std::log10(raw))) : 1.0;
      for (double m : {10.0, 5.0, 2.5, 2.0, 1.0})
        if (m * step <= raw * 1.001) {
          step *= m;
          break;
        }
      sec.every_s = raw > 0.0 ? step : 0.0;
      for (int k = 0; first + k * step <= last + 1e-9 * step && k < RenderOptions::kMaxFrames; ++k) {
        targets.push_back(first + k * step);
        if (raw <= 0.0) break;
      }
    }
  }

  double tolerance = 0.5 * sec.header.sample_interval_s;
  double previous_t = std::numeric_limits<double>::quiet_NaN();
  std::size_t next_target = 0;
  auto target = [&](std::size_t k) { return open_ended ? o.start_s + static_cast<double>(k) * o.every_s : targets[k]; };
  auto more = [&](std::size_t k) { return open_ended || k < targets.size(); };
  // Rows between snapshots are only split far enough to read their time.
  while (reader.next_time_only()) {
    const double t = reader.time();
    if (tolerance <= 0.0 && std::isfinite(previous_t)) tolerance = 0.5 * (t - previous_t);
    previous_t = t;
    if (t > o.end_s + std::max(tolerance, 0.0)) break;
    if (!more(next_target)) break;  // every snapshot taken: the rest of the file is not needed
    if (t < target(next_target) - std::max(tolerance, 0.0)) continue;
    reader.parse_row();
    BodyFrame frame = poses.read(reader);
    if (!frame.finite()) {
      sec.diverged_at = t;
      break;  // a diverged run: nothing after this is meaningful
    }
    if (open_ended)  // directly, not by stepping: a tiny --every must not mean a long loop
      next_target = static_cast<std::size_t>(std::floor((t + std::max(tolerance, 0.0) - o.start_s) / o.every_s)) + 1;
    while (more(next_target) && t >= target(next_target) - std::max(tolerance, 0.0)) ++next_target;
    if (static_cast<int>(sec.frames.size()) >= RenderOptions::kMaxFrames)
      throw RenderError(path.string() + ": more than " + std::to_string(RenderOptions::kMaxFrames) +
                        " snapshots; raise --every or set --frames");
    sec.frames.push_back(std::move(frame));
  }
  if (sec.frames.empty())
    throw RenderError(path.string() + ": no snapshot in the chosen time window (start " + std::to_string(o.start_s) + " s)" +
                      (sec.diverged_at >= 0.0 ? "; the run diverged at t = " + std::to_string(sec.diverged_at) + " s" : ""));
  for (const auto& f : sec.frames) sec.shapes.push_back(make_shape(sec.header, f));
  return sec;
}

// ---------------------------------------------------------------------------------------------
// Layout.

struct Extents {
  double union_xmin, union_xmax;  // stack: all snapshots share the world x axis
  double max_w, max_h;            // largest single body
};
Extents extents(const Section& s) {
  Extents e{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), 0.0, 0.0};
  for (const auto& b : s.shapes) {
    e.union_xmin = std::min(e.union_xmin, b.xmin);
    e.union_xmax = std::max(e.union_xmax, b.xmax);
    e.max_w = std::max(e.max_w, b.xmax - b.xmin);
    e.max_h = std::max(e.max_h, b.ymax - b.ymin);
  }
  return e;
}

StripPlan plan_sections(std::vector<Section>& sections, const RenderOptions& o) {
  const bool stack = o.layout == StripLayout::stack;
  const int W = o.width_px;
  const int nsec = static_cast<int>(sections.size());
  const int bottom = stack ? kBottomStack : kBottomRow;
  const int left = stack ? kMarginLeftStack : kMarginLeftRow;
  const double avail_w = W - left - kMarginRight;
  // One scale for the whole figure, so one scale bar serves every section.
  double scale = std::numeric_limits<double>::infinity();
  std::vector<Extents> ext;
  for (int s = 0; s < nsec; ++s) {
    const Section& sec = sections[s];
    const Extents e = extents(sec);
    ext.push_back(e);
    const double n = static_cast<double>(sec.frames.size());
    double sx, sy = std::numeric_limits<double>::infinity();
    if (stack) {
      sx = avail_w / (e.union_xmax - e.union_xmin + 2 * kPadX_m);
    } else {
      sx = (avail_w - (n - 1) * kCellGap) / (n * (e.max_w + 2 * kPadX_m));
    }
    if (o.height_px > 0) {
      const double hs = static_cast<double>(o.height_px) / nsec - kCaption - bottom;
      if (hs < 10) throw RenderError("--height " + std::to_string(o.height_px) + " px leaves no room for " + std::to_string(nsec) + " strips");
      sy = stack ? hs / (n * (e.max_h + 2 * kPadY_m)) : hs / (e.max_h + 2 * kPadY_m);
    }
    scale = std::min({scale, sx, sy});
  }
  if (!(scale > 0.0) || !std::isfinite(scale)) throw RenderError("the bodies have no extent to draw");

  StripPlan plan;
  plan.width_px = W;
  plan.scale_px_per_m = scale;
  int top = 0;
  for (int s = 0; s < nsec; ++s) {
    Section& sec = sections[s];
    const Extents& e = ext[s];
    const std::size_t n = sec.frames.size();
    int h;
    if (o.height_px > 0) {
      h = o.height_px / nsec + (s == nsec - 1 ? o.height_px % nsec : 0);
    } else {
      const double body_h = stack ? static_cast<double>(n) * (e.max_h + 2 * kPadY_m) * scale : (e.max_h + 2 * kPadY_m) * scale;
      h = kCaption + bottom + static_cast<int>(std::ceil(body_h));
    }
    sec.top = top;
    sec.height = h;
    sec.margin_left = left;
    sec.margin_bottom = bottom;
    sec.first_view = plan.snapshots.size();
    const double area_top = top + kCaption;
    const double area_h = h - kCaption - bottom;
    if (stack) {
      const double content_w = (e.union_xmax - e.union_xmin + 2 * kPadX_m) * scale;
      const double offset = left + 0.5 * (avail_w - content_w);
      const double pitch = area_h / static_cast<double>(n);
      for (std::size_t k = 0; k < n; ++k) {
        SnapshotView v;
        v.t_s = sec.frames[k].t_s;
        v.x0_m = e.union_xmin;
        v.origin_x_px = offset + kPadX_m * scale;
        // Each body is centred in its band: the strip shows progress along x, not lateral drift.
        v.y0_m = 0.5 * (sec.shapes[k].ymin + sec.shapes[k].ymax);
        v.origin_y_px = area_top + (static_cast<double>(k) + 0.5) * pitch;
        v.clip_x_px = left;
        v.clip_y_px = area_top + static_cast<double>(k) * pitch;
        v.clip_w_px = avail_w;
        v.clip_h_px = pitch;
        plan.snapshots.push_back(v);
      }
    } else {
      const double cell_w = (avail_w - static_cast<double>(n - 1) * kCellGap) / static_cast<double>(n);
      for (std::size_t k = 0; k < n; ++k) {
        SnapshotView v;
        v.t_s = sec.frames[k].t_s;
        v.clip_x_px = left + static_cast<double>(k) * (cell_w + kCellGap);
        v.clip_y_px = area_top;
        v.clip_w_px = cell_w;
        v.clip_h_px = area_h;
        v.x0_m = 0.5 * (sec.shapes[k].xmin + sec.shapes[k].xmax);
        v.y0_m = 0.5 * (sec.shapes[k].ymin + sec.shapes[k].ymax);
        v.origin_x_px = v.clip_x_px + 0.5 * cell_w;
        v.origin_y_px = area_top + 0.5 * area_h;
        plan.snapshots.push_back(v);
      }
    }
    top += h;
  }
  plan.height_px = top;
  return plan;
}

// ---------------------------------------------------------------------------------------------
// GL drawing in final-pixel coordinates (y down), scaled by the supersampling factor.

class GlContext {
 public:
  GlContext(int width, int height) : width_(width), height_(height) {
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
      throw RenderError("OSMesa: buffer " + std::to_string(width) + "x" + std::to_string(height) + " exceeds the maximum " +
                        std::to_string(max_w) + "x" + std::to_string(max_h) + "; lower --supersample or the size");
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
  ~GlContext() { OSMesaDestroyContext(ctx_); }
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

Vec2 to_px(const SnapshotView& v, double scale, Vec2 w) {
  return {v.origin_x_px + (w.x - v.x0_m) * scale, v.origin_y_px - (w.y - v.y0_m) * scale};
}

void draw_body(const Painter& p, const BodyShape& b, const SnapshotView& v, double scale) {
  const double foot_r = std::max(kFootMinPx, kFootRadius_m * scale);
  for (const auto& l : b.limbs) {
    const Vec2 g = to_px(v, scale, l.girdle), f = to_px(v, scale, l.foot);
    const Vec2 d = f - g;
    const double len = norm(d);
    // The segment stops at the foot circle, so an open (swing) foot stays open.
    const double stop = l.has_foot ? foot_r : 0.0;
    if (len > stop) p.segment(g, g + ((len - stop) / len) * d, kLimbPx, kLimb);
  }
  std::vector<Vec2> left, right, left_out, right_out;
  for (std::size_t j = 0; j < b.mid.size(); ++j) {
    const Vec2 m = to_px(v, scale, b.mid[j]);
    // World left (+y normal) is up in the image: to_px flips y, so flip the normal the same way.
    const Vec2 n{b.normal[j].x, -b.normal[j].y};
    const double h = b.half[j] * scale;
    left.push_back(m + h * n);
    right.push_back(m - h * n);
    left_out.push_back(m + (h + kOutlinePx) * n);
    right_out.push_back(m - (h + kOutlinePx) * n);
  }
  // Outline: the same strip widened, drawn first; the head tip and the tail get a cap.
  p.strip(left_out, right_out, kBodyOutline);
  p.disc(to_px(v, scale, b.mid.front()), kOutlinePx, kBodyOutline);
  p.disc(to_px(v, scale, b.mid.back()), kOutlinePx, kBodyOutline);
  p.strip(left, right, kBodyFill);
  for (const auto& l : b.limbs) {
    if (!l.has_foot) continue;
    const Vec2 f = to_px(v, scale, l.foot);
    if (l.stance)
      p.disc(f, foot_r, kFoot);
    else
      p.ring(f, foot_r - 0.5 * kFootRingPx, kFootRingPx, kFoot);
  }
}

void draw_grid(const Painter& p, const SnapshotView& v, double scale, double spacing, double x_left, double x_right, double y_top,
               double y_bottom, Colour col) {
  const double wx_left = v.x0_m + (x_left - v.origin_x_px) / scale;
  const double wx_right = v.x0_m + (x_right - v.origin_x_px) / scale;
  for (double k = std::ceil(wx_left / spacing); k * spacing <= wx_right; k += 1.0) {
    const double px = v.origin_x_px + (k * spacing - v.x0_m) * scale;
    p.dotted_vertical(px, y_top, y_bottom, col);
  }
}

void draw_sections_gl(const std::vector<Section>& sections, const StripPlan& plan, const RenderOptions& o, const Painter& p) {
  const bool stack = o.layout == StripLayout::stack;
  p.clear({1.0, 1.0, 1.0});
  for (const Section& sec : sections) {
    const Palette& pal = palette_for(sec.header.medium);
    const double area_top = sec.top + kCaption;
    const double area_bottom = sec.top + sec.height - sec.margin_bottom;
    const double x_left = sec.margin_left, x_right = o.width_px - kMarginRight;
    const std::size_t n = sec.frames.size();
    if (stack) {
      p.rect(x_left, area_top, x_right - x_left, area_bottom - area_top, pal.background);
      draw_grid(p, plan.snapshots[sec.first_view], plan.scale_px_per_m, o.grid_spacing_m, x_left, x_right, area_top, area_bottom, pal.grid);
      p.scissor(x_left, area_top, x_right - x_left, area_bottom - area_top);
      for (std::size_t k = 0; k < n; ++k) draw_body(p, sec.shapes[k], plan.snapshots[sec.first_view + k], plan.scale_px_per_m);
      p.no_scissor();
    } else {
      for (std::size_t k = 0; k < n; ++k) {
        const SnapshotView& v = plan.snapshots[sec.first_view + k];
        p.rect(v.clip_x_px - 1, v.clip_y_px - 1, v.clip_w_px + 2, v.clip_h_px + 2, kCellFrame);
        p.rect(v.clip_x_px, v.clip_y_px, v.clip_w_px, v.clip_h_px, pal.background);
        p.scissor(v.clip_x_px, v.clip_y_px, v.clip_w_px, v.clip_h_px);
        draw_grid(p, v, plan.scale_px_per_m, o.grid_spacing_m, v.clip_x_px, v.clip_x_px + v.clip_w_px, v.clip_y_px,
                  v.clip_y_px + v.clip_h_px, pal.grid);
        draw_body(p, sec.shapes[k], v, plan.scale_px_per_m);
        p.no_scissor();
      }
    }
  }
  glFinish();
  if (const GLenum e = glGetError(); e != GL_NO_ERROR) throw RenderError("OpenGL error " + std::to_string(e) + " while drawing the strip");
}

// ---------------------------------------------------------------------------------------------
// Downsizing into cairo, text, and back to an Image.

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using CairoPtr = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

SurfacePtr downsample_to_surface(const GlContext& gl, int ss, int width, int height) {
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height), &cairo_surface_destroy);
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) throw RenderError("cairo: cannot create the image surface");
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

enum class Align { left, centre, right };
void text(cairo_t* cr, const std::string& s, double x, double y, double size, Align align, Colour c = kText) {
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
  std::string name = sec.header.scene.empty() ? sec.trace.filename().string() : std::filesystem::path(sec.header.scene).filename().string();
  std::string what = sec.header.medium == "water" ? "swimming" : sec.header.medium == "ground" ? "walking" : "body";
  return what + " (" + name + ")";
}

void draw_sections_text(cairo_t* cr, const std::vector<Section>& sections, const StripPlan& plan, const RenderOptions& o) {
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
        text(cr, format_seconds(v.t_s), v.clip_x_px + 0.5 * v.clip_w_px, v.clip_y_px + v.clip_h_px + 15, 12, Align::centre);
    }
    draw_scale_bar(cr, o.width_px - kMarginRight, sec.top + sec.height - 14, plan.scale_px_per_m, o.scale_bar_m);
  }
}

}  // namespace

StripPlan::Point StripPlan::to_pixel(std::size_t snapshot, double x_m, double y_m) const {
  const SnapshotView& v = snapshots.at(snapshot);
  return {v.origin_x_px + (x_m - v.x0_m) * scale_px_per_m, v.origin_y_px - (y_m - v.y0_m) * scale_px_per_m};
}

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

void render_figure(const std::vector<std::filesystem::path>& traces, const std::filesystem::path& png, const RenderOptions& options) {
  // Created first, so an unwritable output fails before the work.
  scenes::PendingFile out(png);
  const RenderedStrip strip = render_strip_image(traces, options);
  detail::write_png(out, strip.image);
  out.commit();
}

// ---------------------------------------------------------------------------------------------
// Video: one frame per 1/fps of playback, the camera following the body, piped to ffmpeg.

std::filesystem::path find_executable(const std::string& name) {
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? std::filesystem::path(name) : std::filesystem::path();
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const auto candidate = std::filesystem::path(dir) / name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

namespace {
std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

void render_video(const std::filesystem::path& trace, const std::filesystem::path& mp4, const VideoOptions& o) {
  if (o.width_px < 64 || o.width_px > 4096 || o.height_px < 64 || o.height_px > 4096)
    throw RenderError("video size must be in [64, 4096] px per side");
  if (!(o.fps > 0.0 && o.fps <= 240.0)) throw RenderError("--fps must be in (0, 240]");
  if (!(o.speed > 0.0)) throw RenderError("--speed must be > 0");
  if (o.supersample < 1 || o.supersample > 4) throw RenderError("--supersample must be in [1, 4]");
  const auto ffmpeg = find_executable(o.ffmpeg);
  if (ffmpeg.empty())
    throw RenderError("--video needs the '" + o.ffmpeg +
                      "' executable, which is not on PATH; install it (Debian: apt-get install ffmpeg) or render a PNG strip with --out");
  // yuv420p needs even sizes.
  const int W = o.width_px & ~1, H = o.height_px & ~1;

  TraceReader reader(trace);
  const PoseColumns poses(reader);
  const TraceHeader header = reader.header();
  double body_len = 0.0;
  for (const auto& l : header.links)
    if (l.kind == engine::LinkKind::Trunk) body_len += l.length_m;
  // The body takes about half the frame width; the grid, fixed in the world, shows the motion.
  const double scale = std::min(0.5 * W / body_len, 0.8 * (H - kCaption - kBottomStack) / (0.5 * body_len));
  const Palette& pal = palette_for(header.medium);

  scenes::PendingFile out(mp4);
  out.close();
  const std::string command = shell_quote(ffmpeg.string()) + " -loglevel error -y -f rawvideo -pixel_format rgb24 -video_size " +
                              std::to_string(W) + "x" + std::to_string(H) + " -framerate " + std::to_string(o.fps) +
                              " -i - -c:v libx264 -pix_fmt yuv420p -f mp4 " + shell_quote(out.temp_path().string());
  std::lock_guard<std::mutex> lock(render_mutex());
  FILE* pipe = ::popen(command.c_str(), "w");
  if (!pipe) throw RenderError("cannot start ffmpeg: " + std::string(std::strerror(errno)));
  struct PipeCloser {
    FILE*& p;
    ~PipeCloser() {
      if (p) ::pclose(p);
    }
  } closer{pipe};

  const int ss = o.supersample;
  GlContext gl(W * ss, H * ss);
  const Painter painter(ss, gl.height());
  const double frame_dt = o.speed / o.fps;
  double next_t = o.start_s;
  long frames = 0;
  double tol = 0.5 * header.sample_interval_s;
  while (reader.next_time_only()) {
    const double t = reader.time();
    if (t > o.end_s) break;
    if (t < next_t - tol) continue;
    reader.parse_row();
    const BodyFrame frame = poses.read(reader);
    if (!frame.finite()) break;
    next_t = o.start_s + (std::floor((t + tol - o.start_s) / frame_dt) + 1.0) * frame_dt;
    const BodyShape shape = make_shape(header, frame);
    SnapshotView v;
    v.t_s = t;
    v.x0_m = shape.centroid.x;
    v.y0_m = shape.centroid.y;
    v.origin_x_px = 0.5 * W;
    v.origin_y_px = kCaption + 0.5 * (H - kCaption - kBottomStack);
    painter.clear({1.0, 1.0, 1.0});
    painter.rect(0, kCaption, W, H - kCaption - kBottomStack, pal.background);
    draw_grid(painter, v, scale, 0.1, 0, W, kCaption, H - kBottomStack, pal.grid);
    draw_body(painter, shape, v, scale);
    glFinish();
    SurfacePtr surface = downsample_to_surface(gl, ss, W, H);
    {
      CairoPtr cr(cairo_create(surface.get()), &cairo_destroy);
      text(cr.get(), "t = " + format_seconds(t) + "   dotted lines every 100 mm", 12, 18, 13, Align::left);
      draw_scale_bar(cr.get(), W - kMarginRight, H - 14, scale, 0.1);
    }
    const Image img = surface_to_image(surface.get());
    if (std::fwrite(img.rgb.data(), 1, img.rgb.size(), pipe) != img.rgb.size()) throw RenderError("ffmpeg stopped reading frames");
    ++frames;
  }
  const int status = ::pclose(pipe);
  pipe = nullptr;
  if (frames == 0) throw RenderError(trace.string() + ": no frames in the chosen time window");
  if (status != 0) throw RenderError("ffmpeg failed (status " + std::to_string(status) + ") writing '" + mp4.string() + "'");
  out.commit();
}

}  // namespace animat::tools
