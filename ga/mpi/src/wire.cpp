#include "animat/ga/mpi/wire.hpp"

#include <bit>
#include <cstring>

namespace animat::ga::mpi {
namespace {

// Each message starts with its own tag byte, so a message decoded as the wrong kind is refused
// rather than misread.
constexpr char kProblem = 'P';
constexpr char kWork = 'W';
constexpr char kResult = 'R';
constexpr char kAck = 'A';

class Writer {
 public:
  explicit Writer(char kind) { out_.push_back(kind); }
  void u64(std::uint64_t v) {
    for (int b = 0; b < 8; ++b) out_.push_back(static_cast<char>(static_cast<unsigned char>(v >> (8 * b))));
  }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void flag(bool b) { out_.push_back(b ? char{1} : char{0}); }
  void str(std::string_view s) {
    u64(s.size());
    out_.append(s);
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(std::string_view bytes, char kind, const char* what) : in_(bytes), what_(what) {
    if (in_.empty() || in_[0] != kind) fail("not a " + std::string(what) + " message");
    pos_ = 1;
  }
  std::uint64_t u64() {
    need(8);
    std::uint64_t v = 0;
    for (int b = 0; b < 8; ++b)
      v |= std::uint64_t{static_cast<unsigned char>(in_[pos_ + static_cast<std::size_t>(b)])} << (8 * b);
    pos_ += 8;
    return v;
  }
  double f64() { return std::bit_cast<double>(u64()); }
  // A count of items of at least `min_bytes` each: refused when the rest of the message cannot
  // hold them, so a damaged count never makes the reader allocate wildly.
  std::size_t count(std::size_t min_bytes) {
    const std::uint64_t n = u64();
    if (min_bytes > 0 && n > (in_.size() - pos_) / min_bytes)
      fail("count " + std::to_string(n) + " exceeds the message");
    return static_cast<std::size_t>(n);
  }
  std::string str() {
    const std::size_t n = count(1);
    need(n);
    std::string s(in_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  bool flag() {
    need(1);
    const char c = in_[pos_++];
    if (c != 0 && c != 1) fail("flag byte is neither 0 nor 1");
    return c == 1;
  }
  void end() const {
    if (pos_ != in_.size()) fail(std::to_string(in_.size() - pos_) + " trailing bytes");
  }

 private:
  void need(std::size_t n) const {
    if (in_.size() - pos_ < n) fail("cut short at byte " + std::to_string(pos_));
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw WireError(std::string("MPI ") + what_ + " message (" + std::to_string(in_.size()) + " bytes): " + why);
  }
  std::string_view in_;
  const char* what_;
  std::size_t pos_ = 0;
};

}  // namespace

std::string encode(const ProblemMessage& m) {
  Writer w(kProblem);
  w.u64(m.id);
  w.str(m.description.kind);
  w.str(m.description.data);
  return w.take();
}

std::string encode(const WorkMessage& m) {
  Writer w(kWork);
  w.u64(m.problem_id);
  w.u64(m.first);
  w.u64(m.genomes.size());
  for (const Genome& g : m.genomes) {
    w.u64(g.size());
    for (double x : g) w.f64(x);
  }
  return w.take();
}

std::string encode(const ResultMessage& m) {
  Writer w(kResult);
  w.u64(m.first);
  w.u64(m.results.size());
  for (const EvaluationResult& r : m.results) {
    w.f64(r.fitness);
    w.u64(r.metrics.size());
    for (const auto& [name, value] : r.metrics) {
      w.str(name);
      w.f64(value);
    }
    w.flag(r.failed);
    w.str(r.failure_reason);
  }
  return w.take();
}

std::string encode(const AckMessage& m) {
  Writer w(kAck);
  w.str(m.error);
  return w.take();
}

ProblemMessage decode_problem(std::string_view bytes) {
  Reader r(bytes, kProblem, "problem");
  ProblemMessage m;
  m.id = r.u64();
  m.description.kind = r.str();
  m.description.data = r.str();
  r.end();
  return m;
}

WorkMessage decode_work(std::string_view bytes) {
  Reader r(bytes, kWork, "work");
  WorkMessage m;
  m.problem_id = r.u64();
  m.first = r.u64();
  m.genomes.resize(r.count(8));
  for (Genome& g : m.genomes) {
    g.resize(r.count(8));
    for (double& x : g) x = r.f64();
  }
  r.end();
  return m;
}

ResultMessage decode_result(std::string_view bytes) {
  Reader r(bytes, kResult, "result");
  ResultMessage m;
  m.first = r.u64();
  m.results.resize(r.count(8 + 8 + 1 + 8));
  for (EvaluationResult& e : m.results) {
    e.fitness = r.f64();
    e.metrics.resize(r.count(8 + 8));
    for (auto& [name, value] : e.metrics) {
      name = r.str();
      value = r.f64();
    }
    e.failed = r.flag();
    e.failure_reason = r.str();
  }
  r.end();
  return m;
}

AckMessage decode_ack(std::string_view bytes) {
  Reader r(bytes, kAck, "acknowledgement");
  AckMessage m;
  m.error = r.str();
  r.end();
  return m;
}

}  // namespace animat::ga::mpi
