// The checkpoint text (docs/evolution.md, "Checkpoint format"): line-oriented, versioned, exact,
// and closed by a byte count and an FNV-1a checksum so that a truncated or damaged file is
// refused instead of resumed from.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "animat/ga/algorithm.hpp"
#include "animat/ga/hash.hpp"
#include "animat/ga/number_text.hpp"

namespace animat::ga {
namespace {

constexpr std::string_view kMagic = "animat-ga-checkpoint";
constexpr int kVersion = 1;

// Metric names and failure reasons are single tokens: bytes that are not printable ASCII, the
// space and '%' become %XX; the empty string is "-", and a literal "-" is "%2D".
std::string escape(std::string_view s) {
  if (s.empty()) return "-";
  if (s == "-") return "%2D";
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c <= 0x20 || c >= 0x7f || c == '%') {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else {
      out += ch;
    }
  }
  return out;
}

class Reader {
 public:
  explicit Reader(std::string_view body) : rest_(body) {}

  // The next line split at single spaces, its first token checked against `key`.
  std::vector<std::string_view> line(std::string_view key) {
    if (rest_.empty()) fail("expected a '" + std::string(key) + "' line, the checkpoint ends");
    ++line_no_;
    const auto nl = rest_.find('\n');
    const std::string_view text = rest_.substr(0, nl);
    rest_.remove_prefix(nl + 1);
    std::vector<std::string_view> tokens;
    std::size_t start = 0;
    while (true) {
      const auto sp = text.find(' ', start);
      tokens.push_back(text.substr(start, sp == std::string_view::npos ? std::string_view::npos : sp - start));
      if (sp == std::string_view::npos) break;
      start = sp + 1;
    }
    if (tokens[0] != key) fail("expected '" + std::string(key) + "', found '" + std::string(tokens[0]) + "'");
    return tokens;
  }

  // A line "key value" with exactly one value.
  std::string_view value(std::string_view key) {
    const auto t = line(key);
    if (t.size() != 2) fail(std::string(key) + ": expected one value, found " + std::to_string(t.size() - 1));
    return t[1];
  }

  std::uint64_t count(std::string_view key, std::string_view token, int base = 10) {
    std::uint64_t v = 0;
    const auto r = std::from_chars(token.data(), token.data() + token.size(), v, base);
    if (token.empty() || r.ec != std::errc() || r.ptr != token.data() + token.size())
      fail(std::string(key) + ": '" + std::string(token) + "' is not a " + (base == 16 ? "hexadecimal " : "") +
           "non-negative integer");
    return v;
  }

  std::size_t size(std::string_view key, std::string_view token) {
    const std::uint64_t v = count(key, token);
    if (v > static_cast<std::uint64_t>(SIZE_MAX)) fail(std::string(key) + ": " + std::string(token) + " is too large");
    return static_cast<std::size_t>(v);
  }

  double real(std::string_view key, std::string_view token) {
    double v = 0.0;
    const auto r = std::from_chars(token.data(), token.data() + token.size(), v);
    if (token.empty() || r.ec != std::errc() || r.ptr != token.data() + token.size() || !std::isfinite(v))
      fail(std::string(key) + ": '" + std::string(token) + "' is not a finite number");
    return v;
  }

  // A metric: any value the checkpoint writes, NaN (a quantity a run could not measure) and
  // infinities included.
  double measured(std::string_view key, std::string_view token) {
    double v = 0.0;
    const auto r = std::from_chars(token.data(), token.data() + token.size(), v);
    if (token.empty() || r.ec != std::errc() || r.ptr != token.data() + token.size())
      fail(std::string(key) + ": '" + std::string(token) + "' is not a number");
    return v;
  }

