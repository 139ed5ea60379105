// The run directory's checkpoint envelope (docs/evolution.md, section 3.1): a line-oriented text
// whose sections carry their byte counts and whose last line vouches for the rest.
#include <charconv>
#include <cstdio>
#include <system_error>

#include "animat/scenes/jobs.hpp"
#include "animat/ga/algorithm.hpp"
#include "animat/ga/hash.hpp"
#include "animat/scenes/io/read_file.hpp"
#include "animat/scenes/problem.hpp"

namespace animat::scenes::jobs {
using ga::fnv1a64;
using ga::hex64;
namespace {

constexpr std::string_view kMagic = "animat-run-checkpoint 2";
constexpr std::string_view kOlderMagic = "animat-evolve-checkpoint 1";

void append_blob(std::string& out, std::string_view name, std::string_view bytes) {
  out += name;
  out += ' ' + std::to_string(bytes.size()) + '\n';
  out += bytes;
  out += '\n';
}

std::optional<std::uint64_t> decimal(std::string_view t) {
  std::uint64_t v = 0;
  if (t.empty() || (t.size() > 1 && t[0] == '0')) return std::nullopt;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size()) return std::nullopt;
  return v;
}

std::optional<std::uint64_t> hexadecimal(std::string_view t) {
  std::uint64_t v = 0;
  if (t.size() != 16) return std::nullopt;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v, 16);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size()) return std::nullopt;
  return v;
}

JobError refusal(const std::filesystem::path& file, const std::string& why) {
  return JobError(file.string() + ": not a checkpoint that can be resumed (" + why +
                  "); it is kept as it is: move its run directory away to start that run again");
}

// The magic line, or the refusal that says what the text is instead.
void check_magic(std::string_view text, const std::filesystem::path& file) {
  if (text.substr(0, kOlderMagic.size() + 1) == std::string(kOlderMagic) + '\n')
    throw refusal(file, "format 1 of an earlier animat, which kept the whole log inside; resume it with that version");
  if (text.substr(0, kMagic.size() + 1) != std::string(kMagic) + '\n') {
    if (text.empty()) throw refusal(file, "empty file");
    throw refusal(file, "it does not start with '" + std::string(kMagic) + "'");
  }
}

// The envelope's lines around its spec (stage, spec count; log, ga count) fit in this many bytes,
// and its end line in kEndLineBytes.
constexpr std::size_t kLinesBytes = 1024;
constexpr std::uint64_t kEndLineBytes = 64;

std::string read_head(const std::filesystem::path& file, std::size_t bytes) {
  try {
    return io::read_file_head(file, bytes, "checkpoint");
  } catch (const io::ReadError& e) {
    throw JobError(e.what());
  }
}

}  // namespace

std::uint64_t checkpoint_size_bound(const std::filesystem::path& file) {
  std::string head = read_head(file, kLinesBytes);
  check_magic(head, file);
  std::size_t at = kMagic.size() + 1;
  auto line = [&](std::string_view what) {
    const auto nl = head.find('\n', at);
    if (nl == std::string::npos) throw refusal(file, "no " + std::string(what) + " line where one belongs");
    const std::string_view l = std::string_view(head).substr(at, nl - at);
    at = nl + 1;
    return l;
  };
  // "<name> <bytes>", name being "spec" or "ga".
  auto count = [&](std::string_view name, std::string_view form) {
    const std::string_view l = line(form);
    const bool named = l.size() > name.size() && l.substr(0, name.size()) == name && l[name.size()] == ' ';
    const auto n = named ? decimal(l.substr(name.size() + 1)) : std::nullopt;
    if (!n) throw refusal(file, "expected " + std::string(form) + ", found '" + std::string(l.substr(0, 80)) + "'");
    return *n;
  };
  line("stage");
  const std::uint64_t spec = count("spec", "'spec <bytes>'");
  if (spec > kMaxStageSpecBytes)
    throw refusal(file, "its spec section is " + std::to_string(spec) + " bytes; a stage spec has at most " +
                            io::byte_limit_text(kMaxStageSpecBytes));
  // The spec is bounded now: the text up to the GA's parameter lines is read with it.
  const std::size_t spec_end = at + static_cast<std::size_t>(spec);
  head = read_head(file, spec_end + 1 + kLinesBytes + ga::kCheckpointHeadBytes);
  if (head.size() <= spec_end || head[spec_end] != '\n') throw refusal(file, "its spec section is cut off");
  at = spec_end + 1;
  line("'log <bytes> <checksum>'");
  const std::uint64_t ga_bytes = count("ga", "'ga <bytes>'");
  std::uint64_t ga_bound = 0;
  try {
    ga_bound = ga::checkpoint_size_bound(std::string_view(head).substr(at));
  } catch (const ga::CheckpointError& e) {
    throw refusal(file, std::string("its ga section: ") + e.what());
  }
  if (ga_bytes > ga_bound)
    throw refusal(file, "its ga section is " + std::to_string(ga_bytes) +
                            " bytes; its own population and genes allow at most " + std::to_string(ga_bound));
  return at + ga_bound + 1 + kEndLineBytes;
}

