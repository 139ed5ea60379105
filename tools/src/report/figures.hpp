#pragma once
// The report's figures, drawn by animat_render into PNG files beside report.md: fitness against
// generation per stage, speed against drive, the strips of the best swimmer and the best walker
// (the paper's Figures 2 and 4) and the walking runs' gait diagrams.
#include <filesystem>
#include <string>
#include <vector>

#include "animat/scenes/report.hpp"

namespace animat::report {

struct Figure {
  std::string file;     // PNG name in the report's directory
  std::string caption;  // what it shows
};

// Every figure the campaign has data for; a figure that cannot be drawn is left out with a line
// on `problems`. The simulations behind the strips run on `threads` threads.
std::vector<Figure> draw_figures(const scenes::report::CampaignResults& results,
                                 const scenes::report::Measurements& measurements, std::size_t threads,
                                 std::vector<std::string>& problems);

}  // namespace animat::report
