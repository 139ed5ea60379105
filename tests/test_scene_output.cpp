// Outputs written to a temporary file and renamed (scenes/output.hpp), and the small text helpers
// every reader shares (scenes/text.hpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <string>

#include "animat/scenes/output.hpp"
#include "animat/scenes/text.hpp"
#include "paths.hpp"

namespace {
namespace fs = std::filesystem;
namespace text = animat::scenes::text;
using animat::scenes::commit_together;
using animat::scenes::OutputError;
using animat::scenes::PendingFile;
using animat::test::read_file;
using animat::test::temporaries_in;
using animat::test::write_file;

TEST(PendingFile, TemporaryIsBesideTheTargetAndNamedForThisProcess) {
  const auto dir = animat::test::scratch_dir("output-name");
  PendingFile f(dir / "metrics.json");
  EXPECT_EQ(f.temp_path().parent_path(), dir);
  const std::string prefix = "metrics.json.tmp." + std::to_string(::getpid()) + ".";
  EXPECT_EQ(f.temp_path().filename().string().rfind(prefix, 0), 0u) << f.temp_path();
  EXPECT_TRUE(fs::exists(f.temp_path()));
  EXPECT_FALSE(fs::exists(dir / "metrics.json"));
}

TEST(PendingFile, TwoWritersToOnePathDoNotShareATemporary) {
  const auto dir = animat::test::scratch_dir("output-unique");
  write_file(dir / "x.txt", "old\n");
  PendingFile a(dir / "x.txt", "first\n");
  PendingFile b(dir / "x.txt", "second\n");
  EXPECT_NE(a.temp_path(), b.temp_path());
  EXPECT_EQ(temporaries_in(dir).size(), 2u);
  EXPECT_EQ(read_file(a.temp_path()), "first\n");
  EXPECT_EQ(read_file(b.temp_path()), "second\n");
  EXPECT_EQ(read_file(dir / "x.txt"), "old\n");
  a.commit();
  EXPECT_EQ(read_file(dir / "x.txt"), "first\n");
  b.commit();
  EXPECT_EQ(read_file(dir / "x.txt"), "second\n");
  EXPECT_TRUE(temporaries_in(dir).empty());
}

TEST(PendingFile, StreamedContentArrivesOnlyAtCommit) {
  const auto dir = animat::test::scratch_dir("output-stream");
  PendingFile f(dir / "t.csv");
  f.write("a,");
  std::fputs("b\n", f.file());
  EXPECT_FALSE(fs::exists(dir / "t.csv"));
  f.commit();
  EXPECT_TRUE(f.committed());
  EXPECT_EQ(f.file(), nullptr);
  EXPECT_EQ(read_file(dir / "t.csv"), "a,b\n");
  EXPECT_THROW(f.write("more"), OutputError);
}

TEST(PendingFile, UnwritableTargetsFailAtConstructionNamingTheTarget) {
  const auto dir = animat::test::scratch_dir("output-bad");
  auto message = [](const fs::path& p) {
    try {
      PendingFile f(p);
    } catch (const OutputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  fs::create_directory(dir / "sub");
  EXPECT_EQ(message(dir / "sub"), "cannot write '" + (dir / "sub").string() + "': it is a directory");
  EXPECT_EQ(message(dir / "no" / "x.png"), "cannot write '" + (dir / "no" / "x.png").string() + "': directory '" +
                                               (dir / "no").string() + "' does not exist");
  EXPECT_TRUE(temporaries_in(dir).empty());
}

TEST(CommitTogether, ATargetThatCannotBeReplacedLeavesEveryEarlierFileIntact) {
  const auto dir = animat::test::scratch_dir("output-set");
  write_file(dir / "trace.csv", "old trace\n");
  write_file(dir / "metrics.json", "old metrics\n");
  {
    PendingFile trace(dir / "trace.csv", "new trace\n");
    PendingFile metrics(dir / "metrics.json", "new metrics\n");
    // The second target becomes impossible to rename over after both are written.
    fs::remove(dir / "metrics.json");
    fs::create_directories(dir / "metrics.json" / "inside");
    EXPECT_THROW(commit_together({&trace, &metrics}), OutputError);
    EXPECT_FALSE(trace.committed());
    EXPECT_FALSE(metrics.committed());
  }
  EXPECT_EQ(read_file(dir / "trace.csv"), "old trace\n");
  EXPECT_TRUE(temporaries_in(dir).empty());
}

TEST(CommitTogether, ARenameThatFailsAfterTheChecksPutsTheEarlierTargetsBack) {
  const auto dir = animat::test::scratch_dir("output-set-rollback");
  write_file(dir / "trace.csv", "old trace\n");
  {
    PendingFile trace(dir / "trace.csv", "new trace\n");
    PendingFile metrics(dir / "metrics.json", "new metrics\n");
    PendingFile log(dir / "log.txt", "new log\n");
    // Passes every check, fails only at its rename: the first file is in place by then.
    fs::remove(log.temp_path());
    try {
      commit_together({&trace, &metrics, &log});
      ADD_FAILURE() << "commit_together did not throw";
    } catch (const OutputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find((dir / "log.txt").string()), std::string::npos) << m;
      EXPECT_NE(m.find("no file of its set was replaced"), std::string::npos) << m;
    }
    EXPECT_FALSE(trace.committed());
    EXPECT_FALSE(metrics.committed());
  }
  EXPECT_EQ(read_file(dir / "trace.csv"), "old trace\n");  // the old one, put back
  EXPECT_FALSE(fs::exists(dir / "metrics.json"));          // had none before: has none after
  EXPECT_FALSE(fs::exists(dir / "log.txt"));
  EXPECT_TRUE(temporaries_in(dir).empty());
}

TEST(CommitTogether, KeepsNoCopyOfTheOldTargetsOnceCommitted) {
  const auto dir = animat::test::scratch_dir("output-set-kept");
  write_file(dir / "a", "old a\n");
  PendingFile a(dir / "a", "new a\n");
  commit_together({&a});
  EXPECT_EQ(read_file(dir / "a"), "new a\n");
  EXPECT_TRUE(temporaries_in(dir).empty());
}

TEST(CommitTogether, ReplacesEveryTargetAndSkipsNullEntries) {
  const auto dir = animat::test::scratch_dir("output-set-ok");
  write_file(dir / "a", "old a\n");
  PendingFile a(dir / "a", "new a\n");
  PendingFile b(dir / "b", "new b\n");
  PendingFile* none = nullptr;
  commit_together({&a, none, &b});
  EXPECT_EQ(read_file(dir / "a"), "new a\n");
  EXPECT_EQ(read_file(dir / "b"), "new b\n");
  EXPECT_TRUE(temporaries_in(dir).empty());
  commit_together({&a, &b});  // already committed: nothing to do
  EXPECT_EQ(read_file(dir / "a"), "new a\n");
}

TEST(Text, TrimAndSplit) {
  EXPECT_EQ(text::trim("  a b\t\r\n"), "a b");
  EXPECT_EQ(text::trim(" \t "), "");
  const auto f = text::split("a,,b ,", ',');
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[0], "a");
  EXPECT_EQ(f[1], "");
  EXPECT_EQ(f[2], "b ");
  EXPECT_EQ(f[3], "");
  EXPECT_EQ(text::split("", ',').size(), 1u);
}

TEST(Text, NumbersAreParsedWholeAndStrictly) {
  EXPECT_EQ(text::parse_number("1.5"), 1.5);
  EXPECT_EQ(text::parse_number("+.5"), 0.5);
  EXPECT_EQ(text::parse_number("-2e-3"), -2e-3);
  EXPECT_TRUE(std::isnan(*text::parse_number("nan")));
  for (const char* bad : {"", " 1", "1 ", "1x", "+", "+-1", "1,5", "0x10", "1e400"})
    EXPECT_FALSE(text::parse_number(bad)) << bad;
  EXPECT_FALSE(text::parse_finite_number("inf"));
  EXPECT_FALSE(text::parse_finite_number("nan"));
  EXPECT_EQ(text::parse_finite_number("0.25"), 0.25);
  EXPECT_EQ(text::parse_int("+12"), 12);
  EXPECT_EQ(text::parse_int("-3"), -3);
  for (const char* bad : {"", "1.0", "1e2", "x", "99999999999"}) EXPECT_FALSE(text::parse_int(bad)) << bad;
}

}  // namespace
