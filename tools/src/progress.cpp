#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace animat::tools {
namespace {
constexpr auto kRedraw = std::chrono::milliseconds(200);
}

Progress::Progress(std::string label) : label_(std::move(label)), enabled_(::isatty(STDERR_FILENO) == 1) {}

Progress::~Progress() {
  // Erase the line so the command's own report starts on a clean line.
  if (drawn_) std::fprintf(stderr, "\r\033[K");
}

void Progress::update(double done, double total, const std::string& detail) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard lock(mutex_);
  if (drawn_ && now - last_ < kRedraw) return;
  last_ = now;
  drawn_ = true;
  const double pct = total > 0 ? std::clamp(100.0 * done / total, 0.0, 100.0) : 0.0;
  std::fprintf(stderr, "\r\033[K%s: %5.1f %%%s%s", label_.c_str(), pct, detail.empty() ? "" : "  ", detail.c_str());
  std::fflush(stderr);
}

}  // namespace animat::tools
