#pragma once
// PNG output through a PendingFile, shared by the strips and the plots (private to animat_render).
#include "animat/scenes/output.hpp"
#include "animat/tools/render.hpp"

namespace animat::tools::detail {

// Writes `image` as a PNG into an output still on its way (the caller commits it).
void write_png(scenes::PendingFile& out, const Image& image);

}  // namespace animat::tools::detail
