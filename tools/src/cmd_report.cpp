// animat report: the reproduction report of a campaign directory (tools/src/report/), the same
// call `animat reproduce --report-only` makes.
#include <iostream>

#include "command.hpp"
#include "report/report.hpp"

namespace animat::tools {
namespace {

const RegisterCommand reg{{
    "report",
    "write the reproduction report (report.md, report.html, figures) of an `animat reproduce` directory",
    [](CLI::App& sub) -> std::function<int()> {
      auto dir = std::make_shared<std::string>();
      sub.add_option("--dir", *dir, "the campaign directory (DIR/campaign.json)")->required()->check(non_empty_path());
      return [dir] { return report::write_report(*dir, std::cerr); };
    },
}};

}  // namespace
}  // namespace animat::tools
