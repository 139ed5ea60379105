// Rendering speed: the target is a 20-snapshot 1200x400 strip rendered and written as a
// PNG in under 0.5 s on one core.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include "animat/scenes/trace.hpp"
#include "animat/tools/plot.hpp"
#include "animat/tools/render.hpp"
#include "synthetic_trace.hpp"

namespace {
using namespace animat::tools;

// A 4 s swimming trace (801 rows, 100 segments) written once per process.
const std::filesystem::path& bench_trace() {
  static const std::filesystem::path path = [] {
    const auto dir = std::filesystem::temp_directory_path() / ("animat-bench-render-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    animat::test::SyntheticTraceSpec spec;
    spec.duration_s = 4.0;
    const auto p = dir / "trace.csv";
    animat::test::write_synthetic_trace(p, spec);
    return p;
  }();
  return path;
}

void BM_RenderStrip20Frames1200x400(benchmark::State& state) {
  RenderOptions o;
  o.width_px = 1200;
  o.height_px = 400;
  o.frames = 20;
  o.layout = state.range(0) == 0 ? StripLayout::stack : StripLayout::row;
  const auto out = bench_trace().parent_path() / "strip.png";
  for (auto _ : state) render_strip(bench_trace(), out, o);
  state.SetLabel(state.range(0) == 0 ? "stack, render + PNG write" : "row, render + PNG write");
}
BENCHMARK(BM_RenderStrip20Frames1200x400)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_TraceReadRows(benchmark::State& state) {
  long rows = 0;
  for (auto _ : state) {
    animat::scenes::TraceReader r(bench_trace());
    while (r.next()) ++rows;
  }
  state.SetItemsProcessed(rows);
}
BENCHMARK(BM_TraceReadRows)->Unit(benchmark::kMillisecond);

void BM_PlotActivityPng(benchmark::State& state) {
  const auto out = bench_trace().parent_path() / "activity.png";
  for (auto _ : state) plot_trace(bench_trace(), TracePlot::activity, out);
}
BENCHMARK(BM_PlotActivityPng)->Unit(benchmark::kMillisecond);

}  // namespace
