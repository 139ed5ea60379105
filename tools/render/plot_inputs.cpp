// The inputs of the table plots, parsed and checked: a speed/drive table (CSV with a header
// naming drive, speed_m_s and optionally series; or a JSON array of objects) and an evolution
// log (JSON lines with generation, best_fitness and mean_fitness).
#include "plot_inputs.hpp"

#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "animat/scenes/io/read_file.hpp"
#include "animat/scenes/text.hpp"

namespace animat::tools::detail {
namespace {
namespace text = animat::scenes::text;

// A speed table has a row per drive level and series, an evolution log a line per generation (a
// few hundred bytes each): 256 MiB is a million generations with room to spare.
constexpr std::uintmax_t kMaxTableBytes = 256u << 20;

std::string read_text(const std::filesystem::path& p, const char* what) {
  try {
    return scenes::io::read_file(p, kMaxTableBytes, what);
  } catch (const scenes::io::ReadError& e) {
    throw PlotError(e.what());
  }
}

}  // namespace

std::vector<Series> read_speed_table(const std::filesystem::path& table) {
  const std::string text = read_text(table, "speed/drive table");
  std::map<std::string, Series> by_series;
  std::vector<std::string> order;
  auto add = [&](const std::string& name, double d, double v) {
    if (!by_series.count(name)) {
      order.push_back(name);
      by_series[name].label = name;
    }
    by_series[name].x.push_back(d);
    by_series[name].y.push_back(v);
  };
  std::string ext = table.extension().string();
  if (ext == ".json") {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      throw PlotError(table.string() + ": malformed JSON: " + e.what());
    }
    if (!j.is_array())
      throw PlotError(table.string() + ": expected a JSON array of {\"drive\": d, \"speed_m_s\": v} objects");
    for (std::size_t i = 0; i < j.size(); ++i) {
      const auto& e = j[i];
      const std::string where = table.string() + ": entry " + std::to_string(i);
      if (!e.is_object()) throw PlotError(where + ": expected an object");
      for (const char* key : {"drive", "speed_m_s"})
        if (!e.contains(key) || !e[key].is_number())
          throw PlotError(where + ": missing or non-numeric key '" + key + "'");
      std::string name = "speed";
      if (e.contains("series")) {
        if (!e["series"].is_string()) throw PlotError(where + ": key 'series' must be a string");
        name = e["series"].get<std::string>();
      }
      add(name, e["drive"].get<double>(), e["speed_m_s"].get<double>());
    }
  } else {
    std::stringstream in(text);
    std::string line;
    int line_no = 0;
    int drive_col = -1, speed_col = -1, series_col = -1;
    std::size_t ncols = 0;
    while (std::getline(in, line)) {
      ++line_no;
      line = std::string(text::trim(line));
      if (line.empty() || line[0] == '#') continue;
      std::vector<std::string> f;
      for (const auto field : text::split(line, ',')) f.emplace_back(text::trim(field));
      if (drive_col < 0) {
        for (std::size_t i = 0; i < f.size(); ++i) {
          if (f[i] == "drive") drive_col = static_cast<int>(i);
          if (f[i] == "speed_m_s") speed_col = static_cast<int>(i);
          if (f[i] == "series") series_col = static_cast<int>(i);
        }
        if (drive_col < 0 || speed_col < 0)
          throw PlotError(
              table.string() + ":" + std::to_string(line_no) +
              ": the header must name the columns 'drive' and 'speed_m_s' (and optionally 'series'), found '" + line +
              "'");
        ncols = f.size();
        continue;
      }
      const std::string where = table.string() + ":" + std::to_string(line_no);
      if (f.size() != ncols)
        throw PlotError(where + ": expected " + std::to_string(ncols) + " columns, found " + std::to_string(f.size()));
      const auto d = text::parse_finite_number(f[static_cast<std::size_t>(drive_col)]);
      if (!d)
        throw PlotError(where + ": column 'drive': malformed number '" + f[static_cast<std::size_t>(drive_col)] + "'");
      const auto v = text::parse_finite_number(f[static_cast<std::size_t>(speed_col)]);
      if (!v)
        throw PlotError(where + ": column 'speed_m_s': malformed number '" + f[static_cast<std::size_t>(speed_col)] +
                        "'");
      add(series_col >= 0 ? f[static_cast<std::size_t>(series_col)] : "speed", *d, *v);
    }
    if (drive_col < 0) throw PlotError(table.string() + ": empty table (expected a header 'drive,speed_m_s')");
  }
  if (order.empty()) throw PlotError(table.string() + ": no (drive, speed) pairs");
  std::vector<Series> series;
  for (const auto& name : order) series.push_back(by_series[name]);
  return series;
}

void read_fitness_log(const std::filesystem::path& log, Series& best, Series& mean) {
  const std::string text = read_text(log, "evolution log");
  std::stringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (text::trim(line).empty()) continue;
    const std::string where = log.string() + ":" + std::to_string(line_no);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::parse_error& e) {
      throw PlotError(where + ": malformed JSON: " + e.what());
    }
    if (!j.is_object()) throw PlotError(where + ": expected one JSON object per line");
    for (const char* key : {"generation", "best_fitness", "mean_fitness"})
      if (!j.contains(key) || !j[key].is_number())
        throw PlotError(where + ": missing or non-numeric key '" + key +
                        "' (each line needs generation, best_fitness, mean_fitness)");
    const double g = j["generation"].get<double>();
    best.x.push_back(g);
    best.y.push_back(j["best_fitness"].get<double>());
    mean.x.push_back(g);
    mean.y.push_back(j["mean_fitness"].get<double>());
  }
  if (best.x.empty()) throw PlotError(log.string() + ": no generations in the log");
}

}  // namespace animat::tools::detail