  std::string unescape(std::string_view key, std::string_view token) {
    if (token == "-") return "";
    if (token.empty()) fail(std::string(key) + ": empty token");
    std::string out;
    for (std::size_t i = 0; i < token.size(); ++i) {
      if (token[i] != '%') {
        out += token[i];
        continue;
      }
      if (i + 2 >= token.size())
        fail(std::string(key) + ": '%' without two hex digits in '" + std::string(token) + "'");
      const std::uint64_t c = count(key, token.substr(i + 1, 2), 16);
      out += static_cast<char>(c);
      i += 2;
    }
    return out;
  }

  bool at_end() const { return rest_.empty(); }

  [[noreturn]] void fail(const std::string& why) const {
    throw CheckpointError("checkpoint line " + std::to_string(line_no_) + ": " + why);
  }

 private:
  std::string_view rest_;
  std::size_t line_no_ = 0;
};

// Splits off and checks the end line; returns the body it vouches for.
std::string_view checked_body(std::string_view text) {
  if (text.empty()) throw CheckpointError("checkpoint: empty (0 bytes)");
  if (text.back() != '\n')
    throw CheckpointError("checkpoint truncated: it stops in the middle of a line (" + std::to_string(text.size()) +
                          " bytes, no end line)");
  const auto prev = text.find_last_of('\n', text.size() - 2);
  const std::size_t end_start = prev == std::string_view::npos ? 0 : prev + 1;
  const std::string_view end_line = text.substr(end_start, text.size() - 1 - end_start);
  const std::string_view body = text.substr(0, end_start);
  if (end_line.substr(0, 4) != "end ")
    throw CheckpointError("checkpoint truncated: no end line (the last of its " + std::to_string(text.size()) +
                          " bytes is not 'end <bytes> <checksum>')");
  const std::string_view fields = end_line.substr(4);
  const auto sp = fields.find(' ');
  std::uint64_t length = 0, sum = 0;
  const std::string_view len_text = fields.substr(0, sp);
  const std::string_view sum_text = sp == std::string_view::npos ? std::string_view() : fields.substr(sp + 1);
  const auto r1 = std::from_chars(len_text.data(), len_text.data() + len_text.size(), length);
  const auto r2 = std::from_chars(sum_text.data(), sum_text.data() + sum_text.size(), sum, 16);
  if (len_text.empty() || r1.ec != std::errc() || r1.ptr != len_text.data() + len_text.size() ||
      sum_text.size() != 16 || r2.ec != std::errc() || r2.ptr != sum_text.data() + sum_text.size())
    throw CheckpointError("checkpoint: malformed end line '" + std::string(end_line) +
                          "' (expected 'end <bytes> <16 hex digits>')");
  if (length != body.size())
    throw CheckpointError("checkpoint truncated or damaged: the end line vouches for " + std::to_string(length) +
                          " bytes, " + std::to_string(body.size()) + " precede it");
  if (fnv1a64(body) != sum)
    throw CheckpointError("checkpoint corrupted: checksum " + hex64(fnv1a64(body)) + " of its " +
                          std::to_string(body.size()) + " bytes does not match " + std::string(sum_text) +
                          " in the end line");
  return body;
}

// The parameter lines, validated.
GaParameters read_parameters(Reader& in) {
  const std::string_view version = in.value(kMagic);
  if (version != std::to_string(kVersion))
    in.fail("format version " + std::string(version) + " is not supported (this build reads version " +
            std::to_string(kVersion) + ")");
  GaParameters p;
  p.population = in.size("population", in.value("population"));
  p.children = in.size("children", in.value("children"));
  p.p_xover = in.real("p_xover", in.value("p_xover"));
  p.p_mut = in.real("p_mut", in.value("p_mut"));
  p.mutation_range = in.real("mutation_range", in.value("mutation_range"));
  p.generations = in.size("generations", in.value("generations"));
  p.selection_pressure = in.real("selection_pressure", in.value("selection_pressure"));
  p.seed = in.count("seed", in.value("seed"));
  try {
    validate(p);
  } catch (const GaError& e) {
    throw CheckpointError(std::string("checkpoint: ") + e.what());
  }
  return p;
}

std::size_t read_dimension(Reader& in) {
  const std::size_t d = in.size("dimension", in.value("dimension"));
  if (d == 0 || d > kMaxDimension)
    in.fail("dimension " + std::to_string(d) + ": must be in [1, " + std::to_string(kMaxDimension) + "]");
  return d;
}

// Bytes of a number as exact_text writes it (the shortest exact form: at most 24), and of a count.
constexpr std::uint64_t kNumberBytes = 32;
constexpr std::uint64_t kCountBytes = 20;
// The lines ahead of the members (magic, parameters, counters, random state: about 450 bytes)
// and the end line.
constexpr std::uint64_t kHeadBytes = 1024;
constexpr std::uint64_t kEndLineBytes = 64;

}  // namespace

