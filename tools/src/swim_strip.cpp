#include "swim_strip.hpp"

#include "command.hpp"

namespace animat::tools {

TemporaryTrace run_to_temporary_trace(const scenes::Scene& scene, const std::filesystem::path& near) {
  if (!scene.closed_loop())
    throw UserError(scene.path.string() + ": a strip draws a body, and this scene has none (body.kind = none)");
  scenes::Experiment exp(scene);
  const std::filesystem::path dir = near.parent_path().empty() ? std::filesystem::path(".") : near.parent_path();
  TemporaryTrace t;
  t.writer = std::make_unique<scenes::TraceWriter>(dir / (near.stem().string() + "_trace.csv"), exp.trace_header(),
                                                   exp.trace_columns());
  t.result = exp.run(t.writer.get());
  t.writer->close();
  return t;
}

void render_scene_strip(const scenes::Scene& scene, const std::filesystem::path& png, const RenderOptions& options) {
  // Drawn from the temporary file; the trace is never committed, so its destructor removes it.
  const TemporaryTrace trace = run_to_temporary_trace(scene, png);
  render_strip(trace.path(), png, options);
}

}  // namespace animat::tools
