#pragma once
// Every file the program writes (trace.csv, metrics.json, sweep tables, PNG, SVG, MP4) goes
// through PendingFile: it is written to a temporary file beside its target and renamed over the
// target only when complete, so a failed run never leaves a half-written file and never clobbers
// the previous one. docs/architecture.md states what this guarantees and what it does not.
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <string_view>

namespace animat::scenes {

// A file could not be written; what() names it.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Creates `dir` (and parents) if needed; throws OutputError when it cannot, or is not a directory.
void ensure_directory(const std::filesystem::path& dir);

// One output on its way to its target. The temporary file is "<target>.tmp.<pid>.<n>" in the
// target's directory (n counts this process's temporaries, so no two writers share one, whether
// in two processes or in one), created exclusively: an existing file is never reused.
class PendingFile {
 public:
  // Checks the target (its directory exists and it is not itself a directory) and creates the
  // temporary file, open for writing through file() or write(): an unwritable target fails here,
  // before any work. Throws OutputError naming the target.
  explicit PendingFile(std::filesystem::path target);
  // The same, with `content` written and the temporary file closed.
  PendingFile(std::filesystem::path target, std::string_view content);
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;
  // Without commit() the temporary file is removed and the target is left as it was.
  ~PendingFile();

  const std::filesystem::path& path() const { return target_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  // The open stream on the temporary file (for libpng and the like); nullptr once closed.
  std::FILE* file() { return file_; }
  // Appends bytes; throws OutputError when the stream is closed or the write fails.
  void write(std::string_view bytes);
  // Flushes and closes the stream, checking every write since it was opened; throws OutputError
  // on any error. Afterwards another writer (cairo, ffmpeg) may fill temp_path() itself.
  void close();
  // close(), then renames the temporary file over the target. Throws OutputError.
  void commit();
  bool committed() const { return committed_; }

 private:
  friend void commit_together(std::initializer_list<PendingFile*> files);
  void check_target() const;
  void rename_into_place();

  std::filesystem::path target_;
  std::filesystem::path temp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

// Commits a set of files together (null entries are skipped), whole or not at all: first every
// file is closed and every target checked again; any failure there throws before the first
// rename. Then each old target is kept under a temporary name (a hard link) and the temporary
// files are renamed in the order given; when a rename fails (a directory removed meanwhile, an I/O
// error), the targets already replaced are put back as they were and OutputError names the target
// that failed. Only a crash of the process in the middle of the renames can leave a mixed set.
void commit_together(std::initializer_list<PendingFile*> files);

// An exclusive lock on an output directory for as long as the object lives: flock(2) on
// DIR/.animat.lock, which holds the holder's process id. A second run on the same directory is
// refused with OutputError naming that process id, so two runs never interleave their outputs.
// The kernel drops the lock when its holder exits, however it ends, so a stale lock file left by a
// killed run does not block the next one. The file is removed again on release.
class DirectoryLock {
 public:
  explicit DirectoryLock(const std::filesystem::path& dir);
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;
  ~DirectoryLock();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

// ensure_directory(dir), then the directory's lock.
DirectoryLock lock_output_directory(const std::filesystem::path& dir);

// Removes the temporaries ("<name>.tmp.<pid>.<n>") in `dir` left by processes that are gone (a
// SIGKILLed run); those of live processes, this one included, are kept. Returns how many went.
std::size_t remove_stale_temporaries(const std::filesystem::path& dir);

// PendingFile + commit in one call.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace animat::scenes
