#pragma once
// The strip renderer's parts (private to animat_render), one concern per file:
//   body_geometry.cpp  a trace frame as a body outline, limbs and feet in world coordinates
//   strip_frames.cpp   options, and the snapshots picked while streaming a trace
//   strip_layout.cpp   sections, scale and where each snapshot lands in the image
//   strip_draw.cpp     the GL drawing of bodies, grid and medium (Painter, gl_context.hpp)
//   strip_text.cpp     captions, time labels and scale bar with cairo
//   strip.cpp          render_strip_image / render_strip / render_figure
//   video.cpp          render_video through ffmpeg
// Traces are read only through scenes/trace.hpp.
#include <filesystem>
#include <string>
#include <vector>

#include "animat/engine/geometry.hpp"
#include "animat/scenes/trace.hpp"
#include "animat/tools/render.hpp"
#include "cairo_common.hpp"

namespace animat::tools::detail {

using engine::Vec2;

inline constexpr double kPi = 3.14159265358979323846;

// A restrained, print-like palette: pale medium, near-black body, one accent colour for feet.
struct Palette {
  Colour background, grid;
};
inline constexpr Palette kWater{colour(strip_colours::water), colour(strip_colours::water_grid)};
inline constexpr Palette kGround{colour(strip_colours::ground), colour(strip_colours::ground_grid)};
inline constexpr Palette kPlain{colour(strip_colours::plain), colour(strip_colours::plain_grid)};
inline constexpr Colour kBodyFill = colour(strip_colours::body);
inline constexpr Colour kBodyOutline = colour(strip_colours::outline);
inline constexpr Colour kLimb = colour(strip_colours::limb);
inline constexpr Colour kFoot = colour(strip_colours::foot);
inline constexpr Colour kText{0.0, 0.0, 0.0};
inline constexpr Colour kCellFrame = colour(strip_colours::cell_frame);

inline const Palette& palette_for(const std::string& medium) {
  if (medium == "water") return kWater;
  if (medium == "ground") return kGround;
  return kPlain;
}

// Sizes in final pixels unless the name says metres.
inline constexpr double kOutlinePx = 1.1;       // body outline thickness
inline constexpr double kLimbPx = 2.0;          // limb segment thickness
inline constexpr double kFootRadius_m = 0.005;  // m, foot circle radius (5 mm) in world units ...
inline constexpr double kFootMinPx = 3.0;       // ... but never smaller than this
inline constexpr double kFootRingPx = 1.4;      // ring thickness of a swing foot
inline constexpr double kGridDotPx = 1.2;
inline constexpr double kGridPeriodPx = 4.0;
inline constexpr double kPadX_m = 0.015;  // m, world margin around the bodies
inline constexpr double kPadY_m = 0.010;  // m
inline constexpr int kMarginRight = 14;
inline constexpr int kCaption = 26;
inline constexpr int kBottomStack = 34;
inline constexpr int kBottomRow = 52;
inline constexpr int kMarginLeftStack = 62;
inline constexpr int kMarginLeftRow = 14;
inline constexpr int kCellGap = 6;
inline constexpr double kMaxSupersampledPixels = 25e6;

// ---------------------------------------------------------------------------------------------
// Body geometry in world coordinates (body_geometry.cpp).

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

BodyShape make_shape(const scenes::TraceHeader& header, const scenes::BodyFrame& frame);

// ---------------------------------------------------------------------------------------------
// Snapshots of one trace (strip_frames.cpp) and their place in the figure (strip_layout.cpp).

struct Section {
  std::filesystem::path trace;
  scenes::TraceHeader header;
  std::vector<scenes::BodyFrame> frames;
  std::vector<BodyShape> shapes;
  double every_s = 0.0;       // as asked; 0 when frames were spread evenly
  double diverged_at = -1.0;  // s, first non-finite pose (snapshots stop there), -1 if none
  // Layout (final pixels).
  int top = 0, height = 0, margin_left = 0, margin_bottom = 0;
  std::size_t first_view = 0;
};

void check_options(const RenderOptions& o);
Section load_section(const std::filesystem::path& path, const RenderOptions& o);
StripPlan plan_sections(std::vector<Section>& sections, const RenderOptions& o);

// ---------------------------------------------------------------------------------------------
// Drawing (strip_draw.cpp with GL, strip_text.cpp with cairo).

class Painter;
void draw_body(const Painter& p, const BodyShape& b, const SnapshotView& v, double scale);
void draw_grid(const Painter& p, const SnapshotView& v, double scale, double spacing, double x_left, double x_right,
               double y_top, double y_bottom, Colour col);
void draw_sections_gl(const std::vector<Section>& sections, const StripPlan& plan, const RenderOptions& o,
                      const Painter& p);

void text(cairo_t* cr, const std::string& s, double x, double y, double size, Align align, Colour c = kText);
std::string format_seconds(double t);
void draw_scale_bar(cairo_t* cr, double x_right, double y, double scale, double bar_m);
void draw_sections_text(cairo_t* cr, const std::vector<Section>& sections, const StripPlan& plan,
                        const RenderOptions& o);

}  // namespace animat::tools::detail
