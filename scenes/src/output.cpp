#include "animat/scenes/output.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace animat::scenes {

std::filesystem::path temporary_path(const std::filesystem::path& path) {
  auto p = path;
  p += ".tmp";
  return p;
}

void ensure_directory(const std::filesystem::path& dir) {
  std::error_code ec;
  if (std::filesystem::exists(dir, ec)) {
    if (!std::filesystem::is_directory(dir, ec))
      throw OutputError(dir.string() + ": exists and is not a directory");
    return;
  }
  std::filesystem::create_directories(dir, ec);
  if (ec) throw OutputError(dir.string() + ": cannot create directory: " + ec.message());
}

PendingFile::PendingFile(std::filesystem::path path, std::string_view content) : path_(std::move(path)) {
  auto tmp = temporary_path(path_);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw OutputError(tmp.string() + ": cannot open for writing: " + std::strerror(errno));
  bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  ok = (std::fflush(f) == 0) && ok;
  int err = errno;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) {
    std::remove(tmp.c_str());
    throw OutputError(tmp.string() + ": write failed: " + std::strerror(err));
  }
}

PendingFile::~PendingFile() {
  if (!committed_) std::remove(temporary_path(path_).c_str());
}

void PendingFile::commit() {
  if (committed_) return;
  auto tmp = temporary_path(path_);
  std::error_code ec;
  std::filesystem::rename(tmp, path_, ec);
  if (ec) throw OutputError(path_.string() + ": cannot rename " + tmp.string() + " into place: " + ec.message());
  committed_ = true;
}

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  PendingFile f(path, content);
  f.commit();
}

}  // namespace animat::scenes
