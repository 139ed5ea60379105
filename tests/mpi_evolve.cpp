// The MPI evaluator end to end: the GA's test problem evolved under mpirun on 1, 2 and 3 ranks
// gives the threaded run's result byte for byte; a run resumes across a change of rank count;
// a worker killed mid-run ends the job with a non-zero exit and an intact checkpoint from which
// the run resumes to the uninterrupted result. Every job is oversubscribed on loopback (shared
// memory), so the tests run on any machine with mpirun.
#include <gtest/gtest.h>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>

#include "animat/ga/algorithm.hpp"
#include "paths.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using animat::test::read_file;
using animat::test::run_command;
using animat::test::scratch_dir;
using animat::test::shell_quote;

// mpirun as root (CI) needs these; set here too so the binary also runs outside ctest.
const bool kRootAllowed = [] {
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
  return true;
}();

// The driver's settings shared by every run of a comparison (the GA parameters and problem).
const std::string kRun = " --seed 11 --population 14 --children 9 --generations 12 --dimension 7";

std::string driver(const fs::path& out, const std::string& args) {
  return shell_quote(ANIMAT_MPI_DRIVER) + " --out " + shell_quote(out) + args;
}

std::string mpirun(int ranks, const std::string& command) {
  // --bind-to none: Open MPI binds each rank to one core by default, which would put all of a
  // rank's threads on that core.
  return shell_quote(ANIMAT_MPIEXEC) + " --oversubscribe --bind-to none --mca btl self,vader -np " +
         std::to_string(ranks) + " " + command;
}

int run(const std::string& command, std::string* output = nullptr) {
  std::string captured;
  const int status = run_command(command, &captured);
  if (output != nullptr) *output = captured;
  if (status != 0) ADD_FAILURE() << command << "\nexit " << status << "\n" << captured;
  return status;
}

// log.jsonl without the wall time, the one column that may differ between runs.
std::string fitness_columns(const fs::path& dir) {
  std::istringstream in(read_file(dir / "log.jsonl"));
  std::string out;
  for (std::string line; std::getline(in, line);) out += line.substr(0, line.find(",\"wall_time_s\"")) + "\n";
  return out;
}

void expect_same_run(const fs::path& expected, const fs::path& actual) {
  const std::string log = fitness_columns(expected);
  ASSERT_FALSE(log.empty()) << expected;
  EXPECT_EQ(fitness_columns(actual), log) << actual;
  EXPECT_EQ(read_file(actual / "best.json"), read_file(expected / "best.json")) << actual;
  EXPECT_EQ(read_file(actual / "checkpoint"), read_file(expected / "checkpoint")) << actual;
}

TEST(MpiEvolve, OneTwoAndThreeRanksGiveTheThreadedResult) {
  const fs::path dir = scratch_dir("mpi_ranks");
  std::string output;
  run(driver(dir / "threads", kRun + " --threads 2"), &output);
  // Without mpirun the program never initialises MPI: it evaluates on its threads as before.
  EXPECT_NE(output.find("evaluating on 2 threads"), std::string::npos) << output;
  for (int ranks : {1, 2, 3}) {
    const fs::path out = dir / ("ranks" + std::to_string(ranks));
    run(mpirun(ranks, driver(out, kRun + " --threads 1")), &output);
    const std::string says = std::to_string(ranks) + (ranks == 1 ? " MPI rank × 1 thread" : " MPI ranks × 1 thread");
    EXPECT_NE(output.find("evaluating on " + says), std::string::npos) << output;
    expect_same_run(dir / "threads", out);
  }
  // Several threads per rank: workers evaluate chunks on a thread pool.
  run(mpirun(2, driver(dir / "ranks2x2", kRun + " --threads 2")), &output);
  EXPECT_NE(output.find("2 MPI ranks × 2 threads (4 evaluating threads)"), std::string::npos) << output;
  expect_same_run(dir / "threads", dir / "ranks2x2");
}

TEST(MpiEvolve, FailingEvaluationsOnWorkersAreReportedLikeThreadedOnes) {
  // The faulty sphere throws, returns NaN or reports a failure for some genomes: the reasons and
  // metrics reach rank 0 exactly as evaluate_guarded made them on the worker.
  const fs::path dir = scratch_dir("mpi_faulty");
  run(driver(dir / "threads", kRun + " --faulty --threads 1"));
  run(mpirun(3, driver(dir / "ranks3", kRun + " --faulty --threads 1")));
  expect_same_run(dir / "threads", dir / "ranks3");
  // The initial population still holds failed members of all three kinds, with their reasons:
  // its checkpoint, made on three ranks, is the threaded one.
  run(driver(dir / "threads0", kRun + " --faulty --threads 1 --stop-after 0"));
  run(mpirun(3, driver(dir / "ranks3_0", kRun + " --faulty --threads 1 --stop-after 0")));
  const std::string checkpoint = read_file(dir / "ranks3_0" / "checkpoint");
  EXPECT_EQ(checkpoint, read_file(dir / "threads0" / "checkpoint"));
  for (const char* reason :
       {"failed 1 exception:%20first%20gene", "failed 1 fitness%20is%20not%20finite", "failed 1 run%20diverged"})
    EXPECT_NE(checkpoint.find(reason), std::string::npos) << reason << "\n" << checkpoint;
}

