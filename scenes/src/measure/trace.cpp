#include "animat/scenes/trace.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <initializer_list>

#include "animat/ga/number_text.hpp"
#include "animat/scenes/interrupt.hpp"
#include "animat/scenes/io/read_file.hpp"
#include "animat/scenes/text.hpp"

namespace animat::scenes {
namespace cols = trace_columns;

// ---------------------------------------------------------------------------------------------
// Column names.

namespace trace_columns {
namespace {
std::string format(const char* pattern, int index) {
  char buf[48];
  std::snprintf(buf, sizeof buf, pattern, index);
  return buf;
}
}  // namespace

std::string mn_left(int segment) { return format("mn_left_%03d", segment); }
std::string mn_right(int segment) { return format("mn_right_%03d", segment); }
std::string link_x(int link) { return format("link%02d_x_m", link); }
std::string link_y(int link) { return format("link%02d_y_m", link); }
std::string link_theta(int link) { return format("link%02d_theta_rad", link); }
std::string joint_angle(int joint) { return format("joint%02d_rad", joint); }
std::string limb_stance(int limb) { return format("limb%d_stance", limb); }
}  // namespace trace_columns

int TraceHeader::trunk_link_count() const {
  return static_cast<int>(
      std::count_if(links.begin(), links.end(), [](const TraceLink& l) { return l.kind == engine::LinkKind::Trunk; }));
}

// ---------------------------------------------------------------------------------------------
// Writing.

TraceWriter::TraceWriter(std::filesystem::path path, const TraceHeader& header, std::vector<std::string> columns)
    : out_(std::move(path)), columns_(std::move(columns)) {
  if (columns_.empty() || columns_.front() != cols::kTime)
    throw std::invalid_argument("TraceWriter: the first column must be " + std::string(cols::kTime));
  std::string h(cols::kMagic);
  h += "\n# sample_interval_s=" + ga::rounded_text(header.sample_interval_s, 12) + "\n";
  h += "# scene=" + header.scene + "\n";
  if (!header.backend.empty()) h += "# backend=" + header.backend + "\n";
  if (!header.medium.empty()) h += "# medium=" + header.medium + "\n";
  for (const auto& l : header.links)
    h += "# link=" + std::to_string(l.index) + "," + engine::to_string(l.kind) + "," + ga::rounded_text(l.length_m, 9) +
         "," + ga::rounded_text(l.width_m, 9) + "\n";
  for (const auto& l : header.limbs)
    h += "# limb=" + std::to_string(l.index) + "," + std::to_string(l.link) + "," + engine::to_string(l.side) + "," +
         engine::to_string(l.girdle) + "\n";
  for (size_t i = 0; i < columns_.size(); ++i) h += (i ? "," : "") + columns_[i];
  h += "\n";
  out_.write(h);
}

void TraceWriter::write_row(std::span<const double> values) {
  if (values.size() != columns_.size())
    throw std::invalid_argument("TraceWriter: row has " + std::to_string(values.size()) + " values for " +
                                std::to_string(columns_.size()) + " columns");
  line_.clear();
  for (size_t i = 0; i < values.size(); ++i) {
    if (i) line_ += ',';
    ga::append_rounded_text(line_, values[i], i == 0 ? 12 : 9);
  }
  line_ += '\n';
  out_.write(line_);
  ++rows_;
}

// ---------------------------------------------------------------------------------------------
// Reading.

namespace {

// The value whose engine::to_string is `word`, if any.
template <class Enum>
std::optional<Enum> from_word(std::string_view word, std::initializer_list<Enum> values) {
  for (Enum v : values)
    if (word == engine::to_string(v)) return v;
  return std::nullopt;
}

// A trace is streamed, so its size costs time, not memory; this bound only keeps a mistaken input
// from running for hours. A 100 s run sampled every millisecond with 400 columns is about 400 MB.
constexpr std::uintmax_t kMaxTraceBytes = 16ull << 30;

bool parse_double(std::string_view field, double& out) {
  const auto v = text::parse_number(text::trim(field));
  if (v) out = *v;
  return v.has_value();
}

bool parse_int(std::string_view field, int& out) {
  const auto v = text::parse_int(text::trim(field));
  if (v) out = *v;
  return v.has_value();
}

}  // namespace

TraceReader::TraceReader(const std::filesystem::path& path) : path_(path) {
  std::error_code ec;
  if (!std::filesystem::exists(path_, ec)) throw TraceError("trace '" + path_.string() + "' does not exist");
  if (std::filesystem::is_directory(path_, ec)) {
    // A run directory names its trace well enough.
    if (!std::filesystem::is_regular_file(path_ / "trace.csv", ec))
      throw TraceError("trace '" + path_.string() + "' is a directory without a trace.csv inside");
    path_ /= "trace.csv";
  }
  // A FIFO or a device would block the open or never end.
  try {
    io::require_regular_file(path_, "trace");
  } catch (const io::ReadError& e) {
    throw TraceError(std::string("trace ") + e.what());
  }
  if (const auto size = std::filesystem::file_size(path_, ec); !ec && size > kMaxTraceBytes)
    throw TraceError("trace " + path_.string() + ": is " + std::to_string(size) + " bytes; a trace may be at most " +
                     io::byte_limit_text(kMaxTraceBytes));
  in_.open(path_);
  if (!in_) throw TraceError("cannot open trace '" + path_.string() + "': " + std::strerror(errno));

  bool magic_seen = false;
  while (std::getline(in_, line_)) {
    ++line_number_;
    std::string_view line = text::trim(line_);
    if (line.empty()) continue;
    if (line.front() != '#') break;
    if (!magic_seen) {
      if (line != cols::kMagic)
        fail("expected the first line '" + std::string(cols::kMagic) + "', found '" + std::string(line) + "'");
      magic_seen = true;
      continue;
    }
    parse_header_comment(line);
  }
  if (!magic_seen) {
    if (line_number_ == 0 || text::trim(line_).empty()) throw TraceError("trace '" + path_.string() + "' is empty");
    fail("expected the first line '" + std::string(cols::kMagic) + "', found '" + std::string(text::trim(line_)) + "'");
  }
  std::string_view header_line = text::trim(line_);
  if (header_line.empty() || header_line.front() == '#') fail("no column line after the header comments");
  for (auto name : text::split(header_line, ',')) columns_.emplace_back(text::trim(name));
  auto t = find_column(cols::kTime);
  if (!t) fail("the column line has no '" + std::string(cols::kTime) + "' column");
  time_column_ = *t;
  values_.assign(columns_.size(), 0.0);

  for (std::size_t i = 0; i < header_.links.size(); ++i)
    if (header_.links[i].index != static_cast<int>(i))
      throw TraceError(path_.string() + ": header links must be numbered 0, 1, 2, ... in order; link " +
                       std::to_string(i) + " is numbered " + std::to_string(header_.links[i].index));
  for (const auto& limb : header_.limbs)
    if (limb.link < 0 || limb.link >= static_cast<int>(header_.links.size()) ||
        header_.links[limb.link].kind != engine::LinkKind::Limb)
      throw TraceError(path_.string() + ": limb " + std::to_string(limb.index) + " names link " +
                       std::to_string(limb.link) + ", which is not a limb link of the header (links 0.." +
                       std::to_string(header_.links.size()) + ")");
}

void TraceReader::parse_header_comment(std::string_view line) {
  line.remove_prefix(1);
  line = text::trim(line);
  auto eq = line.find('=');
  if (eq == std::string_view::npos) return;  // free comment
  std::string_view key = text::trim(line.substr(0, eq));
  std::string_view value = text::trim(line.substr(eq + 1));
  // Words after a one-word value (as in the format document's annotated examples) are not part
  // of it; the scene is a path and may contain spaces, so it is taken whole.
  if (auto sp = value.find_first_of(" \t"); sp != std::string_view::npos && key != "scene") value = value.substr(0, sp);
  if (key == "sample_interval_s") {
    if (!parse_double(value, header_.sample_interval_s) || !(header_.sample_interval_s > 0.0))
      fail("sample_interval_s must be a number > 0 s, found '" + std::string(value) + "'");
  } else if (key == "scene") {
    header_.scene = value;
  } else if (key == "backend") {
    header_.backend = value;
  } else if (key == "medium") {
    if (value != "water" && value != "ground")
      fail("medium must be 'water' or 'ground', found '" + std::string(value) + "'");
    header_.medium = value;
  } else if (key == "link") {
    using engine::LinkKind;
    auto f = text::split(value, ',');
    TraceLink link;
    const auto kind = f.size() == 4 ? from_word(text::trim(f[1]), {LinkKind::Trunk, LinkKind::Limb}) : std::nullopt;
    if (!kind || !parse_int(f[0], link.index) || !parse_double(f[2], link.length_m) ||
        !parse_double(f[3], link.width_m) || !(link.length_m > 0.0) || !(link.width_m >= 0.0))
      fail("malformed link line: expected 'link=<i>,<trunk|limb>,<length_m > 0>,<width_m >= 0>', found 'link=" +
           std::string(value) + "'");
    link.kind = *kind;
    header_.links.push_back(link);
  } else if (key == "limb") {
    using engine::Girdle;
    using engine::Side;
    auto f = text::split(value, ',');
    TraceLimb limb;
    const auto side = f.size() == 4 ? from_word(text::trim(f[2]), {Side::Left, Side::Right}) : std::nullopt;
    const auto girdle = f.size() == 4 ? from_word(text::trim(f[3]), {Girdle::Fore, Girdle::Hind}) : std::nullopt;
    if (!side || !girdle || !parse_int(f[0], limb.index) || !parse_int(f[1], limb.link))
      fail("malformed limb line: expected 'limb=<k>,<link i>,<left|right>,<fore|hind>', found 'limb=" +
           std::string(value) + "'");
    limb.side = *side;
    limb.girdle = *girdle;
    if (limb.index != static_cast<int>(header_.limbs.size()))
      fail("limbs must be numbered 0, 1, 2, ... in order; found limb " + std::to_string(limb.index));
    header_.limbs.push_back(limb);
  }
}

std::optional<std::size_t> TraceReader::find_column(std::string_view name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i] == name) return i;
  return std::nullopt;
}

