#pragma once
// Private helpers shared by the renderer and the plots (not installed, not public API).
#include <cstdio>
#include <filesystem>
#include <string>

namespace animat::tools::detail {

// An output written beside its target under a hidden temporary name and renamed over the
// target only when complete, so an existing file is never lost or half-written. The temporary
// file is created at construction: an unwritable path fails before any work is done.
class AtomicOutput {
 public:
  explicit AtomicOutput(const std::filesystem::path& target);
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;
  ~AtomicOutput();

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  std::FILE* file() { return file_; }
  // Closes the stream (others may then write temp_path() themselves) and checks for write errors.
  void close();
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

}  // namespace animat::tools::detail
