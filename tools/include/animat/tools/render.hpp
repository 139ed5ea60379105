#pragma once
// Off-screen rendering of traces (OSMesa, software GL: no display, no GPU) into PNG strips like the
// paper's figures, and videos through ffmpeg. See docs/rendering.md.
//
// Threads: OSMesa contexts are not safe to share, so every entry point here takes one process-wide
// lock; calls from several threads are serialised, never concurrent. Rendering reads finished
// traces and never runs inside an evaluation loop.
#include <cstdint>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace animat::tools {

// Bad options, or a GL/ffmpeg failure. Trace problems throw scenes::TraceError and an unwritable
// output scenes::OutputError (both std::runtime_error, messages naming the file).
struct RenderError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class StripLayout { stack, row };

// The strip's colours (8-bit sRGB), public so tests and figure captions can name them.
struct Rgb8 {
  std::uint8_t r, g, b;
};
namespace strip_colours {
inline constexpr Rgb8 water{224, 236, 244};  // background of a water trace
inline constexpr Rgb8 water_grid{107, 135, 163};
inline constexpr Rgb8 ground{239, 232, 214};  // background of a ground trace
inline constexpr Rgb8 ground_grid{140, 122, 92};
inline constexpr Rgb8 plain{255, 255, 255};  // medium not given
inline constexpr Rgb8 plain_grid{140, 140, 140};
inline constexpr Rgb8 body{41, 43, 48};  // trunk fill
inline constexpr Rgb8 outline{0, 0, 0};  // trunk outline
inline constexpr Rgb8 limb{20, 20, 20};
inline constexpr Rgb8 foot{184, 28, 28};  // stance: filled disc; swing: ring
inline constexpr Rgb8 cell_frame{153, 153, 153};
}  // namespace strip_colours

struct RenderOptions {
  int width_px = 1200;
  int height_px = 0;     // 0: as tall as the layout needs at the scale that fills the width
  double every_s = 0.0;  // s between snapshots; 0: spread `frames` evenly over [start_s, end]
  int frames = 0;  // number of snapshots; 0: as many as `every_s` gives, or 8+ at a round interval (at most kMaxFrames)
  double start_s = 0.0;                                    // s, first snapshot time (skip the settling transient)
  double end_s = std::numeric_limits<double>::infinity();  // s, last time considered
  StripLayout layout = StripLayout::stack;
  int supersample = 3;            // anti-aliasing: GL draws at this multiple, then a box filter downsizes
  double grid_spacing_m = 0.100;  // m, dotted world grid (the paper's 100 mm)
  double scale_bar_m = 0.100;     // m, scale bar length (100 mm)
  static constexpr int kMaxFrames = 200;
  static constexpr int kMaxPixels = 8000;  // per side
};

// An RGB image, rows from the top, 3 bytes per pixel.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
  struct Rgb {
    int r, g, b;
  };
  Rgb at(int x, int y) const {
    const auto i = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x));
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

// Where world points of each snapshot land in the image: px = origin_x + (x - x0)·scale,
// py = origin_y - (y - y0)·scale (image rows grow downwards, world y to the left of travel).
struct SnapshotView {
  double t_s = 0.0;
  double x0_m = 0.0, y0_m = 0.0;
  double origin_x_px = 0.0, origin_y_px = 0.0;
  double clip_x_px = 0.0, clip_y_px = 0.0, clip_w_px = 0.0, clip_h_px = 0.0;
};
struct StripPlan {
  int width_px = 0;
  int height_px = 0;
  double scale_px_per_m = 0.0;
  std::vector<SnapshotView> snapshots;  // across all sections, top section first
  struct Point {
    double x, y;
  };
  Point to_pixel(std::size_t snapshot, double x_m, double y_m) const;
};

struct RenderedStrip {
  Image image;
  StripPlan plan;
};

// Renders one strip (one trace) or a combined figure (several traces, one strip each, the first
// on top: e.g. walking above swimming) to memory.
RenderedStrip render_strip_image(const std::vector<std::filesystem::path>& traces, const RenderOptions& options);

// Renders and writes a PNG (temporary file, then rename: an existing file is never half-written).
// The library entry point for `animat simulate --render` (DIR/strip.png) and `animat render`.
void render_strip(const std::filesystem::path& trace, const std::filesystem::path& png,
                  const RenderOptions& options = {});
void render_figure(const std::vector<std::filesystem::path>& traces, const std::filesystem::path& png,
                   const RenderOptions& options = {});

struct VideoOptions {
  int width_px = 960;
  int height_px = 540;
  double fps = 25.0;   // video frames per second of playback
  double speed = 1.0;  // simulated seconds per second of playback
  double start_s = 0.0;
  double end_s = std::numeric_limits<double>::infinity();
  int supersample = 2;
  std::string ffmpeg = "ffmpeg";  // executable, looked up on PATH unless it contains '/'
  // Bound on the frames of one video (the time window / (speed / fps)), checked before ffmpeg
  // starts; the default is an hour at 25 fps. --max-video-frames raises it.
  static constexpr double kDefaultMaxFrames = 90000;
  double max_frames = kDefaultMaxFrames;
};
// Streams frames (camera following the body, grid fixed in the world) into ffmpeg writing an
// MP4. Throws RenderError with a clear message when ffmpeg is not installed.
void render_video(const std::filesystem::path& trace, const std::filesystem::path& mp4,
                  const VideoOptions& options = {});
// The ffmpeg executable found on PATH, or empty.
std::filesystem::path find_executable(const std::string& name);

// PNG I/O (libpng). write_png goes through a temporary file and a rename.
void write_png(const std::filesystem::path& path, const Image& image);
Image read_png(const std::filesystem::path& path);

}  // namespace animat::tools
