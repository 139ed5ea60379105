#pragma once
// animat.Run: what one run of a scene leaves, in memory.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "animat/scenes/experiment.hpp"
#include "animat/scenes/scene.hpp"
#include "animat/scenes/trace.hpp"

namespace animat::python {

struct Run {
  scenes::Scene scene;  // as it ran (duration, backend and analysis window applied)
  scenes::TraceHeader header;
  std::vector<std::string> columns;  // trace.csv's
  std::vector<double> data;          // rows × columns, row-major
  std::size_t rows = 0;
  scenes::ExperimentResult result;
  nlohmann::ordered_json metrics;  // metrics.json's

  // trace.csv of the run (the rows `animat simulate` writes, printed as it prints them).
  void write_trace(const std::filesystem::path& path) const;
};

// Runs the scene as `animat simulate` does, keeping the trace rows in memory when `keep_trace`.
// Releases the GIL while it runs and polls Python's signals.
std::shared_ptr<Run> simulate(const scenes::Scene& scene, bool keep_trace);

}  // namespace animat::python