std::uint64_t checkpoint_size_bound(const GaParameters& params, std::size_t dimension) {
  // One member: its individual, genes, metrics and failed lines, every token at its longest (an
  // escaped byte is 3). With population and dimension at most 10^6 no product overflows.
  const std::uint64_t member = (11 + kCountBytes + 1 + kNumberBytes + 1) + (5 + dimension * (1 + kNumberBytes) + 1) +
                               (8 + kCountBytes + kMaxMetrics * (1 + 3 * kMaxMetricNameBytes + 1 + kNumberBytes) + 1) +
                               (9 + 3 * kMaxFailureReasonBytes + 1);
  return kHeadBytes + params.population * member + kEndLineBytes;
}

std::uint64_t checkpoint_size_bound(std::string_view head) {
  // Up to its last whole line: the lines the bound needs come first.
  const auto nl = head.rfind('\n');
  Reader in(nl == std::string_view::npos ? std::string_view() : head.substr(0, nl + 1));
  const GaParameters p = read_parameters(in);
  return checkpoint_size_bound(p, read_dimension(in));
}

std::string GeneticAlgorithm::checkpoint() const {
  if (!initialised_) throw GaError("GA: nothing to checkpoint before init");
  std::string b;
  auto line = [&b](std::string_view key, const std::string& value) {
    b += key;
    b += ' ';
    b += value;
    b += '\n';
  };
  line(kMagic, std::to_string(kVersion));
  line("population", std::to_string(params_.population));
  line("children", std::to_string(params_.children));
  line("p_xover", exact_text(params_.p_xover));
  line("p_mut", exact_text(params_.p_mut));
  line("mutation_range", exact_text(params_.mutation_range));
  line("generations", std::to_string(params_.generations));
  line("selection_pressure", exact_text(params_.selection_pressure));
  line("seed", std::to_string(params_.seed));
  line("dimension", std::to_string(dimension_));
  line("generation", std::to_string(generation_));
  line("evaluations", std::to_string(evaluations_));
  const auto& s = rng_.state();
  line("random", hex64(s[0]) + ' ' + hex64(s[1]) + ' ' + hex64(s[2]) + ' ' + hex64(s[3]));
  for (const auto& m : population_) {
    line("individual", std::to_string(m.id) + ' ' + exact_text(m.result.fitness));
    std::string genes;
    for (std::size_t k = 0; k < m.genome.size(); ++k) {
      if (k > 0) genes += ' ';
      genes += exact_text(m.genome[k]);
    }
    line("genes", genes);
    std::string metrics = std::to_string(m.result.metrics.size());
    for (const auto& [name, value] : m.result.metrics) metrics += ' ' + escape(name) + ' ' + exact_text(value);
    line("metrics", metrics);
    std::string failed = m.result.failed ? "1" : "0";
    if (m.result.failed) failed += ' ' + escape(m.result.failure_reason);
    line("failed", failed);
  }
  b += "end " + std::to_string(b.size()) + ' ' + hex64(fnv1a64(b)) + '\n';
  return b;
}

