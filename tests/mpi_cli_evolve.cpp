// `mpirun -np N animat evolve ...`: the same command as on one machine, rank 0 running the job and
// every rank evaluating; the result is byte for byte the threaded one (log.jsonl fitness columns,
// best.json), the log says how many ranks and threads evaluated, and a run resumes across the
// switch between threads and ranks, and a rank killed mid-run ends the job with the checkpoint
// intact. Oversubscribed on loopback, so it runs on any machine with mpirun.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <thread>
#include <vector>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "mpi_cli.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace animat;
using test::animat_cmd;
using test::mpirun;

// A cheap stage (one segment, neural only) with small populations: seconds, not minutes.
const std::string kJob = " evolve --stage oscillator_bio --population 8 --children 6 --seed 21 --runs 2 --no-render";

void expect_same_runs(const fs::path& expected, const fs::path& actual) {
  for (const char* run : {"run_21", "run_22"}) {
    SCOPED_TRACE(run);
    const std::string log = test::evolve_fitness_columns(expected / run / "log.jsonl");
    ASSERT_FALSE(log.empty());
    EXPECT_EQ(test::evolve_fitness_columns(actual / run / "log.jsonl"), log);
    EXPECT_EQ(test::read_file(actual / run / "best.json"), test::read_file(expected / run / "best.json"));
  }
}

TEST(MpiCliEvolve, RanksGiveTheThreadedResult) {
  const fs::path dir = test::scratch_dir("mpi_cli_evolve");
  std::string out;
  ASSERT_EQ(test::run_command(
                animat_cmd(kJob + " --generations 3 --threads 2 --out " + test::shell_quote(dir / "threads")), &out),
            0)
      << out;
  EXPECT_NE(out.find("evaluated on 2 threads"), std::string::npos) << out;
  ASSERT_EQ(test::run_command(
                mpirun(2, animat_cmd(kJob + " --generations 3 --out " + test::shell_quote(dir / "ranks2"))), &out),
            0)
      << out;
  EXPECT_NE(out.find("evaluated on 2 MPI ranks × 1 thread"), std::string::npos) << out;
  const auto line = nlohmann::json::parse(test::read_file(dir / "ranks2/run_21/log.jsonl")
                                              .substr(0, test::read_file(dir / "ranks2/run_21/log.jsonl").find('\n')));
  EXPECT_NE(line.at("evaluator").get<std::string>().find("2 MPI ranks"), std::string::npos) << line.dump();
  expect_same_runs(dir / "threads", dir / "ranks2");
  // With lanes (each of rank 0's threads 3 genomes at a time, a worker's chunk 3 per thread) too.
  ASSERT_EQ(
      test::run_command(
          mpirun(3, animat_cmd(kJob + " --generations 3 --lanes 3 --out " + test::shell_quote(dir / "lanes"))), &out),
      0)
      << out;
  EXPECT_NE(out.find("× 3 lanes"), std::string::npos) << out;
  expect_same_runs(dir / "threads", dir / "lanes");
}

TEST(MpiCliEvolve, ResumesAcrossThreadsAndRanks) {
  const fs::path dir = test::scratch_dir("mpi_cli_resume");
  std::string out;
  ASSERT_EQ(test::run_command(animat_cmd(kJob + " --generations 4 --out " + test::shell_quote(dir / "whole")), &out), 0)
      << out;
  // Two generations on threads, two more on three ranks, as one run of four.
  const fs::path mixed = dir / "mixed";
  ASSERT_EQ(test::run_command(animat_cmd(kJob + " --generations 2 --out " + test::shell_quote(mixed)), &out), 0) << out;
  ASSERT_EQ(test::run_command(
                mpirun(3, animat_cmd(kJob + " --generations 4 --resume --out " + test::shell_quote(mixed))), &out),
            0)
      << out;
  EXPECT_NE(out.find("resumed after generation 2 of 4"), std::string::npos) << out;
  expect_same_runs(dir / "whole", mixed);
}

TEST(MpiCliEvolve, BadInputOnRankZeroEndsTheJobWithItsMessage) {
  const fs::path dir = test::scratch_dir("mpi_cli_bad");
  std::string out;
  EXPECT_NE(test::run_command(mpirun(2, animat_cmd(kJob + " --set nokey=1 --out " + test::shell_quote(dir))), &out), 0)
      << out;
  EXPECT_NE(out.find("nokey"), std::string::npos) << out;
}

// A usage error is the same on every rank; the user reads it once.
TEST(MpiCliEvolve, AUsageErrorIsPrintedOnce) {
  std::string out;
  EXPECT_NE(test::run_command(mpirun(3, animat_cmd(" evolve --stage oscillator_bio --seed 1")), &out), 0) << out;
  std::size_t count = 0;
  for (auto at = out.find("--out is required"); at != std::string::npos; at = out.find("--out is required", at + 1))
    ++count;
  EXPECT_EQ(count, 1u) << out;
}

long log_lines(const fs::path& log) {
  if (!fs::exists(log)) return 0;
  const std::string text = test::read_file(log);
  return static_cast<long>(std::count(text.begin(), text.end(), '\n'));
}

// The process among mpirun's children that is MPI rank `rank` (Open MPI puts
// OMPI_COMM_WORLD_RANK in each rank's environment); 0 if none.
pid_t rank_pid(pid_t mpirun_pid, int rank) {
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string pid, comm, state;
    long ppid = 0;
    if (!(stat >> pid >> comm >> state >> ppid) || ppid != mpirun_pid) continue;
    std::ifstream env(entry.path() / "environ", std::ios::binary);
    const std::string want = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
    for (std::string var; std::getline(env, var, '\0');)
      if (var == want) return static_cast<pid_t>(std::stol(name));
  }
  return 0;
}

