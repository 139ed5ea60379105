#pragma once
// trace.csv writer (docs/trace-format.md v1): header comments, the column line, then one row per
// sample, streamed to "<path>.tmp" and renamed over <path> by commit(). Memory is one row.
#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace animat::scenes {

// The header's body description; links and limbs are empty for a neural-only scene.
struct TraceLink {
  int index = 0;         // 0 = head
  bool limb = false;     // trunk or limb link
  double length_m = 0.0; // m
  double width_m = 0.0;  // m, widest extent across the body axis
};
struct TraceLimb {
  int index = 0;
  int link = 0;       // index of its link in the link list
  bool left = true;
  bool fore = true;
};
struct TraceHeader {
  double sample_interval_s = 0.0;  // s
  std::string scene;               // the scene file as the user named it
  std::string backend;             // "ode" | "reference"; empty (line omitted) when neural only
  std::string medium;              // "water" | "ground"; empty (line omitted) when neural only
  std::vector<TraceLink> links;
  std::vector<TraceLimb> limbs;
};

class TraceWriter {
 public:
  // Opens "<path>.tmp" and writes the header and column line. Throws OutputError.
  TraceWriter(std::filesystem::path path, const TraceHeader& header, std::vector<std::string> columns);
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;
  // Without commit(): the temporary file is removed and <path> is left as it was.
  ~TraceWriter();

  const std::vector<std::string>& columns() const { return columns_; }
  // One value per column, in column order. The first column (t_s) is printed with 12
  // significant digits, the others with 9 (deterministic: the same doubles give the same bytes).
  void write_row(std::span<const double> values);
  long long rows() const { return rows_; }

  // Flushes and closes the temporary file; throws OutputError on any write error.
  void close();
  // Renames the temporary file over <path> (closes first if needed). Throws OutputError.
  void commit();
  const std::filesystem::path& path() const { return path_; }

 private:
  void check(bool ok, const char* what);
  std::filesystem::path path_;
  std::filesystem::path tmp_;
  std::vector<std::string> columns_;
  std::FILE* file_ = nullptr;
  std::string line_;
  long long rows_ = 0;
  bool committed_ = false;
};

}  // namespace animat::scenes
