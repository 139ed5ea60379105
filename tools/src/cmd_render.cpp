// animat render: snapshot strips (PNG) and videos (MP4 through ffmpeg) of traces, or the strip of
// an evolved controller (--genome) run first.
#include <iostream>

#include "animat/scenes/text.hpp"
#include "animat/scenes/trace.hpp"
#include "animat/tools/render.hpp"
#include "command.hpp"
#include "scene_options.hpp"
#include "swim_strip.hpp"

namespace animat::tools {
namespace {

// A time given on the command line: seconds (SI, the default unit) or with a unit suffix, "0.2",
// "0.2s", "200ms". Throws UserError naming the option.
double parse_time(const std::string& option, const std::string& text) {
  std::string number = text;
  double scale = 1.0;
  if (number.size() > 2 && number.compare(number.size() - 2, 2, "ms") == 0) {
    number.resize(number.size() - 2);
    scale = 1e-3;
  } else if (number.size() > 1 && number.back() == 's') {
    number.pop_back();
  }
  const auto v = scenes::text::parse_finite_number(number);
  if (!v || *v <= 0.0)
    throw UserError(option + " " + text + ": must be a positive time in s (e.g. 0.2) or with a unit (200ms, 0.2s)");
  return *v * scale;
}

struct RenderArgs {
  std::string every;
  std::vector<std::string> traces;
  std::string out;
  std::string video;
  std::string layout = "stack";
  RenderOptions strip;
  VideoOptions movie;
  bool end_given = false;
  double end_s = 0.0;
  SceneOptions scene;  // --genome [--scene] [--set]: run the controller, then draw it
};

const RegisterCommand kRender{{
    "render",
    "Draw a trace as a strip of snapshots (PNG) like the paper's figures, or as a video",
    [](CLI::App& sub) -> std::function<int()> {
      auto args = std::make_shared<RenderArgs>();
      sub.add_option("--trace", args->traces,
                     "trace.csv to draw; give two (e.g. walk then swim) for a combined figure, first on top")
          ->take_all();
      add_scene_options(
          sub, args->scene,
          "with --genome: the scene to run the evolved controller on (default: the one it was evolved on)",
          "with --genome: override a scene key, e.g. --set drive.global=0.6 (repeatable)", {.scene_required = false});
      sub.add_option("--out", args->out, "PNG file to write (written to a temporary file, then renamed)")
          ->check(non_empty_path());
      sub.add_option("--video", args->video, "MP4 file to write by piping frames to ffmpeg (must be on PATH)")
          ->check(non_empty_path());
      sub.add_option("--every", args->every,
                     "simulated time between snapshots: seconds (0.2) or with a unit (200ms, 0.2s); "
                     "default: spread --frames evenly")
          ->type_name("TIME");
      add_integer_option(sub, "--frames", args->strip.frames,
                         "number of snapshots (default: as many as --every gives, else 8 or more at a round interval)");
      sub.add_option("--start", args->strip.start_s, "time of the first snapshot or video frame, s (default 0)");
      sub.add_option("--end", args->end_s, "last time considered, s (default: end of the trace)");
      sub.add_option("--layout", args->layout,
                     "stack: snapshots one above the other on a shared world x axis; row: side by side")
          ->check(CLI::IsMember({"stack", "row"}));
      add_integer_option(sub, "--width", args->strip.width_px, "image width, px (default 1200; video 960)");
      add_integer_option(sub, "--height", args->strip.height_px,
                         "image height, px (default: as the layout needs; video 540)");
      add_integer_option(sub, "--supersample", args->strip.supersample, "anti-aliasing factor 1-4 (default 3)");
      sub.add_option("--fps", args->movie.fps, "video frames per second (default 25)");
      sub.add_option("--speed", args->movie.speed, "video: simulated seconds per second of playback (default 1)");
      sub.add_option(
             "--max-video-frames", args->movie.max_frames,
             "video: refuse more frames than this (the time window x fps / speed; default 90000, an hour at 25 fps)")
          ->type_name("N");
      return [args, &sub]() {
        if (args->out.empty() && args->video.empty()) throw UserError("give --out FILE.png and/or --video FILE.mp4");
        args->strip.layout = args->layout == "row" ? StripLayout::row : StripLayout::stack;
        if (sub.count("--end") > 0) args->strip.end_s = args->end_s;
        const bool genome = !args->scene.genome.empty();
        if (genome == !args->traces.empty())
          throw UserError(genome ? "give --trace or --genome, not both"
                                 : "give --trace FILE.csv (or --genome best.json)");
        if (!genome && (!args->scene.scene.empty() || !args->scene.sets.empty() || !args->scene.backend.empty() ||
                        args->scene.duration_s))
          throw UserError("--scene, --set, --backend and --duration go with --genome (a trace is drawn as it is)");
        if (genome) {
          if (args->out.empty() || !args->video.empty() || !args->every.empty())
            throw UserError(
                "--genome draws a strip to --out FILE.png (for --video or --every, run animat simulate "
                "--genome, then animat render --trace)");
          render_scene_strip(load_scene(args->scene), args->out, args->strip);
          std::cout << "wrote " << args->out << "\n";
          return 0;
        }
        std::vector<std::filesystem::path> traces(args->traces.begin(), args->traces.end());
        if (!args->every.empty()) {
          args->strip.every_s = parse_time("--every", args->every);
          // An interval longer than the trace draws a single snapshot: almost always a unit slip.
          const scenes::TraceTimeSpan span = scenes::scan_time_span(traces.front());
          if (args->strip.every_s > span.last_s - span.first_s)
            throw UserError("--every " + args->every + " is longer than the trace (" + std::to_string(span.first_s) +
                            " to " + std::to_string(span.last_s) + " s); the unit is s unless given, e.g. 200ms");
        }
        if (!args->out.empty()) {
          render_figure(traces, args->out, args->strip);
          std::cout << "wrote " << args->out << "\n";
        }
        if (!args->video.empty()) {
          if (traces.size() != 1) throw UserError("--video draws one trace; got " + std::to_string(traces.size()));
          VideoOptions v = args->movie;
          if (sub.count("--width") > 0) v.width_px = args->strip.width_px;
          if (sub.count("--height") > 0) v.height_px = args->strip.height_px;
          if (sub.count("--supersample") > 0) v.supersample = args->strip.supersample;
          v.start_s = args->strip.start_s;
          v.end_s = args->strip.end_s;
          render_video(traces.front(), args->video, v);
          std::cout << "wrote " << args->video << "\n";
        }
        return 0;
      };
    },
}};

}  // namespace
}  // namespace animat::tools