// A rank killed mid-run ends the job with a non-zero exit; the checkpoint it leaves is whole and
// resumes (here on threads alone) to the uninterrupted run's result.
TEST(MpiCliEvolve, AKilledRankEndsTheJobAndTheRunResumes) {
  const fs::path dir = test::scratch_dir("mpi_cli_kill");
  const std::string job =
      " evolve --stage oscillator_bio --population 8 --children 6 --seed 31 --generations 40 --no-render";
  std::string out;
  ASSERT_EQ(test::run_command(animat_cmd(job + " --threads 2 --out " + test::shell_quote(dir / "whole")), &out), 0)
      << out;

  const fs::path killed = dir / "killed", log = killed / "run_31/log.jsonl";
  const std::string line = "exec " + mpirun(3, animat_cmd(job + " --out " + test::shell_quote(killed))) + " > " +
                           test::shell_quote(dir / "killed.txt") + " 2>&1";
  const char* argv[] = {"/bin/sh", "-c", line.c_str(), nullptr};
  pid_t job_pid = 0;
  ASSERT_EQ(posix_spawn(&job_pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  for (int polls = 0; polls < 6000 && log_lines(log) < 4; ++polls)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GE(log_lines(log), 4) << test::read_file(dir / "killed.txt");
  const pid_t worker = rank_pid(job_pid, 2);
  ASSERT_GT(worker, 0) << "rank 2 not found among mpirun's children";
  ASSERT_EQ(kill(worker, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(job_pid, &status, 0), job_pid);
  const std::string said = test::read_file(dir / "killed.txt");
  ASSERT_TRUE(WIFEXITED(status)) << said;
  EXPECT_NE(WEXITSTATUS(status), 0) << said;
  EXPECT_NE(said.find("exited on signal 9"), std::string::npos) << said;  // mpirun names the lost rank
  EXPECT_LT(log_lines(log), 41) << "the job ended before the kill";
  for (const auto& e : fs::directory_iterator(killed / "run_31"))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();

  ASSERT_EQ(test::run_command(animat_cmd(job + " --threads 2 --resume --out " + test::shell_quote(killed)), &out), 0)
      << out;
  EXPECT_EQ(test::evolve_fitness_columns(log), test::evolve_fitness_columns(dir / "whole/run_31/log.jsonl"));
  EXPECT_EQ(test::read_file(killed / "run_31/best.json"), test::read_file(dir / "whole/run_31/best.json"));
}

// The documented pipeline (an oscillator-stage winner as the coupling stage's input, whose runs
// leave metrics they cannot measure as NaN) stopped by SIGINT to mpirun, then resumed under
// mpirun: it ends as the uninterrupted threaded run, NaN metrics and all.
TEST(MpiCliEvolve, ThePipelineInterruptedUnderMpirunResumesToTheUninterruptedRun) {
  const fs::path dir = test::scratch_dir("mpi_cli_pipeline");
  std::string out;
  ASSERT_EQ(test::run_command(animat_cmd(" evolve --stage oscillator_bio --population 2 --children 1 --generations 1 "
                                         "--seed 1 --no-render --out " +
                                         test::shell_quote(dir / "osc")),
                              &out),
            0)
      << out;
  const std::string job = " evolve --stage coupling --from " + test::shell_quote(dir / "osc/run_1/best.json") +
                          " --population 4 --children 2 --seed 41 --generations 300 --no-render" +
                          " --set simulation.duration_s=2 --set analysis.settle_s=1";
  ASSERT_EQ(test::run_command(animat_cmd(job + " --threads 2 --out " + test::shell_quote(dir / "whole")), &out), 0)
      << out;

  const fs::path stopped = dir / "stopped", log = stopped / "run_41/log.jsonl";
  const std::string line = "exec " + mpirun(2, animat_cmd(job + " --out " + test::shell_quote(stopped))) + " > " +
                           test::shell_quote(dir / "stopped.txt") + " 2>&1";
  const char* argv[] = {"/bin/sh", "-c", line.c_str(), nullptr};
  pid_t job_pid = 0;
  ASSERT_EQ(posix_spawn(&job_pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  for (int polls = 0; polls < 12000 && log_lines(log) < 1; ++polls)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GE(log_lines(log), 1) << test::read_file(dir / "stopped.txt");
  ASSERT_EQ(kill(job_pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(job_pid, &status, 0), job_pid);
  const std::string said = test::read_file(dir / "stopped.txt");
  ASSERT_TRUE(WIFEXITED(status)) << said;
  EXPECT_NE(WEXITSTATUS(status), 0) << said;
  EXPECT_LT(log_lines(log), 301) << "the job ended before the signal";
  EXPECT_NE(test::read_file(stopped / "run_41/checkpoint").find(" nan "), std::string::npos)
      << "the case needs a metric the run could not measure";

  ASSERT_EQ(test::run_command(mpirun(2, animat_cmd(job + " --resume --out " + test::shell_quote(stopped))), &out), 0)
      << out;
  EXPECT_EQ(test::evolve_fitness_columns(log), test::evolve_fitness_columns(dir / "whole/run_41/log.jsonl"));
  EXPECT_EQ(test::read_file(stopped / "run_41/best.json"), test::read_file(dir / "whole/run_41/best.json"));
}

}  // namespace
