#include "swim_strip.hpp"

#include "animat/scenes/experiment.hpp"
#include "animat/scenes/trace.hpp"
#include "command.hpp"

namespace animat::tools {

void render_scene_strip(const scenes::Scene& scene, const std::filesystem::path& png, const RenderOptions& options) {
  if (!scene.closed_loop())
    throw UserError(scene.path.string() + ": a strip draws a body, and this scene has none (body.kind = none)");
  scenes::Experiment exp(scene);
  const std::filesystem::path dir = png.parent_path().empty() ? std::filesystem::path(".") : png.parent_path();
  scenes::TraceWriter trace(dir / (png.stem().string() + "_trace.csv"), exp.trace_header(), exp.trace_columns());
  exp.run(&trace);
  trace.close();
  // Drawn from the temporary file; the trace is never committed, so its destructor removes it.
  render_strip(trace.output().temp_path(), png, options);
}

}  // namespace animat::tools
