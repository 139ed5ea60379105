// Video: one frame per 1/fps of playback, the camera following the body, piped to ffmpeg.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "animat/scenes/output.hpp"
#include "gl_context.hpp"

namespace animat::tools {
using namespace detail;

std::filesystem::path find_executable(const std::string& name) {
  if (name.find('/') != std::string::npos)
    return ::access(name.c_str(), X_OK) == 0 ? std::filesystem::path(name) : std::filesystem::path();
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
  if (!(o.max_frames >= 1.0)) throw RenderError("--max-video-frames must be >= 1");
  const double frame_dt = o.speed / o.fps;
  {
    // The frame count from the time window, as a double (it may exceed any integer), before any work.
    const scenes::TraceTimeSpan span = scenes::scan_time_span(trace);
    const double first = std::max(o.start_s, span.first_s), last = std::min(o.end_s, span.last_s);
    const double frames = last >= first ? std::floor((last - first) / frame_dt) + 1.0 : 0.0;
    if (frames > o.max_frames) {
      char msg[400];
      std::snprintf(msg, sizeof msg,
                    "%s: %.0f s of trace at --speed %g and --fps %g is %.6g video frames, more than the %.6g allowed "
                    "(raise --speed, lower --fps, narrow --start/--end, or raise --max-video-frames)",
                    trace.c_str(), last - first, o.speed, o.fps, frames, o.max_frames);
      throw RenderError(msg);
    }
  }
  const auto ffmpeg = find_executable(o.ffmpeg);
  if (ffmpeg.empty())
    throw RenderError("--video needs the '" + o.ffmpeg +
                      "' executable, which is not on PATH; install it (Debian: apt-get install ffmpeg) or render a PNG "
                      "strip with --out");
  // yuv420p needs even sizes.
  const int W = o.width_px & ~1, H = o.height_px & ~1;

  scenes::TraceReader reader(trace);
  const scenes::PoseColumns poses(reader);
  const scenes::TraceHeader header = reader.header();
  double body_len = 0.0;
  for (const auto& l : header.links)
    if (l.kind == engine::LinkKind::Trunk) body_len += l.length_m;
  // The body takes about half the frame width; the grid, fixed in the world, shows the motion.
  const double scale = std::min(0.5 * W / body_len, 0.8 * (H - kCaption - kBottomStack) / (0.5 * body_len));
  const Palette& pal = palette_for(header.medium);

  scenes::PendingFile out(mp4);
  out.close();
  const std::string command = shell_quote(ffmpeg.string()) +
                              " -loglevel error -y -f rawvideo -pixel_format rgb24 -video_size " + std::to_string(W) +
                              "x" + std::to_string(H) + " -framerate " + std::to_string(o.fps) +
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
  double next_t = o.start_s;
  long frames = 0;
  double tol = 0.5 * header.sample_interval_s;
  while (reader.next_time_only()) {
    const double t = reader.time();
    if (t > o.end_s) break;
    if (t < next_t - tol) continue;
    reader.parse_row();
    const scenes::BodyFrame frame = poses.read(reader);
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
    if (std::fwrite(img.rgb.data(), 1, img.rgb.size(), pipe) != img.rgb.size())
      throw RenderError("ffmpeg stopped reading frames");
    ++frames;
  }
  const int status = ::pclose(pipe);
  pipe = nullptr;
  if (frames == 0) throw RenderError(trace.string() + ": no frames in the chosen time window");
  if (status != 0)
    throw RenderError("ffmpeg failed (status " + std::to_string(status) + ") writing '" + mp4.string() + "'");
  out.commit();
}

}  // namespace animat::tools
