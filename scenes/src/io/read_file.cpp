#include "animat/scenes/io/read_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <new>

namespace animat::scenes::io {
namespace {

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& why) {
  throw ReadError(file.string() + ": " + why);
}

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a file";
}

void check_mode(const std::filesystem::path& file, mode_t mode) {
  if (!S_ISREG(mode)) fail(file, std::string("not a regular file (") + kind_of(mode) + ")");
}

void stat_regular(const std::filesystem::path& file, std::string_view what) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) {
    const int err = errno;
    if (err == ENOENT || err == ENOTDIR) fail(file, "no such " + std::string(what));
    fail(file, std::string("cannot be read (") + std::strerror(err) + ")");
  }
  check_mode(file, st.st_mode);
}

class Descriptor {
 public:
  explicit Descriptor(int fd) : fd_(fd) {}
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  ~Descriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

std::string byte_limit_text(std::uintmax_t bytes) {
  std::string t = std::to_string(bytes) + " bytes";
  const char* units[] = {"GiB", "MiB", "KiB"};
  const std::uintmax_t sizes[] = {1ull << 30, 1ull << 20, 1ull << 10};
  for (int i = 0; i < 3; ++i)
    if (bytes >= sizes[i] && bytes % sizes[i] == 0)
      return t + " (" + std::to_string(bytes / sizes[i]) + " " + units[i] + ")";
  return t;
}

void require_regular_file(const std::filesystem::path& file, std::string_view what) { stat_regular(file, what); }

namespace {
// The file whole (head = false: refused when it is larger than max_bytes) or its first max_bytes
// bytes (head = true).
std::string read_bounded(const std::filesystem::path& file, std::uintmax_t max_bytes, std::string_view what, bool head);
}  // namespace

std::string read_file(const std::filesystem::path& file, std::uintmax_t max_bytes, std::string_view what) {
  try {
    return read_bounded(file, max_bytes, what, false);
  } catch (const std::bad_alloc&) {
    fail(file, "not enough memory to read it (a " + std::string(what) + " may be at most " +
                   byte_limit_text(max_bytes) + ")");
  }
}

std::string read_file_head(const std::filesystem::path& file, std::size_t max_bytes, std::string_view what) {
  return read_bounded(file, max_bytes, what, true);
}

namespace {
std::string read_bounded(const std::filesystem::path& file, std::uintmax_t max_bytes, std::string_view what,
                         bool head) {
  const std::string limit = "a " + std::string(what) + " may be at most " + byte_limit_text(max_bytes);
  // Refused before it is opened: opening some devices has effects of its own.
  stat_regular(file, what);
  // O_NONBLOCK: should a FIFO replace the file between the stat and here, open returns at once.
  const Descriptor fd(::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
  if (fd.get() < 0) {
    const int err = errno;
    if (err == ENOENT) fail(file, "no such " + std::string(what));
    fail(file, std::string("cannot be read (") + std::strerror(err) + ")");
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) fail(file, std::string("cannot be read (") + std::strerror(errno) + ")");
  check_mode(file, st.st_mode);
  auto size = static_cast<std::uintmax_t>(st.st_size);
  if (head) size = std::min(size, max_bytes);
  if (size > max_bytes) fail(file, "is " + std::to_string(size) + " bytes; " + limit);
  // fstat's size is a hint: a file that grows while it is read is still cut at the limit.
  const std::uintmax_t cap = std::min<std::uintmax_t>(max_bytes, SIZE_MAX / 2) + 1;
  std::string text(static_cast<std::size_t>(size), '\0');
  std::size_t have = 0;
  while (true) {
    if (have == text.size()) {
      if (head && have >= max_bytes) break;
      if (have >= cap) fail(file, "grew past the limit while it was read; " + limit);
      const std::uintmax_t grown = static_cast<std::uintmax_t>(have) + std::max<std::size_t>(have, 4096);
      text.resize(static_cast<std::size_t>(std::min(grown, cap)));
    }
    const ssize_t n = ::read(fd.get(), text.data() + have, text.size() - have);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(file, std::string("cannot be read (") + std::strerror(errno) + ")");
    }
    if (n == 0) break;
    have += static_cast<std::size_t>(n);
  }
  text.resize(head ? std::min<std::uintmax_t>(have, max_bytes) : have);
  return text;
}
}  // namespace

}  // namespace animat::scenes::io
