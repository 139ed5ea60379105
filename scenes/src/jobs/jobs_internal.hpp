#pragma once
// What the runner's two files share.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace animat::scenes::jobs {

// FNV-1a, 64 bits: the envelope's own check and the log prefix's.
std::uint64_t fnv1a64(std::string_view bytes);
std::string hex64(std::uint64_t v);  // 16 lower-case hex digits

// The first `max_bytes` bytes at most of a regular file (a FIFO, a device or a directory is
// refused without opening it for reading); JobError naming `what` and the file.
std::string read_regular_file(const std::filesystem::path& file, const std::string& what, std::uintmax_t max_bytes);

}  // namespace animat::scenes::jobs
