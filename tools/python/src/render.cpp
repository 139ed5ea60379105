// Strips and plots (tools/render) of traces on disk; animat/__init__.py writes a Run's trace to a
// temporary trace.csv first. Images come back as numpy arrays (height, width, 3) of uint8.
#include "bindings.hpp"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <limits>

#ifdef ANIMAT_HAVE_RENDER
#include "animat/tools/plot.hpp"
#include "animat/tools/render.hpp"
#endif

namespace animat::python {

#ifdef ANIMAT_HAVE_RENDER
namespace {

py::array_t<std::uint8_t> image_array(const tools::Image& image) {
  py::array_t<std::uint8_t> a(
      {static_cast<py::ssize_t>(image.height), static_cast<py::ssize_t>(image.width), py::ssize_t{3}});
  std::copy(image.rgb.begin(), image.rgb.end(), a.mutable_data());
  return a;
}

tools::RenderOptions render_options(int width_px, int height_px, double every_s, int frames, double start_s,
                                    double end_s, const std::string& layout) {
  tools::RenderOptions o;
  o.width_px = width_px;
  o.height_px = height_px;
  o.every_s = every_s;
  o.frames = frames;
  o.start_s = start_s;
  o.end_s = end_s;
  if (layout == "row") {
    o.layout = tools::StripLayout::row;
  } else if (layout != "stack") {
    throw py::value_error("layout is \"stack\" or \"row\", not \"" + layout + "\"");
  }
  return o;
}

tools::TracePlot plot_kind(const std::string& kind) {
  if (kind == "activity") return tools::TracePlot::activity;
  if (kind == "heatmap") return tools::TracePlot::heatmap;
  if (kind == "joints") return tools::TracePlot::joints;
  if (kind == "gait") return tools::TracePlot::gait;
  throw py::value_error("a trace plot is activity, heatmap, joints or gait, not \"" + kind + "\"");
}

}  // namespace
#endif

void bind_render(py::module_& m) {
#ifdef ANIMAT_HAVE_RENDER
  m.attr("_has_render") = true;
  static py::handle render_error = PyErr_NewExceptionWithDoc(
      "animat.RenderError", "Bad rendering or plot options, or a GL failure.", PyExc_RuntimeError, nullptr);
  m.attr("RenderError") = render_error;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const tools::RenderError& e) {
      PyErr_SetString(render_error.ptr(), e.what());
    } catch (const tools::PlotError& e) {
      PyErr_SetString(render_error.ptr(), e.what());
    }
  });
  m.def(
      "_render_strip_file",
      [](const std::vector<std::filesystem::path>& traces, const std::filesystem::path& png, int width_px,
         int height_px, double every_s, int frames, double start_s, double end_s, const std::string& layout) {
        const auto o = render_options(width_px, height_px, every_s, frames, start_s, end_s, layout);
        py::gil_scoped_release release;
        tools::render_figure(traces, png, o);
      },
      py::arg("traces"), py::arg("png"), py::arg("width_px"), py::arg("height_px"), py::arg("every_s"),
      py::arg("frames"), py::arg("start_s"), py::arg("end_s"), py::arg("layout"));
  m.def(
      "_strip_image_file",
      [](const std::vector<std::filesystem::path>& traces, int width_px, int height_px, double every_s, int frames,
         double start_s, double end_s, const std::string& layout) {
        const auto o = render_options(width_px, height_px, every_s, frames, start_s, end_s, layout);
        tools::RenderedStrip strip;
        {
          py::gil_scoped_release release;
          strip = tools::render_strip_image(traces, o);
        }
        return image_array(strip.image);
      },
      py::arg("traces"), py::arg("width_px"), py::arg("height_px"), py::arg("every_s"), py::arg("frames"),
      py::arg("start_s"), py::arg("end_s"), py::arg("layout"));
  m.def(
      "_plot_trace_file",
      [](const std::filesystem::path& trace, const std::string& kind, const std::filesystem::path& out, int width_px,
         int height_px, double start_s, double end_s, const std::vector<int>& segments, const std::string& title) {
        tools::PlotOptions o;
        o.width_px = width_px;
        o.height_px = height_px;
        o.start_s = start_s;
        o.end_s = end_s;
        if (!segments.empty()) o.segments = segments;
        o.title = title;
        const auto k = plot_kind(kind);
        py::gil_scoped_release release;
        tools::plot_trace(trace, k, out, o);
      },
      py::arg("trace"), py::arg("kind"), py::arg("out"), py::arg("width_px"), py::arg("height_px"), py::arg("start_s"),
      py::arg("end_s"), py::arg("segments"), py::arg("title"));
  m.def(
      "read_png", [](const std::filesystem::path& path) { return image_array(tools::read_png(path)); }, py::arg("path"),
      "A PNG file as a numpy array (height, width, 3) of uint8.");
#else
  m.attr("_has_render") = false;
#endif
}

}  // namespace animat::python
