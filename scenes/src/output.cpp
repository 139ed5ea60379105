#include "animat/scenes/output.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace animat::scenes {
namespace {

[[noreturn]] void fail(const std::filesystem::path& target, const std::string& why) {
  throw OutputError("cannot write '" + target.string() + "': " + why);
}

// Counts the temporaries of this process, across threads.
std::atomic<unsigned long long> g_temporaries{0};

std::filesystem::path next_temporary_path(const std::filesystem::path& target) {
  std::string name = target.filename().string();
  name.append(".tmp.").append(std::to_string(::getpid())).append(".").append(std::to_string(g_temporaries++));
  return target.parent_path() / name;
}

// Rows of trace.csv are short and many: a large stdio buffer saves most of the write calls.
constexpr std::size_t kStreamBuffer = 1 << 16;
// A leftover temporary of an earlier process with the same pid (pids are reused) is skipped.
constexpr int kNameAttempts = 64;

}  // namespace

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

PendingFile::PendingFile(std::filesystem::path target) : target_(std::move(target)) {
  if (target_.filename().empty()) fail(target_, "it names no file");
  check_target();
  for (int attempt = 0; attempt < kNameAttempts && !file_; ++attempt) {
    temp_ = next_temporary_path(target_);
    file_ = std::fopen(temp_.c_str(), "wbx");
    if (!file_ && errno != EEXIST) break;
  }
  if (!file_) fail(target_, "cannot create the temporary file '" + temp_.string() + "': " + std::strerror(errno));
  std::setvbuf(file_, nullptr, _IOFBF, kStreamBuffer);
}

PendingFile::PendingFile(std::filesystem::path target, std::string_view content) : PendingFile(std::move(target)) {
  write(content);
  close();
}

PendingFile::~PendingFile() {
  if (file_) std::fclose(file_);
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
}

void PendingFile::check_target() const {
  std::error_code ec;
  const auto dir = target_.has_parent_path() ? target_.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(dir, ec)) fail(target_, "directory '" + dir.string() + "' does not exist");
  if (std::filesystem::is_directory(target_, ec)) fail(target_, "it is a directory");
}

void PendingFile::write(std::string_view bytes) {
  if (!file_) fail(target_, "write after close");
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    fail(target_, "write to '" + temp_.string() + "' failed: " + std::strerror(errno));
}

void PendingFile::close() {
  if (!file_) return;
  std::FILE* f = file_;
  file_ = nullptr;
  errno = 0;
  // ferror catches a failed write by someone else on file() (libpng) that fflush cannot see.
  bool ok = std::fflush(f) == 0 && std::ferror(f) == 0;
  int err = errno;
  if (std::fclose(f) != 0) {
    ok = false;
    if (err == 0) err = errno;
  }
  if (!ok) fail(target_, "write to '" + temp_.string() + "' failed: " + (err ? std::strerror(err) : "write error"));
}

void PendingFile::rename_into_place() {
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
  if (ec) fail(target_, "cannot rename '" + temp_.string() + "' into place: " + ec.message());
  committed_ = true;
}

void PendingFile::commit() { commit_together({this}); }

void commit_together(std::initializer_list<PendingFile*> files) {
  for (PendingFile* f : files)
    if (f && !f->committed_) {
      f->close();
      f->check_target();
    }
  for (PendingFile* f : files)
    if (f && !f->committed_) f->rename_into_place();
}

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  PendingFile f(path, content);
  f.commit();
}

}  // namespace animat::scenes
