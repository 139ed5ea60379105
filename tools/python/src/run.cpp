// animat.simulate, animat.compare, animat.sweep: one run with its metrics (metrics.json's) and
// its trace (trace.csv's columns) held in memory; ODE against the reference mechanics; a grid.
#include "bindings.hpp"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <limits>
#include <memory>

#include "animat/scenes/compare.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/metrics.hpp"
#include "animat/scenes/sweep.hpp"
#include "run.hpp"

namespace animat::python {

void Run::write_trace(const std::filesystem::path& path) const {
  scenes::TraceWriter writer(path, header, columns);
  const std::size_t width = columns.size();
  for (std::size_t r = 0; r < rows; ++r) writer.write_row(std::span<const double>(data).subspan(r * width, width));
  writer.commit();
}

// Steps between polls of Python's signal handlers: a few ms of the swimmer.
constexpr long long kSignalPollSteps = 4096;

std::shared_ptr<Run> simulate(const scenes::Scene& scene, bool keep_trace) {
  auto run = std::make_shared<Run>();
  scenes::Experiment exp(scene);
  run->scene = exp.scene();
  run->header = exp.trace_header();
  run->columns = exp.trace_columns();
  std::vector<double> row;
  const long long sps = exp.steps_per_sample();
  auto keep = [&] {
    exp.sample(row);
    run->data.insert(run->data.end(), row.begin(), row.end());
    ++run->rows;
  };
  {
    py::gil_scoped_release release;
    if (keep_trace) run->data.reserve(static_cast<std::size_t>(exp.total_steps() / sps + 1) * run->columns.size());
    exp.start();
    if (keep_trace) keep();
    // The rows Experiment::record writes into trace.csv: every sample_interval, never the state of
    // a step that diverged.
    for (;;) {
      const bool more = exp.advance();
      const bool diverged = exp.mechanics() && exp.mechanics()->status().diverged;
      if (keep_trace && !diverged && exp.step_index() % sps == 0) keep();
      if (!more) break;
      if (exp.step_index() % kSignalPollSteps == 0) check_python_signals();
    }
    run->result = exp.result();
    run->metrics = scenes::metrics_json(exp, run->result);
  }
  return run;
}

namespace {

// The points of a sweep as columns: each axis's values, then the summary of every point.
py::dict sweep_table(const std::vector<scenes::SweepAxis>& axes, const std::vector<scenes::SweepPoint>& points) {
  const auto n = static_cast<py::ssize_t>(points.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  py::dict table;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    py::array_t<double> v(n);
    for (py::ssize_t i = 0; i < n; ++i) v.mutable_at(i) = std::stod(points[static_cast<std::size_t>(i)].values[a]);
    table[py::str(axes[a].key)] = v;
  }
  auto column = [&](auto get) {
    py::array_t<double> v(n);
    for (py::ssize_t i = 0; i < n; ++i) v.mutable_at(i) = get(points[static_cast<std::size_t>(i)]);
    return v;
  };
  auto flag = [&](auto get) {
    py::array_t<bool> v(n);
    for (py::ssize_t i = 0; i < n; ++i) v.mutable_at(i) = get(points[static_cast<std::size_t>(i)]);
    return v;
  };
  auto opt = [nan](const std::optional<double>& x) { return x ? *x : nan; };
  using P = scenes::SweepPoint;
  table["oscillating"] = flag([](const P& p) { return p.oscillating; });
  table["frequency_hz"] = column([](const P& p) { return p.frequency_hz; });
  table["lr_phase"] = column([](const P& p) { return p.lr_phase; });
  table["phase_lag_per_segment"] = column([](const P& p) { return p.phase_lag_per_segment; });
  table["wavelength_body_lengths"] = column([&](const P& p) { return opt(p.wavelength_body_lengths); });
  table["speed_m_s"] = column([&](const P& p) { return opt(p.speed_m_s); });
  table["heading_change_rad"] = column([&](const P& p) { return opt(p.heading_change_rad); });
  table["diverged"] = flag([](const P& p) { return p.diverged; });
  return table;
}

// "KEY=V1,V2,..." from a list of values, or "KEY=START:STOP:STEP" given as text.
std::string axis_spec(const std::string& key, const py::handle& values) {
  if (py::isinstance<py::str>(values)) return key + "=" + values.cast<std::string>();
  std::string spec = key + "=";
  bool first = true;
  for (const auto& v : values.cast<py::sequence>()) {
    if (!first) spec.push_back(',');
    spec.append(py::isinstance<py::int_>(v) ? py::str(v).cast<std::string>() : ga::exact_text(v.cast<double>()));
    first = false;
  }
  return spec;
}

}  // namespace

void bind_run(py::module_& m) {
  py::class_<Run, std::shared_ptr<Run>>(m, "Run",
                                        "One run of a scene: metrics as metrics.json has them, the trace as "
                                        "trace.csv's columns (full doubles, not rounded). animat.simulate makes it.")
      .def_property_readonly("scene", [](const Run& r) { return r.scene; })
      .def_property_readonly(
          "metrics", [](const Run& r) { return to_python(r.metrics); },
          "metrics.json of the run as a dict (the same keys and the same doubles).")
      .def_property_readonly(
          "columns", [](const Run& r) { return r.columns; }, "trace.csv's column names.")
      .def_property_readonly(
          "data",
          [](const std::shared_ptr<Run>& r) {
            const auto w = static_cast<py::ssize_t>(r->columns.size());
            return readonly_view(r->data.data(), {static_cast<py::ssize_t>(r->rows), w},
                                 {w * static_cast<py::ssize_t>(sizeof(double)), sizeof(double)}, py::cast(r));
          },
          "The trace, one row per sample (every simulation.sample_interval_s), one column per name in columns.")
      .def_property_readonly("diverged", [](const Run& r) { return r.result.diverged; })
      .def_property_readonly("steps", [](const Run& r) { return r.result.steps; })
      .def_property_readonly(
          "links",
          [](const Run& r) {
            py::list out;
            for (const auto& l : r.header.links) {
              py::dict d;
              d["kind"] = engine::to_string(l.kind);
              d["length_m"] = l.length_m;
              d["width_m"] = l.width_m;
              out.append(d);
            }
            return out;
          },
          "The body's links, head first: kind, length_m, width_m (the trace header's).")
      .def("write_trace", &Run::write_trace, py::arg("path"),
           "Writes the trace as trace.csv (docs/trace-format.md), the file `animat simulate` writes.",
           py::call_guard<py::gil_scoped_release>());

  m.def(
      "_simulate",
      [](const scenes::Scene& scene, std::optional<double> duration, std::optional<std::string> backend,
         double max_steps, bool trace) { return simulate(run_scene(scene, duration, backend, max_steps), trace); },
      py::arg("scene"), py::arg("duration") = py::none(), py::arg("backend") = py::none(),
      py::arg("max_steps") = scenes::kDefaultMaxSteps, py::arg("trace") = true);

  m.def(
      "compare",
      [](const scenes::Scene& scene, std::optional<double> duration) {
        const scenes::Scene s = run_scene(scene, duration, std::nullopt, scenes::kDefaultMaxSteps);
        nlohmann::ordered_json j;
        {
          py::gil_scoped_release release;
          j = scenes::comparison_json(s, scenes::compare_backends(s));
        }
        return to_python(j);
      },
      py::arg("scene"), py::arg("duration") = py::none(),
      "A closed-loop scene on ODE and on the reference mechanics in lockstep: compare.json of `animat compare` "
      "as a dict. Raises SceneError for a neural-only scene.");

  m.def(
      "sweep",
      [](const scenes::Scene& scene, const py::dict& vary, int threads, double max_points) {
        if (threads < 1) throw py::value_error("threads must be >= 1, not " + std::to_string(threads));
        std::vector<scenes::SweepAxis> axes;
        for (const auto& [k, v] : vary)
          axes.push_back(scenes::parse_sweep_axis(axis_spec(k.cast<std::string>(), v), scene));
        if (axes.empty() || axes.size() > 2) throw py::value_error("vary takes one or two keys");
        scenes::check_sweep_size(axes, max_points, "max_points");
        std::vector<scenes::SweepPoint> points;
        {
          py::gil_scoped_release release;
          points = scenes::run_sweep(scene, axes, threads);
        }
        return sweep_table(axes, points);
      },
      py::arg("scene"), py::arg("vary"), py::arg("threads") = 1, py::arg("max_points") = scenes::kDefaultMaxSweepPoints,
      "One scene over a grid of one or two keys (vary={\"drive.global\": [0.2, 0.4]} or {\"drive.extra\": "
      "\"0:0.6:0.1\"}), on `threads` threads: a dict of numpy arrays, one per column of sweep.csv, one entry "
      "per point (first key outermost). Quantities a point lacks are NaN. The same whatever the thread count.");
}

}  // namespace animat::python
