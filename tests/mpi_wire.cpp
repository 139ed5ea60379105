// The MPI evaluator's messages: exact round trips (every double bit for bit) and clear refusals
// of messages that are cut short, too long, of another kind or with impossible counts.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "animat/ga/mpi/wire.hpp"

namespace {

using namespace animat::ga;
using namespace animat::ga::mpi;

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

std::string error_of(const std::string& bytes) {
  try {
    decode_result(bytes);
  } catch (const WireError& e) {
    return e.what();
  }
  return "";
}

TEST(MpiWire, ResultsRoundTripBitForBit) {
  const double nan_payload = std::bit_cast<double>(std::uint64_t{0x7ff8000000012345});
  ResultMessage m;
  m.first = 123456789012345ull;
  m.results.push_back({-0.0, {{"speed", std::numeric_limits<double>::denorm_min()}, {"", -1e300}}, false, ""});
  m.results.push_back({nan_payload, {}, true, "exception: first gene 0.01 too small"});
  m.results.push_back(
      {std::numeric_limits<double>::infinity(), {{"a b\n%", 0.1 + 0.2}}, true, std::string("nul\0inside", 10)});
  const ResultMessage back = decode_result(encode(m));
  ASSERT_EQ(back.first, m.first);
  ASSERT_EQ(back.results.size(), m.results.size());
  for (std::size_t i = 0; i < m.results.size(); ++i) {
    EXPECT_EQ(bits(back.results[i].fitness), bits(m.results[i].fitness)) << i;
    EXPECT_EQ(back.results[i].failed, m.results[i].failed);
    EXPECT_EQ(back.results[i].failure_reason, m.results[i].failure_reason);
    ASSERT_EQ(back.results[i].metrics.size(), m.results[i].metrics.size());
    for (std::size_t k = 0; k < m.results[i].metrics.size(); ++k) {
      EXPECT_EQ(back.results[i].metrics[k].first, m.results[i].metrics[k].first);
      EXPECT_EQ(bits(back.results[i].metrics[k].second), bits(m.results[i].metrics[k].second));
    }
  }
}

TEST(MpiWire, WorkAndProblemsRoundTrip) {
  WorkMessage w{7, 40, {{0.0, 1.0, std::nextafter(1.0, 0.0)}, {}, {0.5}}};
  const WorkMessage wb = decode_work(encode(w));
  EXPECT_EQ(wb.problem_id, 7u);
  EXPECT_EQ(wb.first, 40u);
  EXPECT_EQ(wb.genomes, w.genomes);
  ProblemMessage p{3, {"animat.stage", std::string("scene\0bytes", 11)}};
  const ProblemMessage pb = decode_problem(encode(p));
  EXPECT_EQ(pb.id, 3u);
  EXPECT_EQ(pb.description.kind, p.description.kind);
  EXPECT_EQ(pb.description.data, p.description.data);
  EXPECT_EQ(decode_ack(encode(AckMessage{"no factory"})).error, "no factory");
  EXPECT_EQ(decode_ack(encode(AckMessage{})).error, "");
}

TEST(MpiWire, DamagedMessagesAreRefused) {
  ResultMessage m{0, {{1.5, {{"f", 2.0}}, false, ""}}};
  const std::string bytes = encode(m);
  for (std::size_t cut = 0; cut < bytes.size(); ++cut) EXPECT_FALSE(error_of(bytes.substr(0, cut)).empty()) << cut;
  EXPECT_NE(error_of(bytes + "x").find("1 trailing bytes"), std::string::npos);
  EXPECT_NE(error_of(encode(AckMessage{})).find("not a result message"), std::string::npos);
  std::string huge = bytes;
  huge[9] = '\xff';  // the result count's low byte
  EXPECT_NE(error_of(huge).find("exceeds the message"), std::string::npos) << error_of(huge);
  std::string flag = bytes;
  flag[flag.size() - 9] = 2;  // the failed flag before the empty reason
  EXPECT_NE(error_of(flag).find("neither 0 nor 1"), std::string::npos) << error_of(flag);
}

}  // namespace