TEST(MpiEvolve, ResumesAcrossAChangeOfRankCount) {
  const fs::path dir = scratch_dir("mpi_resume");
  run(driver(dir / "whole", kRun + " --threads 1"));
  struct Case {
    std::string name;
    int first_ranks;   // 0: without mpirun
    int second_ranks;  // 0: without mpirun, on two threads
    int stop_after;
  };
  for (const Case& c :
       {Case{"3to2", 3, 2, 3}, Case{"2tothreads", 2, 0, 5}, Case{"threadsto3", 0, 3, 1}, Case{"1to3", 1, 3, 8}}) {
    const fs::path out = dir / c.name;
    const std::string first = driver(out, kRun + " --threads 1 --stop-after " + std::to_string(c.stop_after));
    run(c.first_ranks == 0 ? first : mpirun(c.first_ranks, first));
    ASSERT_EQ(animat::ga::GeneticAlgorithm::from_checkpoint(read_file(out / "checkpoint")).generation(),
              static_cast<std::size_t>(c.stop_after));
    const std::string second = driver(out, kRun + " --resume --threads " + (c.second_ranks == 0 ? "2" : "1"));
    run(c.second_ranks == 0 ? second : mpirun(c.second_ranks, second));
    SCOPED_TRACE(c.name);
    expect_same_run(dir / "whole", out);
  }
}

// Starts `command` under /bin/sh without waiting for it; its pid.
pid_t spawn(const std::string& command, const fs::path& output) {
  const std::string line = command + " > " + shell_quote(output) + " 2>&1";
  pid_t pid = 0;
  const char* argv[] = {"/bin/sh", "-c", line.c_str(), nullptr};
  if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) != 0) return -1;
  return pid;
}

TEST(MpiEvolve, AKilledWorkerEndsTheJobWithTheCheckpointIntact) {
  const fs::path dir = scratch_dir("mpi_kill");
  const std::string long_run = " --seed 5 --population 10 --children 8 --generations 40 --dimension 5";
  run(driver(dir / "whole", long_run + " --threads 1"));

  const fs::path out = dir / "killed";
  // 20 ms an evaluation: a generation takes about 60 ms on 3 ranks, so the kill lands mid-run.
  const pid_t job = spawn(mpirun(3, driver(out, long_run + " --threads 1 --sleep-us 20000")), dir / "killed.txt");
  ASSERT_GT(job, 0);
  // Waits for the checkpoint of generation 3 (not for a time: the kill must find a run under way).
  std::size_t generation = 0;
  for (int tries = 0; tries < 1200 && generation < 3; ++tries) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    try {
      generation = animat::ga::GeneticAlgorithm::from_checkpoint(read_file(out / "checkpoint")).generation();
    } catch (const animat::ga::CheckpointError&) {
      // not written yet
    }
  }
  ASSERT_GE(generation, 3u) << read_file(dir / "killed.txt");
  const pid_t worker = static_cast<pid_t>(std::stol(read_file(out / "rank2.pid")));
  ASSERT_EQ(kill(worker, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(job, &status, 0), job);
  const std::string said = read_file(dir / "killed.txt");
  ASSERT_TRUE(WIFEXITED(status)) << said;
  EXPECT_NE(WEXITSTATUS(status), 0) << said;
  EXPECT_NE(said.find("exited on signal 9"), std::string::npos) << said;  // mpirun names the lost rank
  // Rank 0 says which checkpoint is the last when it sees the lost rank first; when mpirun's abort
  // reaches it first it is killed without a word. Either way the checkpoint below must be whole,
  // so the test does not depend on which of the two wins the race.

  // The checkpoint is whole, before the end, and nothing temporary is left behind.
  const auto ga = animat::ga::GeneticAlgorithm::from_checkpoint(read_file(out / "checkpoint"));
  EXPECT_GE(ga.generation(), 3u);
  EXPECT_LT(ga.generation(), 40u) << "the job ended before the kill";
  for (const auto& entry : fs::directory_iterator(out)) EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();

  // Resumed on another number of ranks, the run ends as if never interrupted.
  run(mpirun(2, driver(out, long_run + " --threads 1 --resume")));
  expect_same_run(dir / "whole", out);
}

}  // namespace