std::size_t TraceReader::column(std::string_view name) const {
  if (auto i = find_column(name)) return *i;
  throw TraceError(path_.string() + ": no column '" + std::string(name) + "' in the trace (" +
                   std::to_string(columns_.size()) + " columns)");
}

void TraceReader::fail(std::string_view what) const {
  throw TraceError(path_.string() + ":" + std::to_string(line_number_) + ": " + std::string(what));
}

bool TraceReader::read_data_line() {
  // Rendering or plotting a long trace is a long run too: it stops at the next row.
  check_interrupt();
  while (std::getline(in_, line_)) {
    ++line_number_;
    std::string_view line = text::trim(line_);
    if (line.empty() || line.front() == '#') continue;
    return true;
  }
  if (in_.bad()) throw TraceError("read error in trace '" + path_.string() + "'");
  return false;
}

bool TraceReader::next() {
  if (!read_data_line()) return false;
  parse_row();
  check_time_order();
  return true;
}

void TraceReader::check_time_order() {
  const double t = values_[time_column_];
  if (has_previous_ && !(t > previous_time_))
    fail("column '" + std::string(cols::kTime) + "' (column " + std::to_string(time_column_ + 1) + "): time " +
         ga::rounded_text(t, 12) + " s is not after the previous row's " + ga::rounded_text(previous_time_, 12) +
         " s; rows must be in strictly increasing time");
  previous_time_ = t;
  has_previous_ = true;
}