GeneticAlgorithm GeneticAlgorithm::from_checkpoint(std::string_view text) {
  Reader in(checked_body(text));
  const GaParameters p = read_parameters(in);
  GeneticAlgorithm ga(p);
  ga.initialised_ = true;
  ga.dimension_ = read_dimension(in);
  ga.generation_ = in.size("generation", in.value("generation"));
  if (ga.generation_ > p.generations)
    in.fail("generation " + std::to_string(ga.generation_) +
            " is beyond generations = " + std::to_string(p.generations));
  ga.evaluations_ = in.count("evaluations", in.value("evaluations"));
  const std::uint64_t expected = static_cast<std::uint64_t>(p.population) +
                                 static_cast<std::uint64_t>(ga.generation_) * static_cast<std::uint64_t>(p.children);
  if (ga.evaluations_ != expected)
    in.fail("evaluations = " + std::to_string(ga.evaluations_) +
            ", but population + generation · children = " + std::to_string(expected));
  const auto words = in.line("random");
  if (words.size() != 5) in.fail("random: expected 4 state words, found " + std::to_string(words.size() - 1));
  Random::State state{};
  for (std::size_t k = 0; k < 4; ++k) {
    if (words[k + 1].size() != 16)
      in.fail("random: state word '" + std::string(words[k + 1]) + "' is not 16 hex digits");
    state[k] = in.count("random", words[k + 1], 16);
  }
  try {
    ga.rng_ = Random::from_state(state);
  } catch (const std::invalid_argument& e) {
    in.fail(e.what());
  }

  ga.population_.resize(p.population);
  for (std::size_t i = 0; i < p.population; ++i) {
    Individual& m = ga.population_[i];
    const auto head = in.line("individual");
    if (head.size() != 3) in.fail("individual: expected '<id> <fitness>'");
    m.id = in.count("individual id", head[1]);
    if (m.id >= ga.evaluations_)
      in.fail("individual id " + std::to_string(m.id) +
              " is not below evaluations = " + std::to_string(ga.evaluations_));
    m.result.fitness = in.real("individual fitness", head[2]);
    const auto genes = in.line("genes");
    if (genes.size() != ga.dimension_ + 1)
      in.fail("genes: expected " + std::to_string(ga.dimension_) + " genes, found " + std::to_string(genes.size() - 1));
    m.genome.resize(ga.dimension_);
    for (std::size_t k = 0; k < ga.dimension_; ++k) {
      m.genome[k] = in.real("genes", genes[k + 1]);
      if (!(m.genome[k] >= kGeneMin && m.genome[k] <= kGeneMax))
        in.fail("genes: gene " + std::to_string(k) + " = " + std::string(genes[k + 1]) + " is outside [0, 1]");
    }
    const auto metrics = in.line("metrics");
    if (metrics.size() < 2) in.fail("metrics: expected a count");
    const std::uint64_t nm = in.count("metrics", metrics[1]);
    // Compared without arithmetic on the count, which a crafted file may set near 2^64.
    const std::size_t pair_tokens = metrics.size() - 2;
    if (pair_tokens % 2 != 0 || pair_tokens / 2 != nm)
      in.fail("metrics: the count says " + std::to_string(nm) + " pairs, the line has " +
              std::to_string(metrics.size() - 2) + " tokens");
    for (std::uint64_t k = 0; k < nm; ++k)
      m.result.metrics.emplace_back(in.unescape("metrics", metrics[2 + 2 * k]),
                                    in.measured("metrics", metrics[3 + 2 * k]));
    const auto failed = in.line("failed");
    if (failed.size() == 2 && failed[1] == "0") {
      m.result.failed = false;
    } else if (failed.size() == 3 && failed[1] == "1") {
      m.result.failed = true;
      m.result.failure_reason = in.unescape("failed", failed[2]);
    } else {
      in.fail("failed: expected '0' or '1 <reason>'");
    }
    if (i > 0 && !fitter(ga.population_[i - 1], m))
      in.fail("individual " + std::to_string(m.id) + " is out of rank order (the population is stored best first)");
  }
  if (!in.at_end()) in.fail("unexpected lines after the " + std::to_string(p.population) + " individuals");
  return ga;
}

}  // namespace animat::ga
