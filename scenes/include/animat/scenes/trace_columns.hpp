#pragma once
// Column names of trace.csv (docs/trace-format.md): the one place they are spelled, shared by the
// writer (scenes) and the readers (tools).
#include <cstdio>
#include <string>
#include <string_view>

namespace animat::scenes::trace_columns {

inline constexpr std::string_view kMagic = "# animat trace v1";
inline constexpr std::string_view kTime = "t_s";

namespace detail {
inline std::string format(const char* pattern, int index) {
  char buf[48];
  std::snprintf(buf, sizeof buf, pattern, index);
  return buf;
}
}  // namespace detail

inline std::string mn_left(int segment) { return detail::format("mn_left_%03d", segment); }
inline std::string mn_right(int segment) { return detail::format("mn_right_%03d", segment); }
inline std::string link_x(int link) { return detail::format("link%02d_x_m", link); }
inline std::string link_y(int link) { return detail::format("link%02d_y_m", link); }
inline std::string link_theta(int link) { return detail::format("link%02d_theta_rad", link); }
inline std::string joint_angle(int joint) { return detail::format("joint%02d_rad", joint); }
inline std::string limb_stance(int limb) { return detail::format("limb%d_stance", limb); }

}  // namespace animat::scenes::trace_columns
