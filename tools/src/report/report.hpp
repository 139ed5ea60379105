#pragma once
// The reproduction report of an `animat reproduce` campaign directory: DIR/report.md with its
// figures as PNG files beside it, and the same as one self-contained DIR/report.html. The
// measuring is animat_scenes' (scenes/report.hpp); this draws and writes. docs/reproduction.md,
// "The reproduction report", describes its rows and the verdict rule.
#include <filesystem>
#include <ostream>

namespace animat::report {

// Writes DIR/report.md, DIR/report.html and DIR/fig_*.png (and speed_vs_drive.csv) from
// DIR/campaign.json and the node directories. A node missing or partly run gives "not run" rows,
// not an error. Returns 0, or 1 after one line on `log` naming the file and field at fault
// (nothing of an earlier report is lost then: the two documents are replaced together).
int write_report(const std::filesystem::path& dir, std::ostream& log);

}  // namespace animat::report
