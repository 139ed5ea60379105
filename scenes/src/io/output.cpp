#include "animat/scenes/output.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <signal.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <vector>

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
    if (!std::filesystem::is_directory(dir, ec)) throw OutputError(dir.string() + ": exists and is not a directory");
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

namespace {

// An old target kept under a temporary name while its set is being replaced.
struct KeptTarget {
  std::filesystem::path target;
  std::filesystem::path kept;  // empty: there was no old target
};

// Keeps the old target under a hard link (a copy where the file system has none), so the target
// itself stays in place, and can be put back, until the whole set has been renamed.
KeptTarget keep_old(const std::filesystem::path& target) {
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::symlink_status(target, ec))) return {target, {}};
  const std::filesystem::path kept = next_temporary_path(target);
  std::filesystem::create_hard_link(target, kept, ec);
  if (ec) {
    ec.clear();
    std::filesystem::copy_file(target, kept, ec);
  }
  if (ec) fail(target, "cannot keep the old file while the new set is written: " + ec.message());
  return {target, kept};
}

void drop_kept(const std::vector<KeptTarget>& kept) {
  std::error_code ec;
  for (const KeptTarget& k : kept)
    if (!k.kept.empty()) std::filesystem::remove(k.kept, ec);
}

}  // namespace

void commit_together(std::initializer_list<PendingFile*> files) {
  std::vector<PendingFile*> set;
  for (PendingFile* f : files)
    if (f && !f->committed_) set.push_back(f);
  for (PendingFile* f : set) {
    f->close();
    f->check_target();
  }
  std::vector<KeptTarget> kept;
  try {
    for (PendingFile* f : set) kept.push_back(keep_old(f->target_));
  } catch (...) {
    drop_kept(kept);
    throw;
  }
  for (std::size_t i = 0; i < set.size(); ++i) {
    try {
      set[i]->rename_into_place();
    } catch (const OutputError& e) {
      // Put the files already replaced back as they were: the set is replaced whole or not at all.
      std::string unrestored;
      for (std::size_t j = 0; j < i; ++j) {
        std::error_code ec;
        if (kept[j].kept.empty())
          std::filesystem::remove(kept[j].target, ec);
        else
          std::filesystem::rename(kept[j].kept, kept[j].target, ec);
        if (ec) unrestored += (unrestored.empty() ? "" : ", ") + kept[j].target.string();
        set[j]->committed_ = false;
      }
      drop_kept(kept);
      throw OutputError(std::string(e.what()) + (unrestored.empty()
                                                     ? "; no file of its set was replaced"
                                                     : "; and could not put back the earlier " + unrestored));
    }
  }
  drop_kept(kept);
}

namespace {

// The pid written in a lock file, or "" when it cannot be read.
std::string lock_holder(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  if (n <= 0) return "";
  std::string pid(buf, static_cast<std::size_t>(n));
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  return pid;
}

bool same_file(int fd, const std::filesystem::path& path) {
  struct stat a {
  }, b{};
  return ::fstat(fd, &a) == 0 && ::stat(path.c_str(), &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

}  // namespace

DirectoryLock::DirectoryLock(const std::filesystem::path& dir) : path_(dir / ".animat.lock") {
  // The holder removes the file on release; a run that opened it just before then may lock a file
  // no longer in the directory. So the lock counts only if the path still names the locked file.
  for (int attempt = 0; attempt < kNameAttempts; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw OutputError("cannot lock output directory '" + dir.string() + "': cannot open '" + path_.string() +
                        "': " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const std::string holder = err == EWOULDBLOCK ? lock_holder(fd) : "";
      ::close(fd);
      if (err != EWOULDBLOCK)
        throw OutputError("cannot lock output directory '" + dir.string() + "': " + std::strerror(err));
      throw OutputError("output directory '" + dir.string() + "' is in use by another animat run (process " +
                        (holder.empty() ? std::string("id unknown") : holder) + ", lock " + path_.string() +
                        "); wait for it to finish or choose another --out");
    }
    if (!same_file(fd, path_)) {
      ::close(fd);
      continue;
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
      const int err = errno;
      ::close(fd);
      throw OutputError("cannot lock output directory '" + dir.string() + "': cannot write '" + path_.string() +
                        "': " + std::strerror(err));
    }
    fd_ = fd;
    return;
  }
  throw OutputError("cannot lock output directory '" + dir.string() + "': '" + path_.string() +
                    "' keeps being replaced");
}

DirectoryLock::~DirectoryLock() {
  if (fd_ < 0) return;
  // Removed while still held, so no other run can be holding the path's file at this point.
  ::unlink(path_.c_str());
  ::close(fd_);
}

DirectoryLock lock_output_directory(const std::filesystem::path& dir) {
  ensure_directory(dir);
  return DirectoryLock(dir);
}

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  PendingFile f(path, content);
  f.commit();
}

std::size_t remove_stale_temporaries(const std::filesystem::path& dir) {
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    // <name>.tmp.<pid>.<n>: the pid is the second number from the end.
    const auto last = name.rfind('.');
    if (last == std::string::npos || last == 0) continue;
    const auto before = name.rfind('.', last - 1);
    if (before == std::string::npos || before < 4 || name.compare(before - 4, 4, ".tmp") != 0) continue;
    auto number = [&](std::size_t from, std::size_t to, long long& v) {
      const auto r = std::from_chars(name.data() + from, name.data() + to, v);
      return from < to && r.ec == std::errc() && r.ptr == name.data() + to && v >= 0;
    };
    long long pid = 0, n = 0;
    if (!number(before + 1, last, pid) || !number(last + 1, name.size(), n) || pid <= 0 || pid > 0x7fffffff) continue;
    if (pid == ::getpid() || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    std::error_code rm;
    if (e.is_regular_file(rm) && std::filesystem::remove(e.path(), rm)) ++removed;
  }
  return removed;
}

}  // namespace animat::scenes
