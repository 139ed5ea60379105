#pragma once
// Streaming reader of trace.csv (docs/trace-format.md). It holds the header and one row at a time,
// never the whole trace, so a long run can be rendered or plotted in kilobytes of memory.
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "animat/engine/mechanics.hpp"

namespace animat::tools {

// Bad or missing trace input. The message names the file, and the line and column where known.
struct TraceError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class LinkKind { trunk, limb };
enum class LimbSide { left, right };
enum class Girdle { fore, hind };

struct TraceLink {
  int index = 0;
  LinkKind kind = LinkKind::trunk;
  double length_m = 0.0;  // m, along the link's local +x axis
  double width_m = 0.0;   // m, widest extent across the body axis (elliptic section seen from above)
};

struct TraceLimb {
  int index = 0;
  int link = 0;  // index of the limb's own link in TraceHeader::links
  LimbSide side = LimbSide::left;
  Girdle girdle = Girdle::fore;
};

struct TraceHeader {
  double sample_interval_s = 0.0;  // s; 0 when the header does not say
  std::string scene;
  std::string backend;  // empty for neural-only scenes
  std::string medium;   // "water", "ground" or empty
  std::vector<TraceLink> links;
  std::vector<TraceLimb> limbs;

  int trunk_link_count() const;
};

class TraceReader {
 public:
  // Opens the file (or DIR/trace.csv when given a run directory) and reads the header comments
  // and the column line. Throws TraceError.
  explicit TraceReader(const std::filesystem::path& path);

  const std::filesystem::path& path() const { return path_; }
  const TraceHeader& header() const { return header_; }
  const std::vector<std::string>& columns() const { return columns_; }
  std::optional<std::size_t> find_column(std::string_view name) const;
  // The index of a column that must be there; throws TraceError naming the file and the column.
  std::size_t column(std::string_view name) const;

  // Reads the next data row; false at the end of the file. Throws TraceError on a wrong column
  // count or a malformed number (naming file, line and column).
  bool next();
  // Like next() but parses only the time column (and checks the column count): the cheap pass
  // that finds the duration or skips rows that will not be drawn. parse_row() then parses the
  // rest of that row when it is wanted after all.
  bool next_time_only();
  void parse_row();

  double time() const { return values_[time_column_]; }
  double value(std::size_t column) const { return values_[column]; }
  std::span<const double> row() const { return values_; }
  long line_number() const { return line_number_; }

  // "file:line: what" for errors found by callers while interpreting the current row.
  [[noreturn]] void fail(std::string_view what) const;

 private:
  bool read_data_line();
  void parse_header_comment(std::string_view line);

  std::filesystem::path path_;
  std::ifstream in_;
  TraceHeader header_;
  std::vector<std::string> columns_;
  std::vector<double> values_;
  std::size_t time_column_ = 0;
  long line_number_ = 0;
  std::string line_;
};

// First and last sample times and the number of rows, from a cheap pass over the time column.
struct TraceTimeSpan {
  double first_s = 0.0;
  double last_s = 0.0;
  long rows = 0;
};
TraceTimeSpan scan_time_span(const std::filesystem::path& path);

// Planar pose of one link: centre position (m) and heading (rad) of its local +x axis, as the
// mechanics reports it.
using LinkPose = engine::Pose2;

// The body at one sample: every link's pose and, per limb, whether its foot is pinned (stance).
struct BodyFrame {
  double t_s = 0.0;
  std::vector<LinkPose> links;
  std::vector<bool> stance;
  bool finite() const;
};

// Resolves the pose columns of a trace once, then turns rows into BodyFrames. Throws TraceError
// when the trace has no pose columns (e.g. a neural-only scene) or the header lists no links.
class PoseColumns {
 public:
  explicit PoseColumns(const TraceReader& reader);
  BodyFrame read(const TraceReader& reader) const;

 private:
  struct LinkColumns {
    std::size_t x, y, theta;
  };
  std::vector<LinkColumns> links_;
  std::vector<std::optional<std::size_t>> stance_;
};

}  // namespace animat::tools
