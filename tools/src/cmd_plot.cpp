// animat plot: neural activity, joint angles, speed against drive or frequency, fitness against generation.
#include <iostream>

#include "animat/tools/plot.hpp"
#include "command.hpp"

namespace animat::tools {
namespace {

struct PlotArgs {
  std::string trace, log, speed_table, sweep, out, kind = "activity";
  std::vector<double> waves{1.0};
  std::vector<std::string> stack;
  PlotOptions options;
  double end_s = 0.0;
};

const RegisterCommand kPlot{{
    "plot",
    "Plot a trace (MN activity, heat map, joint angles), speed against drive or frequency, or fitness against "
    "generation (PNG or SVG)",
    [](CLI::App& sub) -> std::function<int()> {
      auto a = std::make_shared<PlotArgs>();
      auto* trace = sub.add_option("--trace", a->trace, "trace.csv to plot (with --kind)");
      auto* log = sub.add_option("--log", a->log, "evolution log (JSON lines: generation, best_fitness, mean_fitness)");
      auto* speed =
          sub.add_option("--speed-vs-drive", a->speed_table, "table of drive,speed_m_s[,series] (CSV) or a JSON array");
      auto* sweep =
          sub.add_option("--speed-vs-frequency", a->sweep,
                         "sweep.csv of animat sweep --vary drive.global=... --vary drive.extra=... (closed loop): "
                         "speed against frequency along constant wave lengths (--waves)");
      auto* stack = sub.add_option("--stack", a->stack, "PNGs to put one above the other into --out (repeatable)");
      trace->excludes(log)->excludes(speed)->excludes(sweep)->excludes(stack);
      log->excludes(speed)->excludes(sweep)->excludes(stack);
      speed->excludes(sweep)->excludes(stack);
      sweep->excludes(stack);
      sub.add_option("--waves", a->waves,
                     "with --speed-vs-frequency: wave lengths in body lengths, e.g. 0.8,1,1.2 (default 1)")
          ->delimiter(',');
      sub.add_option("--kind", a->kind,
                     "with --trace: activity (MN output of chosen segments), heatmap (segment x time), joints, gait "
                     "(stance phases)")
          ->check(CLI::IsMember({"activity", "heatmap", "joints", "gait"}));
      sub.add_option("--out", a->out, "output file; .png or .svg")->required()->check(non_empty_path());
      sub.add_option("--segments", a->options.segments, "activity: segments to draw, e.g. 10,50,90 (0 = head)")
          ->delimiter(',')
          ->transform(decimal_integer<int>());
      sub.add_option("--joints", a->options.joints, "joints: joint numbers to draw, e.g. 0,4,8 (default all)")
          ->delimiter(',')
          ->transform(decimal_integer<int>());
      sub.add_option("--start", a->options.start_s, "first time plotted, s (default 0)");
      sub.add_option("--end", a->end_s, "last time plotted, s (default: end of the trace)");
      add_integer_option(sub, "--width", a->options.width_px, "width, px (default 900)");
      add_integer_option(sub, "--height", a->options.height_px, "height, px (default: by kind)");
      sub.add_option("--title", a->options.title, "title (default: from the input)");
      return [a, &sub]() {
        if (sub.count("--end") > 0) a->options.end_s = a->end_s;
        if (!a->trace.empty()) {
          const TracePlot kind = a->kind == "heatmap"  ? TracePlot::heatmap
                                 : a->kind == "joints" ? TracePlot::joints
                                 : a->kind == "gait"   ? TracePlot::gait
                                                       : TracePlot::activity;
          plot_trace(a->trace, kind, a->out, a->options);
        } else if (!a->stack.empty()) {
          stack_png({a->stack.begin(), a->stack.end()}, a->out);
        } else if (!a->log.empty()) {
          plot_fitness(a->log, a->out, a->options);
        } else if (!a->speed_table.empty()) {
          plot_speed_vs_drive(a->speed_table, a->out, a->options);
        } else if (!a->sweep.empty()) {
          plot_speed_vs_frequency(a->sweep, a->waves, a->out, a->options);
        } else {
          throw UserError(
              "give one input: --trace FILE (with --kind), --log FILE, --speed-vs-drive FILE, --speed-vs-frequency "
              "FILE or --stack PNG...");
        }
        std::cout << "wrote " << a->out << "\n";
        return 0;
      };
    },
}};

}  // namespace
}  // namespace animat::tools
