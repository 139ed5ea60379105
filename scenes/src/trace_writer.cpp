#include "animat/scenes/trace_writer.hpp"

#include <cerrno>
#include <charconv>
#include <cstring>

#include "animat/scenes/output.hpp"
#include "animat/scenes/trace_columns.hpp"

namespace animat::scenes {
namespace {
std::string number(double v, int digits) {
  char buf[40];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits);
  return std::string(buf, r.ptr);
}
}  // namespace

TraceWriter::TraceWriter(std::filesystem::path path, const TraceHeader& header, std::vector<std::string> columns)
    : path_(std::move(path)), tmp_(temporary_path(path_)), columns_(std::move(columns)) {
  if (columns_.empty() || columns_.front() != trace_columns::kTime)
    throw std::invalid_argument("TraceWriter: the first column must be " + std::string(trace_columns::kTime));
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_) throw OutputError(tmp_.string() + ": cannot open for writing: " + std::strerror(errno));
  // A large stdio buffer: rows are short and many.
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 16);
  std::string h(trace_columns::kMagic);
  h += "\n# sample_interval_s=" + number(header.sample_interval_s, 12) + "\n";
  h += "# scene=" + header.scene + "\n";
  if (!header.backend.empty()) h += "# backend=" + header.backend + "\n";
  if (!header.medium.empty()) h += "# medium=" + header.medium + "\n";
  for (const auto& l : header.links)
    h += "# link=" + std::to_string(l.index) + "," + (l.limb ? "limb" : "trunk") + "," + number(l.length_m, 9) + "," +
         number(l.width_m, 9) + "\n";
  for (const auto& l : header.limbs)
    h += "# limb=" + std::to_string(l.index) + "," + std::to_string(l.link) + "," + (l.left ? "left" : "right") + "," +
         (l.fore ? "fore" : "hind") + "\n";
  for (size_t i = 0; i < columns_.size(); ++i) h += (i ? "," : "") + columns_[i];
  h += "\n";
  check(std::fwrite(h.data(), 1, h.size(), file_) == h.size(), "write failed");
}

TraceWriter::~TraceWriter() {
  if (file_) std::fclose(file_);
  if (!committed_) std::remove(tmp_.c_str());
}

void TraceWriter::check(bool ok, const char* what) {
  if (ok) return;
  int err = errno;
  if (file_) std::fclose(file_);
  file_ = nullptr;
  std::remove(tmp_.c_str());
  throw OutputError(tmp_.string() + ": " + what + ": " + std::strerror(err));
}

void TraceWriter::write_row(std::span<const double> values) {
  if (!file_) throw OutputError(tmp_.string() + ": write after close");
  if (values.size() != columns_.size())
    throw std::invalid_argument("TraceWriter: row has " + std::to_string(values.size()) + " values for " +
                                std::to_string(columns_.size()) + " columns");
  line_.clear();
  char buf[40];
  for (size_t i = 0; i < values.size(); ++i) {
    if (i) line_ += ',';
    auto r = std::to_chars(buf, buf + sizeof buf, values[i], std::chars_format::general, i == 0 ? 12 : 9);
    line_.append(buf, r.ptr);
  }
  line_ += '\n';
  check(std::fwrite(line_.data(), 1, line_.size(), file_) == line_.size(), "write failed");
  ++rows_;
}

void TraceWriter::close() {
  if (!file_) return;
  check(std::fflush(file_) == 0, "write failed");
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) {
    int err = errno;
    std::remove(tmp_.c_str());
    throw OutputError(tmp_.string() + ": write failed: " + std::strerror(err));
  }
}

void TraceWriter::commit() {
  if (committed_) return;
  close();
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) throw OutputError(path_.string() + ": cannot rename " + tmp_.string() + " into place: " + ec.message());
  committed_ = true;
}

}  // namespace animat::scenes
