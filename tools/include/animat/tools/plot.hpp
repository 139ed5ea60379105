#pragma once
// Plots with cairo: PNG or SVG by the output's extension, with axes, ticks, tick labels, axis
// labels and a legend. Inputs are streamed; only the plotted columns are kept. See docs/rendering.md.
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace animat::tools {

// Bad options, or a bad speed/drive table or evolution log. An unwritable output throws
// scenes::OutputError, a bad trace scenes::TraceError.
struct PlotError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class TracePlot {
  activity,  // left and right MN output against time, one panel per chosen segment
  heatmap,   // MN output as a segment-by-time image, left and right side
  joints,    // trunk joint angles against time
  gait,      // gait diagram: each limb's stance phases (foot on the ground) against time
};

struct PlotOptions {
  int width_px = 900;
  int height_px = 0;  // 0: chosen by the kind of plot
  double start_s = 0.0;
  double end_s = std::numeric_limits<double>::infinity();
  std::vector<int> segments{10, 50, 90};  // activity: segments drawn (0 = most rostral)
  std::vector<int> joints;                // joints: joint numbers drawn; empty = all
  std::string title;                      // empty: derived from the input
};

void plot_trace(const std::filesystem::path& trace, TracePlot kind, const std::filesystem::path& out,
                const PlotOptions& options = {});
// Speed against drive level from a CSV (columns drive,speed_m_s[,series]) or JSON
// ([{"drive": d, "speed_m_s": v, "series": "name"}, ...]) file.
void plot_speed_vs_drive(const std::filesystem::path& table, const std::filesystem::path& out,
                         const PlotOptions& options = {});
// Speed against frequency along lines of constant wave length (one line per entry of waves_bl,
// body lengths), read from a drive.global × drive.extra sweep.csv by speed_along_wave (study.hpp).
// A wave no drive level reaches is left out; none at all is a PlotError.
void plot_speed_vs_frequency(const std::filesystem::path& sweep_csv, const std::vector<double>& waves_bl,
                             const std::filesystem::path& out, const PlotOptions& options = {});
// Fitness against generation from an evolution log: JSON lines with at least generation,
// best_fitness and mean_fitness.
void plot_fitness(const std::filesystem::path& log, const std::filesystem::path& out, const PlotOptions& options = {});
// Best fitness against generation of several runs in one panel, one line per (label, log) pair
// (e.g. every run of a stage); a PlotError when `logs` is empty.
void plot_fitness_runs(const std::vector<std::pair<std::string, std::filesystem::path>>& logs,
                       const std::filesystem::path& out, const PlotOptions& options = {});
// PNGs one above the other, left-aligned on white, into one PNG (a strip above its gait diagram).
void stack_png(const std::vector<std::filesystem::path>& inputs, const std::filesystem::path& out);

}  // namespace animat::tools
