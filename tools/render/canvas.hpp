#pragma once
// The plots' drawing surface (private to animat_render): PNG or SVG by the output's extension,
// written through a PendingFile. An SVG keeps its text as glyph outlines (cairo's SVG surface),
// so an invisible text layer with the same strings is added: the labels stay searchable and
// selectable.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "animat/scenes/output.hpp"
#include "cairo_common.hpp"

namespace animat::tools::detail {

class Canvas {
 public:
  // Throws PlotError for an extension other than .png or .svg, and OutputError for an
  // unwritable path, before any drawing.
  Canvas(const std::filesystem::path& out, int width, int height);
  cairo_t* cr() { return cr_.get(); }
  int width() const { return width_; }
  int height() const { return height_; }

  void text(const std::string& s, double x, double y, double size, Align align, double angle_deg = 0.0,
            bool bold = false, Colour colour = {0.0, 0.0, 0.0});
  double text_width(const std::string& s, double size);
  // Checks the drawing, writes the file and commits it.
  void finish();

 private:
  struct TextItem {
    std::string s;
    double x, y, size;
    Align align;
    double angle;
    bool bold;
  };
  std::filesystem::path out_;
  int width_, height_;
  bool svg_ = false;
  std::unique_ptr<scenes::PendingFile> out_file_;
  SurfacePtr surface_;
  CairoPtr cr_;
  std::vector<TextItem> texts_;
};

}  // namespace animat::tools::detail
