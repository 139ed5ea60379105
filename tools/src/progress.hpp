#pragma once
// A one-line progress report for long runs, on a terminal only: when stderr is not a terminal
// (a pipe, a log file, a test) it prints nothing at all, so logs and captured output stay as they
// were. The line is redrawn at most a few times a second and erased when the run ends.
#include <chrono>
#include <mutex>
#include <string>

namespace animat::tools {

class Progress {
 public:
  explicit Progress(std::string label);
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress();
  // `done` of `total` units of work; `detail` is appended (e.g. "t = 3.2 of 10 s"). Thread-safe.
  void update(double done, double total, const std::string& detail = "");
  bool enabled() const { return enabled_; }

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
  std::mutex mutex_;
};

}  // namespace animat::tools
