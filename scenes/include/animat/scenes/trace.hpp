#pragma once
// trace.csv (docs/trace-format.md v1): the one owner of the format. Column names, the header's
// body description, the writer (`animat simulate`) and the streaming reader (`animat render`,
// `animat plot`) live here together, so the two ends cannot drift apart.
//
// Both ends hold one row at a time, never the whole trace: a long run is written, rendered or
// plotted in kilobytes of memory.
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "animat/engine/body.hpp"
#include "animat/engine/geometry.hpp"
#include "animat/scenes/output.hpp"

namespace animat::scenes {

// Column names: the one place they are spelled.
namespace trace_columns {
inline constexpr std::string_view kMagic = "# animat trace v1";
inline constexpr std::string_view kTime = "t_s";
std::string mn_left(int segment);    // mn_left_SSS
std::string mn_right(int segment);   // mn_right_SSS
std::string link_x(int link);        // linkII_x_m
std::string link_y(int link);        // linkII_y_m
std::string link_theta(int link);    // linkII_theta_rad
std::string joint_angle(int joint);  // jointJJ_rad
std::string limb_stance(int limb);   // limbK_stance
}  // namespace trace_columns

// The header's body description; links and limbs are empty for a neural-only scene. The kinds,
// sides and girdles are the body model's own (engine/body.hpp), spelled by engine::to_string.
struct TraceLink {
  int index = 0;  // 0 = head
  engine::LinkKind kind = engine::LinkKind::Trunk;
  double length_m = 0.0;  // m, along the link's local +x axis
  double width_m = 0.0;   // m, widest extent across the body axis
};
struct TraceLimb {
  int index = 0;
  int link = 0;  // index of the limb's own link in TraceHeader::links
  engine::Side side = engine::Side::Left;
  engine::Girdle girdle = engine::Girdle::Fore;
};
struct TraceHeader {
  double sample_interval_s = 0.0;  // s; 0 when a header read back does not say
  std::string scene;               // the scene file as the user named it
  std::string backend;             // "ode" | "reference"; empty (line omitted) when neural only
  std::string medium;              // "water" | "ground"; empty (line omitted) when neural only
  std::vector<TraceLink> links;
  std::vector<TraceLimb> limbs;

  int trunk_link_count() const;
};

// ---------------------------------------------------------------------------------------------
// Writing.

// The header, the column line, then one row per sample, streamed into a PendingFile
// (output.hpp): the trace replaces <path> only when committed.
class TraceWriter {
 public:
  // Creates the temporary file and writes the header and column line. Throws OutputError.
  TraceWriter(std::filesystem::path path, const TraceHeader& header, std::vector<std::string> columns);

  const std::vector<std::string>& columns() const { return columns_; }
  // One value per column, in column order. The first column (t_s) is printed with 12
  // significant digits, the others with 9 (deterministic: the same doubles give the same bytes).
  void write_row(std::span<const double> values);
  long long rows() const { return rows_; }

  // Flushes and closes the temporary file; throws OutputError on any write error.
  void close() { out_.close(); }
  // Renames the temporary file over <path> (closes first if needed). Throws OutputError.
  void commit() { out_.commit(); }
  // For committing the trace together with other outputs (commit_together).
  PendingFile& output() { return out_; }
  const std::filesystem::path& path() const { return out_.path(); }

 private:
  PendingFile out_;
  std::vector<std::string> columns_;
  std::string line_;
  long long rows_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Reading.

// Bad or missing trace input. The message names the file, and the line and column where known.
struct TraceError : std::runtime_error {
  using std::runtime_error::runtime_error;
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
  // count, a malformed or non-finite number, or a time not after the previous row's (naming file,
  // line and column): a trace is finite samples in increasing time, or it is refused.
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
  void check_time_order();
  void parse_header_comment(std::string_view line);

  std::filesystem::path path_;
  std::ifstream in_;
  TraceHeader header_;
  std::vector<std::string> columns_;
  std::vector<double> values_;
  std::size_t time_column_ = 0;
  double previous_time_ = 0.0;
  bool has_previous_ = false;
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

}  // namespace animat::scenes