RunCheckpoint read_checkpoint(const std::filesystem::path& file) {
  const std::uint64_t bound = checkpoint_size_bound(file);
  try {
    return parse_checkpoint(io::read_file(file, bound, "checkpoint"), file);
  } catch (const io::ReadError& e) {
    throw JobError(std::string(e.what()) + ", the most its own spec, population and genes can fill");
  }
}

std::string checkpoint_text(const RunCheckpoint& c) {
  std::string b = std::string(kMagic) + '\n';
  b += "stage " + c.stage + '\n';
  append_blob(b, "spec", c.spec);
  b += "log " + std::to_string(c.log_bytes) + ' ' + hex64(c.log_checksum) + '\n';
  append_blob(b, "ga", c.ga);
  b += "end " + std::to_string(b.size()) + ' ' + hex64(fnv1a64(b)) + '\n';
  return b;
}

RunCheckpoint parse_checkpoint(std::string_view text, const std::filesystem::path& file) {
  auto bad = [&](const std::string& why) { return refusal(file, why); };
  check_magic(text, file);
  // The last line: end <bytes> <checksum> over everything before it.
  if (text.back() != '\n') throw bad("truncated: no final line");
  const auto last = text.rfind('\n', text.size() - 2);
  const std::string_view tail = text.substr(last + 1, text.size() - last - 2);
  const std::string_view body = text.substr(0, last + 1);
  const auto sp = tail.find(' ', 4);
  if (tail.substr(0, 4) != "end " || sp == std::string_view::npos)
    throw bad("truncated: the last line is not 'end <bytes> <checksum>'");
  const auto bytes = decimal(tail.substr(4, sp - 4));
  const auto sum = hexadecimal(tail.substr(sp + 1));
  if (!bytes || !sum) throw bad("truncated: the last line is not 'end <bytes> <checksum>'");
  if (*bytes != body.size())
    throw bad("truncated or extended: " + std::to_string(body.size()) + " bytes before the end line, which says " +
              std::to_string(*bytes));
  if (fnv1a64(body) != *sum)
    throw bad("corrupted: checksum " + hex64(fnv1a64(body)) + ", the end line says " + hex64(*sum));

  RunCheckpoint c;
  std::size_t at = kMagic.size() + 1;
  auto line = [&]() {
    const auto nl = body.find('\n', at);
    if (nl == std::string_view::npos) throw bad("a line is cut off");
    const std::string_view l = body.substr(at, nl - at);
    at = nl + 1;
    return l;
  };
  // "<name> <count>" then exactly that many bytes and a newline; the count is compared with what
  // is left before any arithmetic on it, so no count can overflow.
  auto blob = [&](std::string_view name) {
    const std::string_view head = line();
    if (head.substr(0, name.size() + 1) != std::string(name) + ' ')
      throw bad("expected '" + std::string(name) + " <bytes>', found '" + std::string(head.substr(0, 80)) + "'");
    const auto n = decimal(head.substr(name.size() + 1));
    if (!n) throw bad("bad byte count in '" + std::string(head.substr(0, 80)) + "'");
    const std::size_t left = body.size() - at;
    if (*n >= left || body[at + static_cast<std::size_t>(*n)] != '\n')
      throw bad("section '" + std::string(name) + "' is cut off (" + std::to_string(*n) + " bytes, " +
                std::to_string(left) + " left)");
    std::string v(body.substr(at, static_cast<std::size_t>(*n)));
    at += static_cast<std::size_t>(*n) + 1;
    return v;
  };
  const std::string_view stage = line();
  if (stage.substr(0, 6) != "stage ")
    throw bad("expected 'stage <name>', found '" + std::string(stage.substr(0, 80)) + "'");
  c.stage = std::string(stage.substr(6));
  c.spec = blob("spec");
  const std::string_view log = line();
  const auto log_sp = log.find(' ', 4);
  const auto log_bytes = log.substr(0, 4) == "log " && log_sp != std::string_view::npos
                             ? decimal(log.substr(4, log_sp - 4))
                             : std::nullopt;
  const auto log_sum = log_bytes ? hexadecimal(log.substr(log_sp + 1)) : std::nullopt;
  if (!log_bytes || !log_sum)
    throw bad("expected 'log <bytes> <checksum>', found '" + std::string(log.substr(0, 80)) + "'");
  c.log_bytes = *log_bytes;
  c.log_checksum = *log_sum;
  c.ga = blob("ga");
  if (at != body.size()) throw bad("unexpected text after the ga section");
  return c;
}

}  // namespace animat::scenes::jobs
