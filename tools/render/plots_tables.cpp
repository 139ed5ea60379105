// The plots of tables: speed against drive or frequency and fitness against generation (inputs read by
// plot_inputs.cpp); and PNGs stacked into one figure.
#include <algorithm>
#include <sstream>

#include "animat/tools/study.hpp"

#include "plot_inputs.hpp"
#include "plot_parts.hpp"

namespace animat::tools {
using namespace detail;

void plot_speed_vs_drive(const std::filesystem::path& table, const std::filesystem::path& out,
                         const PlotOptions& options) {
  check_plot_options(options);
  const std::vector<Series> table_series = read_speed_table(table);
  std::vector<Series> series;
  for (std::size_t i = 0; i < table_series.size(); ++i) {
    const Series& s = table_series[i];
    // Sorted by drive, so the connecting line reads as a curve.
    std::vector<std::size_t> idx(s.x.size());
    for (std::size_t k = 0; k < idx.size(); ++k) idx[k] = k;
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return s.x[a] < s.x[b]; });
    Series sorted = s;
    for (std::size_t k = 0; k < idx.size(); ++k) {
      sorted.x[k] = s.x[idx[k]];
      sorted.y[k] = s.y[idx[k]];
    }
    sorted.colour = categorical()[i % categorical().size()];
    sorted.markers = true;
    series.push_back(std::move(sorted));
  }
  line_plot(out, options, "Speed against drive (" + table.filename().string() + ")", "drive (tonic excitation)",
            "speed (m/s)", series, true);
}

void plot_speed_vs_frequency(const std::filesystem::path& sweep_csv, const std::vector<double>& waves_bl,
                             const std::filesystem::path& out, const PlotOptions& options) {
  check_plot_options(options);
  if (waves_bl.empty()) throw PlotError("speed against frequency: give at least one wave length");
  std::vector<Series> series;
  for (double w : waves_bl) {
    std::vector<WavePoint> pts;
    try {
      pts = speed_along_wave(sweep_csv, w);
    } catch (const StudyError& e) {
      throw PlotError(e.what());
    }
    if (pts.empty()) continue;
    Series s;
    std::ostringstream label;
    label << "wave " << w << " body lengths";
    s.label = label.str();
    s.markers = true;
    s.colour = categorical()[series.size() % categorical().size()];
    for (const WavePoint& p : pts) {
      s.x.push_back(p.frequency_hz);
      s.y.push_back(p.speed_m_s);
    }
    series.push_back(std::move(s));
  }
  if (series.empty())
    throw PlotError(sweep_csv.string() + ": no drive level reaches any of the wave lengths asked for");
  line_plot(out, options,
            "Speed against frequency at constant wave length (" + sweep_csv.parent_path().filename().string() + ")",
            "frequency (Hz)", "speed (m/s)", series, true);
}

void plot_fitness(const std::filesystem::path& log, const std::filesystem::path& out, const PlotOptions& options) {
  check_plot_options(options);
  Series best, mean;
  best.label = "best fitness";
  best.colour = kBlue;
  mean.label = "mean fitness";
  mean.colour = kOrange;
  mean.dashed = true;
  read_fitness_log(log, best, mean);
  best.markers = best.x.size() <= 60;
  std::vector<Series> series{best, mean};
  line_plot(out, options, "Fitness during evolution (" + log.filename().string() + ")", "generation", "fitness", series,
            true);
}

void plot_fitness_runs(const std::vector<std::pair<std::string, std::filesystem::path>>& logs,
                       const std::filesystem::path& out, const PlotOptions& options) {
  check_plot_options(options);
  if (logs.empty()) throw PlotError("fitness of runs: give at least one evolution log");
  std::vector<Series> series;
  for (const auto& [label, log] : logs) {
    Series best, mean;
    read_fitness_log(log, best, mean);
    best.label = label;
    best.colour = categorical()[series.size() % categorical().size()];
    best.markers = best.x.size() <= 30;
    series.push_back(std::move(best));
  }
  line_plot(out, options, "Best fitness during evolution", "generation", "best fitness", series, true);
}

}  // namespace animat::tools

namespace animat::tools {

void stack_png(const std::vector<std::filesystem::path>& inputs, const std::filesystem::path& out) {
  if (inputs.empty()) throw PlotError("--stack needs at least one PNG");
  std::vector<std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>> parts;
  int width = 0, height = 0;
  for (const auto& in : inputs) {
    parts.emplace_back(cairo_image_surface_create_from_png(in.string().c_str()), &cairo_surface_destroy);
    if (cairo_surface_status(parts.back().get()) != CAIRO_STATUS_SUCCESS)
      throw PlotError("--stack: cannot read '" + in.string() +
                      "' as a PNG: " + cairo_status_to_string(cairo_surface_status(parts.back().get())));
    width = std::max(width, cairo_image_surface_get_width(parts.back().get()));
    height += cairo_image_surface_get_height(parts.back().get());
  }
  Canvas cv(out, width, height);
  cairo_t* cr = cv.cr();
  double y = 0;
  for (const auto& p : parts) {
    cairo_set_source_surface(cr, p.get(), 0, y);
    cairo_paint(cr);
    y += cairo_image_surface_get_height(p.get());
  }
  cv.finish();
}

}  // namespace animat::tools
