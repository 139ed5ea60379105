// Checkpoints: a run stopped after any generation, written out, read back and continued ends
// bit-identical to the uninterrupted run; a truncated or damaged checkpoint is refused with an
// error saying what is wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <functional>
#include <string>
#include <vector>

#include "animat/ga/algorithm.hpp"
#include "animat/ga/hash.hpp"
#include "ga_test_problems.hpp"

namespace {

using namespace animat::ga;
using animat::ga::test_problems::FaultyProblem;
using animat::ga::test_problems::SphereProblem;

std::string checkpoint_error(std::string_view text) {
  try {
    GeneticAlgorithm::from_checkpoint(text);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "";
}

GaParameters params() {
  GaParameters p;
  p.population = 12;
  p.children = 9;
  p.generations = 8;
  p.seed = 2024;
  p.p_mut = 0.3;
  return p;
}

// Metrics whose names need escaping, and failures with reasons that do.
class AwkwardProblem final : public SphereProblem {
 public:
  AwkwardProblem() : SphereProblem(3) {}
  EvaluationResult evaluate(std::span<const double> x) const override {
    EvaluationResult r = SphereProblem::evaluate(x);
    r.metrics.push_back({"speed m/s (100%)", x[0]});
    r.metrics.push_back({"", x[1]});
    r.metrics.push_back({"-", -x[2]});
    r.metrics.push_back({"line\nbreak\ttab\xc3\xa9", 1e-300});
    if (x[0] < 0.7) {  // most fail, so failed members survive into the checkpoint
      r.failed = true;
      r.failure_reason = "diverged at t = 1.5 s: |v| > 1e3 m/s -";
    }
    return r;
  }
  double worst_fitness() const override { return -10.0; }
};

struct RunResult {
  std::vector<GenerationStats> log;
  GeneticAlgorithm ga;
};

// Uninterrupted, or stopped after generation `stop`, checkpointed, rebuilt and continued.
RunResult run_ga(const Problem& problem, std::size_t threads, long stop = -1) {
  ThreadPoolEvaluator ev(threads);
  GeneticAlgorithm ga(params());
  std::vector<GenerationStats> log;
  log.push_back(ga.init(problem, ev));
  while (!ga.finished()) {
    if (static_cast<long>(ga.generation()) == stop) {
      const std::string text = ga.checkpoint();
      GeneticAlgorithm resumed = GeneticAlgorithm::from_checkpoint(text);
      EXPECT_EQ(resumed, ga);  // the whole state, compared exactly
      EXPECT_EQ(resumed.checkpoint(), text);
      ga = std::move(resumed);
    }
    log.push_back(ga.step_generation(problem, ev));
  }
  return {log, ga};
}

TEST(GaCheckpoint, ResumingAfterAnyGenerationIsBitIdentical) {
  for (const bool awkward : {false, true}) {
    AwkwardProblem a;
    FaultyProblem f(0.15);
    const Problem& problem = awkward ? static_cast<const Problem&>(a) : f;
    const RunResult whole = run_ga(problem, 1);
    for (long stop = 0; stop < static_cast<long>(params().generations); ++stop) {
      const RunResult resumed = run_ga(problem, stop % 2 ? 2 : 1, stop);  // and on another thread count
      EXPECT_EQ(resumed.log, whole.log) << "stopped after generation " << stop;
      EXPECT_EQ(resumed.ga, whole.ga) << "stopped after generation " << stop;
      EXPECT_EQ(resumed.ga.checkpoint(), whole.ga.checkpoint());
    }
  }
}

TEST(GaCheckpoint, TheTextKeepsEveryFieldExactly) {
  AwkwardProblem problem;
  ThreadPoolEvaluator ev(1);
  GeneticAlgorithm ga(params());
  ga.init(problem, ev);
  ga.step_generation(problem, ev);
  const std::string text = ga.checkpoint();
  EXPECT_EQ(text.rfind("animat-ga-checkpoint 1\npopulation 12\nchildren 9\n", 0), 0u) << text;
  const GeneticAlgorithm back = GeneticAlgorithm::from_checkpoint(text);
  ASSERT_EQ(back.population().size(), 12u);
  bool failed_seen = false;
  for (std::size_t i = 0; i < 12; ++i) {
    const auto& m = back.population()[i];
    EXPECT_EQ(m, ga.population()[i]);
    ASSERT_EQ(m.result.metrics.size(), 5u);
    EXPECT_EQ(m.result.metrics[1].first, "speed m/s (100%)");
    EXPECT_EQ(m.result.metrics[2].first, "");
    EXPECT_EQ(m.result.metrics[3].first, "-");
    EXPECT_EQ(m.result.metrics[4].first, "line\nbreak\ttab\xc3\xa9");
    EXPECT_EQ(m.result.metrics[4].second, 1e-300);
    if (m.result.failed) {
      failed_seen = true;
      EXPECT_EQ(m.result.failure_reason, "diverged at t = 1.5 s: |v| > 1e3 m/s -");
    }
  }
  EXPECT_TRUE(failed_seen);
  EXPECT_EQ(back.random(), ga.random());
  EXPECT_EQ(back.parameters(), ga.parameters());
  EXPECT_EQ(back.evaluations(), 21u);
  EXPECT_EQ(back.generation(), 1u);
}

// A metric a run could not measure (NaN) or that overflowed (±inf) reads back as such: every
// value a checkpoint writes is one it reads.
TEST(GaCheckpoint, UnmeasuredMetricsReadBack) {
  class Unmeasured final : public SphereProblem {
   public:
    Unmeasured() : SphereProblem(2) {}
    EvaluationResult evaluate(std::span<const double> x) const override {
      EvaluationResult r = SphereProblem::evaluate(x);
      r.metrics = {{"lag", std::numeric_limits<double>::quiet_NaN()},
                   {"up", std::numeric_limits<double>::infinity()},
                   {"down", -std::numeric_limits<double>::infinity()}};
      return r;
    }
  } problem;
  ThreadPoolEvaluator ev(1);
  GeneticAlgorithm ga(params());
  ga.init(problem, ev);
  const std::string text = ga.checkpoint();
  EXPECT_NE(text.find("metrics 3 lag nan up inf down -inf\n"), std::string::npos) << text;
  const GeneticAlgorithm back = GeneticAlgorithm::from_checkpoint(text);
  for (const auto& m : back.population()) {
    ASSERT_EQ(m.result.metrics.size(), 3u);
    EXPECT_TRUE(std::isnan(m.result.metrics[0].second));
    EXPECT_EQ(m.result.metrics[1].second, std::numeric_limits<double>::infinity());
    EXPECT_EQ(m.result.metrics[2].second, -std::numeric_limits<double>::infinity());
  }
  EXPECT_EQ(back.checkpoint(), text);
  EXPECT_NE(checkpoint_error(std::string(text).replace(text.find("lag nan"), 7, "lag nanx")), "");
}

// A finished run resumed from its checkpoint with more generations is the longer run.
TEST(GaCheckpoint, AFinishedRunCanBeExtended) {
  SphereProblem sphere(4);
  ThreadPoolEvaluator ev(1);
  GaParameters longer = params();
  longer.generations = params().generations + 5;
  GeneticAlgorithm whole(longer);
  whole.run(sphere, ev);
  GeneticAlgorithm shorter(params());
  shorter.run(sphere, ev);
  GeneticAlgorithm resumed = GeneticAlgorithm::from_checkpoint(shorter.checkpoint());
  EXPECT_TRUE(resumed.finished());
  resumed.set_generations(longer.generations);
  resumed.run(sphere, ev);
  EXPECT_EQ(resumed, whole);
  try {
    resumed.set_generations(3);
    ADD_FAILURE() << "accepted fewer generations than already run";
  } catch (const GaError& e) {
    EXPECT_STREQ(e.what(), "GA parameter generations = 3: the run is already at generation 13");
  }
  EXPECT_THROW(resumed.set_generations(0), GaError);
}

std::string good_checkpoint() {
  SphereProblem problem(4);
  ThreadPoolEvaluator ev(1);
  GeneticAlgorithm ga(params());
  ga.init(problem, ev);
  ga.step_generation(problem, ev);
  ga.step_generation(problem, ev);
  return ga.checkpoint();
}

// Every proper prefix of a checkpoint, cut anywhere, is refused.
TEST(GaCheckpoint, EveryTruncationIsRefused) {
  const std::string text = good_checkpoint();
  ASSERT_FALSE(checkpoint_error(text) != "");
  for (std::size_t n = 0; n < text.size(); ++n) {
    const std::string e = checkpoint_error(std::string_view(text).substr(0, n));
    ASSERT_NE(e, "") << "a prefix of " << n << " of " << text.size() << " bytes was accepted";
    ASSERT_NE(e.find("checkpoint"), std::string::npos) << e;
  }
  EXPECT_EQ(checkpoint_error(""), "checkpoint: empty (0 bytes)");
  // Cut at a line boundary: the end line is missing.
  const std::string cut = text.substr(0, text.find("\nindividual") + 1);
  EXPECT_NE(checkpoint_error(cut).find("checkpoint truncated: no end line"), std::string::npos)
      << checkpoint_error(cut);
  // Cut inside a line.
  EXPECT_NE(checkpoint_error(text.substr(0, text.size() - 1)).find("stops in the middle of a line"), std::string::npos);
}

// Changing any single byte (to one of a few others) is refused: the checksum, the byte count
// or the end line's own syntax catches it.
TEST(GaCheckpoint, EveryCorruptedByteIsRefused) {
  const std::string text = good_checkpoint();
  for (std::size_t at = 0; at < text.size(); ++at) {
    for (const char c : {'0', '7', ' ', '\n', 'x'}) {
      if (text[at] == c) continue;
      std::string bad = text;
      bad[at] = c;
      ASSERT_NE(checkpoint_error(bad), "") << "byte " << at << " changed to '" << c << "' was accepted";
    }
  }
  std::string flipped = text;
  flipped[text.find("genes ") + 8] ^= 1;
  EXPECT_NE(checkpoint_error(flipped).find("checkpoint corrupted: checksum"), std::string::npos)
      << checkpoint_error(flipped);
  EXPECT_NE(checkpoint_error(text + text).find("vouches for"), std::string::npos);
}

// Seals a body as the writer does (FNV-1a, 64 bits), to build texts whose content is wrong.
std::string seal(const std::string& body) {
  return body + "end " + std::to_string(body.size()) + " " + animat::ga::hex64(animat::ga::fnv1a64(body)) + "\n";
}

std::string body_of(const std::string& text) { return text.substr(0, text.rfind("end ")); }

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

TEST(GaCheckpoint, WellSealedButWrongContentIsRefusedByName) {
  const std::string body = body_of(good_checkpoint());
  ASSERT_EQ(checkpoint_error(seal(body)), "");  // the test's seal agrees with the library's
  struct Case {
    std::string from, to, message;
  };
  const std::vector<Case> cases = {
      {"animat-ga-checkpoint 1", "animat-ga-checkpoint 2",
       "line 1: format version 2 is not supported (this build reads version 1)"},
      {"animat-ga-checkpoint 1", "animat-trace 1", "line 1: expected 'animat-ga-checkpoint', found 'animat-trace'"},
      {"p_mut 0.29999999999999999", "p_mut 1.5", "checkpoint: GA parameter p_mut = 1.5: must be in [0, 1]"},
      {"p_mut 0.29999999999999999", "p_mut 0.3x", "line 5: p_mut: '0.3x' is not a finite number"},
      {"children 9", "children -9", "line 3: children: '-9' is not a non-negative integer"},
      {"generation 2", "generation 9", "generation 9 is beyond generations = 8"},
      {"evaluations 30", "evaluations 31", "evaluations = 31, but population + generation · children = 30"},
      {"dimension 4", "dimension 5", "genes: expected 5 genes, found 4"},
      {"genes 0.", "genes 1.", "is outside [0, 1]"},
      {"\nmetrics 1 distance", "\nmetrics 2 distance", "metrics: the count says 2 pairs, the line has 2 tokens"},
      // 2 + 2 · count wraps to the line's 4 tokens: the count is compared without arithmetic on it.
      {"\nmetrics 1 distance", "\nmetrics 9223372036854775809 distance",
       "metrics: the count says 9223372036854775809 pairs, the line has 2 tokens"},
      {"\nfailed 0\n", "\nfailed 2\n", "failed: expected '0' or '1 <reason>'"},
      {"\nindividual ", "\nperson ", "expected 'individual', found 'person'"},
  };
  for (const auto& c : cases) {
    const std::string e = checkpoint_error(seal(replaced(body, c.from, c.to)));
    EXPECT_NE(e.find(c.message), std::string::npos) << c.from << " -> " << c.to << ": " << e;
  }
  // Random state all zero.
  const auto r = body.find("random ");
  const auto r_end = body.find('\n', r);
  const std::string zero = body.substr(0, r) + "random " + std::string(16, '0') + " " + std::string(16, '0') + " " +
                           std::string(16, '0') + " " + std::string(16, '0') + body.substr(r_end);
  EXPECT_NE(checkpoint_error(seal(zero)).find("all four words are zero"), std::string::npos);
  // Two members swapped: out of rank order.
  const auto first = body.find("individual ");
  const auto second = body.find("individual ", first + 1);
  const auto third = body.find("individual ", second + 1);
  const std::string swapped = body.substr(0, first) + body.substr(second, third - second) +
                              body.substr(first, second - first) + body.substr(third);
  EXPECT_NE(checkpoint_error(seal(swapped)).find("out of rank order"), std::string::npos)
      << checkpoint_error(seal(swapped));
  // An extra line after the members.
  EXPECT_NE(checkpoint_error(seal(body + "individual 0 1\n")).find("unexpected lines after the 12 individuals"),
            std::string::npos);
  // A member missing.
  EXPECT_NE(checkpoint_error(seal(body.substr(0, third))).find("expected a 'individual' line, the checkpoint ends"),
            std::string::npos);
}

}  // namespace

// Every member at its longest: the most metrics, each name all escaped bytes, numbers of the
// longest text, failure reasons beyond the limit and all escaped. checkpoint() stays within
// checkpoint_size_bound, which its own first lines give again.
class LongestProblem final : public Problem {
 public:
  explicit LongestProblem(std::size_t metrics, std::size_t name_bytes, std::size_t reason_bytes)
      : metrics_(metrics), name_(name_bytes, '%'), reason_(reason_bytes, '\n') {}
  std::size_t dimension() const override { return 7; }
  EvaluationResult evaluate(std::span<const double> x) const override {
    EvaluationResult r;
    r.fitness = -2.2250738585072014e-308 * (1.0 + x[0]);
    for (std::size_t k = 0; k < metrics_; ++k) r.metrics.emplace_back(name_, -2.2250738585072014e-308);
    if (x[1] < 0.5) {
      r.failed = true;
      r.failure_reason = reason_;
    }
    return r;
  }
  double worst_fitness() const override { return -1.7976931348623157e+308; }

