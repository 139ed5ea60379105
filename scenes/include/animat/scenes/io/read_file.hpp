#pragma once
// The one way the program reads an input file whole (scenes, genome files, checkpoints, tables,
// metrics.json). A file that is not a regular file (a directory, a FIFO, a device such as
// /dev/zero, a socket) is refused before a byte is read, and a FIFO never blocks: the path is
// stat'ed, then opened with O_NONBLOCK and checked again on the open descriptor. Every read is
// bounded by a byte limit the caller states, so a huge or endless input fails with a message
// instead of filling the memory. Streaming readers (the trace reader) call require_regular_file
// before they open their stream.
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace animat::scenes::io {

// An input file could not be read; what() starts with the file's path as given.
struct ReadError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The contents of `file`, at most `max_bytes` bytes. `what` names the kind of file for the
// messages ("scene file", "checkpoint", "genome file"). Throws ReadError:
//   "FILE: no such WHAT"                         it does not exist
//   "FILE: not a regular file (a directory)"     also "(a FIFO)", "(a character device)",
//                                                "(a block device)", "(a socket)"
//   "FILE: is N bytes; a WHAT may be at most LIMIT bytes (16 MiB)"
//                                                (the unit in parentheses when LIMIT is a whole
//                                                number of KiB, MiB or GiB)
//   "FILE: cannot be read (REASON)"              permission, I/O error, ...
std::string read_file(const std::filesystem::path& file, std::uintmax_t max_bytes, std::string_view what);

// The first `max_bytes` bytes of `file` (all of it when it is shorter), with read_file's checks
// and errors but no size limit: for a reader that bounds the rest by what its start says.
std::string read_file_head(const std::filesystem::path& file, std::size_t max_bytes, std::string_view what);

// Throws ReadError (the first two forms above) unless `file` exists and is a regular file;
// follows symbolic links. For readers that open their own stream after it.
void require_regular_file(const std::filesystem::path& file, std::string_view what);

// "16777216 bytes (16 MiB)", "1000 bytes": a size limit as the messages print it.
std::string byte_limit_text(std::uintmax_t bytes);

}  // namespace animat::scenes::io