void TraceReader::parse_row() {
  std::string_view line = text::trim(line_);
  const std::size_t found = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
  if (found != columns_.size())
    fail("expected " + std::to_string(columns_.size()) + " columns, found " + std::to_string(found));
  std::size_t start = 0;
  for (std::size_t col = 0; col < columns_.size(); ++col) {
    std::size_t pos = line.find(',', start);
    std::string_view field = line.substr(start, pos == std::string_view::npos ? std::string_view::npos : pos - start);
    if (!parse_double(field, values_[col]))
      fail("column '" + columns_[col] + "' (column " + std::to_string(col + 1) + "): malformed number '" +
           std::string(text::trim(field)) + "'");
    if (!std::isfinite(values_[col]))
      fail("column '" + columns_[col] + "' (column " + std::to_string(col + 1) + "): '" +
           std::string(text::trim(field)) + "' is not a finite number");
    start = pos + 1;
  }
}

bool TraceReader::next_time_only() {
  if (!read_data_line()) return false;
  std::string_view line = text::trim(line_);
  const std::size_t found = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
  if (found != columns_.size())
    fail("expected " + std::to_string(columns_.size()) + " columns, found " + std::to_string(found));
  std::size_t start = 0;
  for (std::size_t c = 0; c < time_column_; ++c) {
    start = line.find(',', start);
    if (start == std::string_view::npos) fail("row ends before the '" + std::string(cols::kTime) + "' column");
    ++start;
  }
  std::size_t end = line.find(',', start);
  std::string_view field = line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
  const std::string where =
      "column '" + std::string(cols::kTime) + "' (column " + std::to_string(time_column_ + 1) + "): ";
  if (!parse_double(field, values_[time_column_]))
    fail(where + "malformed number '" + std::string(text::trim(field)) + "'");
  if (!std::isfinite(values_[time_column_]))
    fail(where + "'" + std::string(text::trim(field)) + "' is not a finite number");
  check_time_order();
  return true;
}

