#pragma once
// Output files that are either complete or absent: everything is written to "<path>.tmp" and
// renamed over <path> only when complete, so a failed run never leaves a half-written file and
// never clobbers the previous one.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace animat::scenes {

// A file could not be written; what() names it.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::filesystem::path temporary_path(const std::filesystem::path& path);  // "<path>.tmp"

// Creates `dir` (and parents) if needed; throws OutputError when it cannot, or is not a directory.
void ensure_directory(const std::filesystem::path& dir);

// Content written to the temporary file now, renamed over `path` by commit(). Destroyed without
// commit() it removes the temporary file and `path` is untouched.
class PendingFile {
 public:
  PendingFile(std::filesystem::path path, std::string_view content);
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;
  ~PendingFile();
  void commit();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  bool committed_ = false;
};

// PendingFile + commit in one call.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace animat::scenes
