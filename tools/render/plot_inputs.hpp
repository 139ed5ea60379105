#pragma once
// Reading the inputs of the table plots (private to animat_render). Errors throw PlotError
// naming the file, the line (or entry) and the key or column.
#include <filesystem>
#include <vector>

#include "plot_parts.hpp"

namespace animat::tools::detail {

// One Series per `series` value (or "speed"), in order of first appearance, points in file
// order: x = drive, y = speed_m_s.
std::vector<Series> read_speed_table(const std::filesystem::path& table);
// Appends every generation: x = generation, y = best_fitness (best) and mean_fitness (mean).
void read_fitness_log(const std::filesystem::path& log, Series& best, Series& mean);

}  // namespace animat::tools::detail