TraceTimeSpan scan_time_span(const std::filesystem::path& path) {
  TraceReader reader(path);
  TraceTimeSpan span;
  while (reader.next_time_only()) {
    if (span.rows == 0) span.first_s = reader.time();
    span.last_s = reader.time();
    ++span.rows;
  }
  return span;
}

bool BodyFrame::finite() const {
  return std::all_of(links.begin(), links.end(), [](const LinkPose& p) {
    return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.theta_rad);
  });
}

PoseColumns::PoseColumns(const TraceReader& reader) {
  const auto& header = reader.header();
  const std::string file = reader.path().string();
  if (!reader.find_column(cols::link_x(0)))
    throw TraceError(file + ": the trace has no pose columns (" + cols::link_x(0) + ", " + cols::link_y(0) + ", " +
                     cols::link_theta(0) +
                     ", ...); it was written by a scene without a body (neural-only?), so there is nothing to draw");
  if (header.links.empty())
    throw TraceError(file + ": the header lists no '# link=' lines, so the body's lengths and widths are unknown");
  for (std::size_t i = 0; i < header.links.size(); ++i) {
    const int l = static_cast<int>(i);
    links_.push_back(
        {reader.column(cols::link_x(l)), reader.column(cols::link_y(l)), reader.column(cols::link_theta(l))});
  }
  for (std::size_t k = 0; k < header.limbs.size(); ++k)
    stance_.push_back(reader.find_column(cols::limb_stance(static_cast<int>(k))));
}

BodyFrame PoseColumns::read(const TraceReader& reader) const {
  BodyFrame frame;
  frame.t_s = reader.time();
  frame.links.reserve(links_.size());
  for (const auto& c : links_) frame.links.push_back({reader.value(c.x), reader.value(c.y), reader.value(c.theta)});
  frame.stance.reserve(stance_.size());
  for (const auto& c : stance_) frame.stance.push_back(c && reader.value(*c) > 0.5);
  return frame;
}

}  // namespace animat::scenes
