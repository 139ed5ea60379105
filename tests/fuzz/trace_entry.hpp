#pragma once
// Trace reader: the input is a trace.csv, written to a file of this process (the reader streams
// from a path) and read through every row, header and values.
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "animat/scenes/trace.hpp"
#include "entries.hpp"

namespace animat::fuzz {

inline void trace_entry(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("animat-fuzz-trace." + std::to_string(::getpid()) + ".csv");
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    scenes::TraceReader r(path);
    double sum = 0;
    while (r.next())
      for (const double v : r.row()) sum += v;
    (void)sum;
  } catch (const scenes::TraceError&) {
  }
  std::error_code ec;
  std::filesystem::remove(path, ec);
}

}  // namespace animat::fuzz
