// `mpirun -np N animat evolve ...`: the same command as on one machine, rank 0 running the job and
// every rank evaluating; the result is byte for byte the threaded one (log.jsonl fitness columns,
// best.json), the log says how many ranks and threads evaluated, and a run resumes across the
// switch between threads and ranks. Oversubscribed on loopback, so it runs on any machine with mpirun.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli.hpp"

namespace {

namespace fs = std::filesystem;
using namespace animat;

const bool kRootAllowed = [] {
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
  return true;
}();

// A cheap stage (one segment, neural only) with small populations: seconds, not minutes.
const std::string kJob = " evolve --stage oscillator_bio --population 8 --children 6 --seed 21 --runs 2 --no-render";

std::string animat_cmd(const std::string& args) { return test::shell_quote(test::animat_binary()) + args; }

std::string mpirun(int ranks, const std::string& command) {
  return test::shell_quote(ANIMAT_MPIEXEC) + " --oversubscribe --bind-to none --mca btl self,vader -np " +
         std::to_string(ranks) + " " + command;
}

// The log without wall time and evaluator: what must not depend on who evaluated.
std::string fitness_columns(const fs::path& log) {
  std::istringstream in(test::read_file(log));
  std::string text;
  for (std::string line; std::getline(in, line);) {
    auto j = nlohmann::json::parse(line);
    j.erase("wall_time_s");
    j.erase("evaluator");
    text += j.dump() + "\n";
  }
  return text;
}

void expect_same_runs(const fs::path& expected, const fs::path& actual) {
  for (const char* run : {"run_21", "run_22"}) {
    SCOPED_TRACE(run);
    const std::string log = fitness_columns(expected / run / "log.jsonl");
    ASSERT_FALSE(log.empty());
    EXPECT_EQ(fitness_columns(actual / run / "log.jsonl"), log);
    EXPECT_EQ(test::read_file(actual / run / "best.json"), test::read_file(expected / run / "best.json"));
  }
}

TEST(MpiCliEvolve, RanksGiveTheThreadedResult) {
  const fs::path dir = test::scratch_dir("mpi_cli_evolve");
  std::string out;
  ASSERT_EQ(test::run_command(animat_cmd(kJob + " --generations 3 --threads 2 --out " + test::shell_quote(dir / "threads")), &out), 0) << out;
  EXPECT_NE(out.find("evaluated on 2 threads"), std::string::npos) << out;
  ASSERT_EQ(test::run_command(mpirun(2, animat_cmd(kJob + " --generations 3 --out " + test::shell_quote(dir / "ranks2"))), &out), 0) << out;
  EXPECT_NE(out.find("evaluated on 2 MPI ranks × 1 thread"), std::string::npos) << out;
  const auto line = nlohmann::json::parse(test::read_file(dir / "ranks2/run_21/log.jsonl").substr(0, test::read_file(dir / "ranks2/run_21/log.jsonl").find('\n')));
  EXPECT_NE(line.at("evaluator").get<std::string>().find("2 MPI ranks"), std::string::npos) << line.dump();
  expect_same_runs(dir / "threads", dir / "ranks2");
}

TEST(MpiCliEvolve, ResumesAcrossThreadsAndRanks) {
  const fs::path dir = test::scratch_dir("mpi_cli_resume");
  std::string out;
  ASSERT_EQ(test::run_command(animat_cmd(kJob + " --generations 4 --out " + test::shell_quote(dir / "whole")), &out), 0) << out;
  // Two generations on threads, two more on three ranks, as one run of four.
  const fs::path mixed = dir / "mixed";
  ASSERT_EQ(test::run_command(animat_cmd(kJob + " --generations 2 --out " + test::shell_quote(mixed)), &out), 0) << out;
  ASSERT_EQ(test::run_command(mpirun(3, animat_cmd(kJob + " --generations 4 --resume --out " + test::shell_quote(mixed))), &out), 0) << out;
  EXPECT_NE(out.find("resumed after generation 2 of 4"), std::string::npos) << out;
  expect_same_runs(dir / "whole", mixed);
}

TEST(MpiCliEvolve, BadInputOnRankZeroEndsTheJobWithItsMessage) {
  const fs::path dir = test::scratch_dir("mpi_cli_bad");
  std::string out;
  EXPECT_NE(test::run_command(mpirun(2, animat_cmd(kJob + " --set nokey=1 --out " + test::shell_quote(dir))), &out), 0) << out;
  EXPECT_NE(out.find("nokey"), std::string::npos) << out;
}

}  // namespace