 private:
  std::size_t metrics_;
  std::string name_, reason_;
};

TEST(GaCheckpoint, TheSizeBoundHoldsForTheLongestMembers) {
  const LongestProblem longest(kMaxMetrics, kMaxMetricNameBytes, 3 * kMaxFailureReasonBytes);
  ThreadPoolEvaluator ev(1);
  GaParameters p = params();
  p.population = 40;
  p.generations = 2;
  GeneticAlgorithm ga(p);
  ga.init(longest, ev);
  ga.step_generation(longest, ev);
  const std::string text = ga.checkpoint();
  bool failed = false;
  for (const Individual& m : ga.population()) {
    EXPECT_EQ(m.result.metrics.size(), kMaxMetrics);
    if (m.result.failed) {
      failed = true;
      EXPECT_EQ(m.result.failure_reason, std::string(kMaxFailureReasonBytes, '\n')) << "cut to the limit";
    }
  }
  EXPECT_TRUE(failed);
  const std::uint64_t bound = checkpoint_size_bound(p, 7);
  EXPECT_LE(text.size(), bound);
  EXPECT_GT(text.size(), bound / 2) << "a bound near what the longest members fill";
  EXPECT_EQ(checkpoint_size_bound(text.substr(0, kCheckpointHeadBytes)), bound);
  EXPECT_EQ(checkpoint_size_bound(text), bound);
  // Linear in the population: each member adds the same allowance.
  GaParameters fewer = p, more = p;
  fewer.population = 39;
  more.population = 41;
  EXPECT_EQ(checkpoint_size_bound(more, 7) - bound, bound - checkpoint_size_bound(fewer, 7));
  EXPECT_EQ(checkpoint_error(text), "");
}

// A result beyond what a member may hold is a failed one (metrics dropped, reason saying why); a
// long reason is cut before a UTF-8 continuation byte; a problem of too many genes is refused.
TEST(GaCheckpoint, AResultBeyondTheMemberLimitsIsFailed) {
  ThreadPoolEvaluator ev(1);
  const auto first = [&](const Problem& problem) {
    GeneticAlgorithm ga(params());
    ga.init(problem, ev);
    return ga.population().back().result;
  };
  const EvaluationResult many = first(LongestProblem(kMaxMetrics + 1, 1, 0));
  EXPECT_TRUE(many.failed);
  EXPECT_TRUE(many.metrics.empty());
  EXPECT_EQ(many.failure_reason, "the problem gave 257 metrics; a result holds at most 256");
  const EvaluationResult named = first(LongestProblem(1, kMaxMetricNameBytes + 1, 0));
  EXPECT_TRUE(named.failed);
  EXPECT_EQ(named.failure_reason, "the problem named a metric in 65 bytes; a metric name has at most 64");

  class Accented final : public SphereProblem {
   public:
    Accented() : SphereProblem(2) {}
    EvaluationResult evaluate(std::span<const double>) const override {
      return {0.0, {}, true, std::string(kMaxFailureReasonBytes - 1, 'a') + "\xc3\xa9 and more"};
    }
  };
  EXPECT_EQ(first(Accented()).failure_reason, std::string(kMaxFailureReasonBytes - 1, 'a'));

  class Huge final : public SphereProblem {
   public:
    Huge() : SphereProblem(kMaxDimension + 1) {}
  };
  GeneticAlgorithm ga(params());
  try {
    ga.init(Huge(), ev);
    ADD_FAILURE() << "a problem of 10^6 + 1 genes is refused";
  } catch (const GaError& e) {
    EXPECT_EQ(std::string(e.what()), "GA: the problem has 1000001 genes; a genome has at most 1000000");
  }
}

// The bound's own lines with counts near 2^64 or out of range: refused, naming the line.
TEST(GaCheckpoint, TheSizeBoundRefusesCraftedCounts) {
  GeneticAlgorithm ga(params());
  SphereProblem sphere(3);
  ThreadPoolEvaluator ev(1);
  ga.init(sphere, ev);
  const std::string text = ga.checkpoint();
  const auto with = [&](const std::string& key, const std::string& value) {
    const auto at = text.find("\n" + key + " ") + key.size() + 2;
    return text.substr(0, at) + value + text.substr(text.find('\n', at));
  };
  const auto error = [](const std::string& head) {
    try {
      checkpoint_size_bound(head);
    } catch (const CheckpointError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error(with("population", "18446744073709551615")),
            "checkpoint: GA parameter population = 18446744073709551615: must be in [2, 1000000]");
  EXPECT_EQ(error(with("population", "18446744073709551616")),
            "checkpoint line 2: population: '18446744073709551616' is not a non-negative integer");
  EXPECT_EQ(error(with("dimension", "18446744073709551615")),
            "checkpoint line 10: dimension 18446744073709551615: must be in [1, 1000000]");
  EXPECT_EQ(error(with("dimension", "0")), "checkpoint line 10: dimension 0: must be in [1, 1000000]");
  EXPECT_EQ(error(text.substr(0, text.find("\ndimension") + 1)),
            "checkpoint line 9: expected a 'dimension' line, the checkpoint ends");
  EXPECT_EQ(error(""), "checkpoint line 0: expected a 'animat-ga-checkpoint' line, the checkpoint ends");
  // Sealed again, so that only the dimension is wrong: the reader refuses it too.
  std::string body = with("dimension", "1000001");
  body = body.substr(0, body.rfind("end "));
  EXPECT_EQ(checkpoint_error(body + "end " + std::to_string(body.size()) + " " + hex64(fnv1a64(body)) + "\n"),
            "checkpoint line 10: dimension 1000001: must be in [1, 1000000]");
}
