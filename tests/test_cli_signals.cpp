// Interrupted and concurrent runs (docs/architecture.md, "Interrupted and concurrent runs"):
// SIGINT, SIGTERM and SIGHUP stop a long run at its next step with exit 128 + the signal, one
// line on stderr, no temporary file left and the earlier outputs untouched; a second run on a
// directory in use is refused with the holder's process id, so two runs never splice a trace.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "cli.hpp"
#include "paths.hpp"

using namespace animat;
namespace fs = std::filesystem;

namespace {

// A neural-only run far longer than any test waits for (the chain at 0.5 ms for 1000 s).
std::vector<std::string> long_run(const fs::path& out) {
  return {"simulate",
          "--scene",
          test::shipped_scene("ekeberg_chain.toml").string(),
          "--set",
          "simulation.duration_s=1000",
          "--out",
          out.string()};
}

// Starts animat with `args`, its stdout and stderr into `log`; with `file_size_limit` > 0 its
// files may grow to that many bytes (RLIMIT_FSIZE), beyond which the kernel sends SIGXFSZ.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log, rlim_t file_size_limit = 0) {
  const std::string bin = test::animat_binary().string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (file_size_limit > 0) {
      const struct rlimit limit { file_size_limit, file_size_limit };
      ::setrlimit(RLIMIT_FSIZE, &limit);
    }
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>(bin.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// Waits (up to a minute: the machine may be busy) until the run has written part of its trace.
bool wait_for_partial_trace(const fs::path& dir, pid_t pid) {
  for (int i = 0; i < 6000; ++i) {
    for (const auto& name : test::temporaries_in(dir)) {
      std::error_code ec;
      if (name.rfind("trace.csv", 0) == 0 && fs::file_size(dir / name, ec) > 0 && !ec) return true;
    }
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;  // ended before it got going
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

int wait_exit(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  if (WIFSIGNALED(status)) return 1000 + WTERMSIG(status);  // killed by the signal: not handled
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A finished short run in `dir`, whose outputs the interrupted ones must not touch.
void earlier_outputs(const fs::path& dir, std::string& trace, std::string& metrics) {
  ASSERT_EQ(test::run_animat("simulate --scene " + test::shell_quote(test::shipped_scene("ekeberg_segment.toml")) +
                             " --duration 1 --out " + test::shell_quote(dir)),
            0);
  trace = test::read_file(dir / "trace.csv");
  metrics = test::read_file(dir / "metrics.json");
  ASSERT_FALSE(trace.empty());
  ASSERT_FALSE(metrics.empty());
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

struct SignalCase {
  int signal;
  int exit_status;
  const char* name;
};

void PrintTo(const SignalCase& c, std::ostream* os) { *os << c.name; }

class CliSignals : public ::testing::TestWithParam<SignalCase> {};

}  // namespace

TEST_P(CliSignals, StopCleanlyAndKeepEarlierOutputs) {
  const auto& c = GetParam();
  const fs::path dir = test::scratch_dir(std::string("cli-signal-") + c.name);
  std::string trace, metrics;
  earlier_outputs(dir / "out", trace, metrics);
  const pid_t pid = spawn(long_run(dir / "out"), dir / "log");
  ASSERT_TRUE(wait_for_partial_trace(dir / "out", pid)) << test::read_file(dir / "log");
  ASSERT_EQ(::kill(pid, c.signal), 0);
  EXPECT_EQ(wait_exit(pid), c.exit_status) << test::read_file(dir / "log");

  const std::string log = test::read_file(dir / "log");
  EXPECT_NE(log.find(std::string("interrupted by ") + c.name), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;  // one line, no progress (not a terminal)
  // No temporary, no lock file, the earlier outputs byte for byte.
  EXPECT_EQ(entries(dir / "out"), (std::vector<std::string>{"metrics.json", "trace.csv"}));
  EXPECT_EQ(test::read_file(dir / "out" / "trace.csv"), trace);
  EXPECT_EQ(test::read_file(dir / "out" / "metrics.json"), metrics);
}

INSTANTIATE_TEST_SUITE_P(Each, CliSignals,
                         ::testing::Values(SignalCase{SIGTERM, 143, "SIGTERM"}, SignalCase{SIGINT, 130, "SIGINT"},
                                           SignalCase{SIGHUP, 129, "SIGHUP"}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(CliSignals, FileSizeLimitStopsTheRunLikeASignal) {
  // SIGXFSZ is handled too: the write beyond the limit fails, the run stops with 128 + SIGXFSZ
  // and its temporary is removed, not left truncated at the limit.
  const fs::path dir = test::scratch_dir("cli-signal-SIGXFSZ");
  std::string trace, metrics;
  earlier_outputs(dir / "out", trace, metrics);
  const pid_t pid = spawn(long_run(dir / "out"), dir / "log", 1 << 20);
  EXPECT_EQ(wait_exit(pid), 128 + SIGXFSZ) << test::read_file(dir / "log");
  const std::string log = test::read_file(dir / "log");
  EXPECT_NE(log.find("interrupted by SIGXFSZ"), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_EQ(entries(dir / "out"), (std::vector<std::string>{"metrics.json", "trace.csv"}));
  EXPECT_EQ(test::read_file(dir / "out" / "trace.csv"), trace);
  EXPECT_EQ(test::read_file(dir / "out" / "metrics.json"), metrics);
}

TEST(CliSignals, SweepStopsAtItsNextStepOnEveryThread) {
  // Points far longer than the test waits, on two threads: both workers stop at their next step.
  const fs::path dir = test::scratch_dir("cli-signal-sweep");
  fs::create_directories(dir / "out");
  const pid_t pid = spawn(
      {"sweep", "--scene", test::shipped_scene("ekeberg_chain.toml").string(), "--vary", "drive.global=0.3,0.4,0.5,0.6",
       "--set", "simulation.duration_s=1000", "--threads", "2", "--out", (dir / "out").string()},
      dir / "log");
  // The sweep announces itself once its lock is held and its points are built.
  bool started = false;
  for (int i = 0; i < 6000 && !started; ++i) {
    started = test::read_file(dir / "log").find("4 points") != std::string::npos;
    if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(started) << test::read_file(dir / "log");
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  EXPECT_EQ(wait_exit(pid), 130) << test::read_file(dir / "log");
  const std::string log = test::read_file(dir / "log");
  EXPECT_NE(log.find("animat sweep: interrupted by SIGINT"), std::string::npos) << log;
  EXPECT_TRUE(entries(dir / "out").empty());
}

TEST(CliConcurrency, RunsStartedTogetherOnOneDirectoryNeverSplice) {
  // Two runs of different lengths race for one directory, several times: each either finishes or
  // is refused, and what is left is exactly one run's trace and metrics, never a mix.
  const fs::path dir = test::scratch_dir("cli-race");
  const std::string scene = test::shipped_scene("ekeberg_segment.toml").string();
  auto run = [&](const std::string& duration, const fs::path& out) {
    return std::vector<std::string>{"simulate", "--scene", scene, "--duration", duration, "--out", out.string()};
  };
  const std::string durations[] = {"2", "3"};
  std::string trace[2], metrics[2];
  for (int k = 0; k < 2; ++k) {
    const fs::path ref = dir / ("ref" + std::to_string(k));
    ASSERT_EQ(wait_exit(spawn(run(durations[k], ref), dir / "ref.log")), 0) << test::read_file(dir / "ref.log");
    trace[k] = test::read_file(ref / "trace.csv");
    metrics[k] = test::read_file(ref / "metrics.json");
  }
  ASSERT_NE(trace[0], trace[1]);
  for (int round = 0; round < 3; ++round) {
    const fs::path out = dir / ("out" + std::to_string(round));
    const pid_t a = spawn(run(durations[0], out), dir / "a.log");
    const pid_t b = spawn(run(durations[1], out), dir / "b.log");
    const int ea = wait_exit(a), eb = wait_exit(b);
    for (const auto& [status, log] : {std::pair{ea, dir / "a.log"}, std::pair{eb, dir / "b.log"}}) {
      const std::string text = test::read_file(log);
      if (status != 0) {
        EXPECT_EQ(status, 1) << text;
        EXPECT_NE(text.find("in use by another animat run (process "), std::string::npos) << text;
      }
    }
    EXPECT_TRUE(ea == 0 || eb == 0);
    const std::string t = test::read_file(out / "trace.csv"), m = test::read_file(out / "metrics.json");
    EXPECT_TRUE((t == trace[0] && m == metrics[0]) || (t == trace[1] && m == metrics[1])) << "round " << round;
    EXPECT_EQ(entries(out), (std::vector<std::string>{"metrics.json", "trace.csv"}));
  }
}

TEST(CliConcurrency, SecondRunOnABusyDirectoryIsRefusedWithTheHoldersPid) {
  const fs::path dir = test::scratch_dir("cli-concurrent");
  std::string trace, metrics;
  earlier_outputs(dir / "out", trace, metrics);
  const pid_t pid = spawn(long_run(dir / "out"), dir / "log");
  ASSERT_TRUE(wait_for_partial_trace(dir / "out", pid)) << test::read_file(dir / "log");

  // simulate, sweep and compare all take the directory's lock; each is refused, naming the holder.
  const std::string segment = test::shell_quote(test::shipped_scene("ekeberg_segment.toml"));
  const std::string out = " --out " + test::shell_quote(dir / "out");
  for (const std::string& cmd : {"simulate --scene " + segment + " --duration 1" + out,
                                 "sweep --scene " + segment + " --vary drive.global=0.3,0.4 --duration 1" + out}) {
    std::string msg;
    EXPECT_EQ(test::run_animat(cmd, &msg), 1) << cmd;
    EXPECT_NE(msg.find("in use by another animat run (process " + std::to_string(pid) + ","), std::string::npos) << msg;
  }
  // The refused runs touched nothing; the holder is still running.
  EXPECT_EQ(test::read_file(dir / "out" / "trace.csv"), trace);
  EXPECT_EQ(test::read_file(dir / "out" / "metrics.json"), metrics);
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, WNOHANG), 0);

  ::kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit(pid), 143);
  // Once the holder is gone the directory is free again.
  EXPECT_EQ(test::run_animat("simulate --scene " + segment + " --duration 1" + out), 0);
  EXPECT_EQ(test::read_file(dir / "out" / "trace.csv"), trace);  // same scene, same bytes
}

TEST(CliConcurrency, LockLeftByAKilledRunDoesNotBlock) {
  // SIGKILL cannot be handled: the lock file stays behind, but the kernel released its lock.
  const fs::path dir = test::scratch_dir("cli-stale-lock");
  fs::create_directories(dir / "out");
  const pid_t pid = spawn(long_run(dir / "out"), dir / "log");
  ASSERT_TRUE(wait_for_partial_trace(dir / "out", pid)) << test::read_file(dir / "log");
  ::kill(pid, SIGKILL);
  EXPECT_EQ(wait_exit(pid), 1000 + SIGKILL);
  EXPECT_TRUE(fs::exists(dir / "out" / ".animat.lock"));
  std::string msg;
  EXPECT_EQ(test::run_animat("simulate --scene " + test::shell_quote(test::shipped_scene("ekeberg_segment.toml")) +
                                 " --duration 1 --out " + test::shell_quote(dir / "out"),
                             &msg),
            0)
      << msg;
  EXPECT_FALSE(fs::exists(dir / "out" / ".animat.lock"));
}

// ---- batch jobs: animat evolve and animat table1 --------------------------------------------------

namespace {

struct BatchCase {
  const char* command;  // "evolve" or "table1"
  int signal;
  int exit_status;
  const char* name;
};

void PrintTo(const BatchCase& c, std::ostream* os) { *os << c.command << '_' << c.name; }

// A small job of each batch command, with fixed seeds; its run directory's log.jsonl.
std::vector<std::string> batch_job(const std::string& command, const fs::path& out) {
  if (command == "evolve")
    return {"evolve", "--stage", "oscillator_bio", "--population", "8",         "--children", "8", "--generations", "6",
            "--seed", "3",       "--no-render",    "--out",        out.string()};
  return {"table1",         "--runs",
          out.string(),     "--evolve",
          "--population",   "3",
          "--generations",  "3",
          "--seed",         "4",
          "--ekeberg-runs", "1",
          "--evolved-runs", "0",
          "--threads",      "2",
          "--set",          "simulation.duration_s=1",
          "--set",          "analysis.settle_s=0.5"};
}
fs::path batch_log(const std::string& command, const fs::path& out) {
  return out / (command == "evolve" ? "run_3" : "run_4") / "log.jsonl";
}

class BatchSignals : public ::testing::TestWithParam<BatchCase> {};

}  // namespace

// Stopped by the signal inside a generation once one is committed: exit 128 + signal with one
// line that says the checkpoints are kept, no temporaries, no abandoned generation committed
// (the log is a prefix of the uninterrupted one: the evaluations in flight did not become failed
// members); then the same command resumes to the uninterrupted result byte for byte.
TEST_P(BatchSignals, StopKeepTheCheckpointAndResumeToTheUninterruptedResult) {
  const auto& c = GetParam();
  const fs::path dir = test::scratch_dir(std::string("batch-signal-") + c.command + "-" + c.name);
  const fs::path ref = dir / "ref", out = dir / "out";
  ASSERT_EQ(test::wait_exit(test::spawn_animat(batch_job(c.command, ref), dir / "ref.log")), 0)
      << test::read_file(dir / "ref.log");
  const std::string ref_columns = test::evolve_fitness_columns(batch_log(c.command, ref));
  const std::string ref_best = test::read_file(batch_log(c.command, ref).parent_path() / "best.json");

  const pid_t pid = test::spawn_animat(batch_job(c.command, out), dir / "log");
  ASSERT_TRUE(test::wait_until(pid, [&] { return test::line_count(batch_log(c.command, out)) >= 2; }))
      << test::read_file(dir / "log");
  ASSERT_EQ(::kill(pid, c.signal), 0);
  EXPECT_EQ(test::wait_exit(pid), c.exit_status) << test::read_file(dir / "log");
  const std::string said = test::read_file(dir / "log");
  EXPECT_NE(said.find(std::string("animat ") + c.command + ": interrupted by " + c.name +
                      "; every run keeps its last committed generation"),
            std::string::npos)
      << said;
  EXPECT_EQ(said.find("no output written"), std::string::npos) << said;
  const fs::path run = batch_log(c.command, out).parent_path();
  EXPECT_TRUE(test::temporaries_in(run).empty());
  EXPECT_TRUE(fs::exists(run / "checkpoint"));
  const std::string kept = test::evolve_fitness_columns(run / "log.jsonl");
  EXPECT_EQ(ref_columns.rfind(kept, 0), 0u) << "committed:\n" << kept << "uninterrupted:\n" << ref_columns;

  std::vector<std::string> again = batch_job(c.command, out);
  if (std::string(c.command) == "evolve") again.push_back("--resume");
  ASSERT_EQ(test::wait_exit(test::spawn_animat(again, dir / "resume.log")), 0) << test::read_file(dir / "resume.log");
  EXPECT_EQ(test::evolve_fitness_columns(run / "log.jsonl"), ref_columns);
  EXPECT_EQ(test::read_file(run / "best.json"), ref_best);
}

INSTANTIATE_TEST_SUITE_P(
    Each, BatchSignals,
    ::testing::Values(BatchCase{"evolve", SIGINT, 130, "SIGINT"}, BatchCase{"evolve", SIGTERM, 143, "SIGTERM"},
                      BatchCase{"evolve", SIGHUP, 129, "SIGHUP"}, BatchCase{"table1", SIGINT, 130, "SIGINT"},
                      BatchCase{"table1", SIGTERM, 143, "SIGTERM"}, BatchCase{"table1", SIGHUP, 129, "SIGHUP"}),
    [](const auto& param_info) { return std::string(param_info.param.command) + "_" + param_info.param.name; });

// Under nohup (SIGHUP ignored when the program starts) a hang-up does not stop the job; SIGTERM,
// sent after it, does, and is what the job reports.
TEST(CliSignals, ASignalIgnoredAtStartStaysIgnored) {
  const fs::path dir = test::scratch_dir("cli-signal-nohup");
  std::vector<std::string> job = batch_job("evolve", dir / "out");
  job[8] = "400";  // --generations: longer than the test
  const pid_t pid = test::spawn_animat(job, dir / "log", {SIGHUP});
  ASSERT_TRUE(test::wait_until(pid, [&] { return test::line_count(batch_log("evolve", dir / "out")) >= 1; }))
      << test::read_file(dir / "log");
  ASSERT_EQ(::kill(pid, SIGHUP), 0);
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  EXPECT_EQ(test::wait_exit(pid), 143) << test::read_file(dir / "log");
  const std::string said = test::read_file(dir / "log");
  EXPECT_NE(said.find("interrupted by SIGTERM"), std::string::npos) << said;
  EXPECT_EQ(said.find("SIGHUP"), std::string::npos) << said;
}

// An evaluation far longer than the test (1000 s of model time each) stops at its next step: the
// job ends within seconds of the signal, not after the evaluation.
TEST(CliSignals, ALongEvaluationStopsWithinAStep) {
  const fs::path dir = test::scratch_dir("cli-signal-long-evaluation");
  const pid_t pid = test::spawn_animat(
      {"evolve", "--stage", "oscillator_bio", "--population", "2", "--children", "1", "--generations", "1", "--seed",
       "1", "--threads", "2", "--set", "simulation.duration_s=1000", "--no-render", "--out", (dir / "out").string()},
      dir / "log");
  // The runner says what it runs once the job is prepared and locked, just before generation 0.
  ASSERT_TRUE(test::wait_until(pid, [&] {
    return test::read_file(dir / "log").find("evaluated on") != std::string::npos;
  })) << test::read_file(dir / "log");
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  EXPECT_EQ(test::wait_exit(pid, std::chrono::seconds(20)), 143) << test::read_file(dir / "log");
  EXPECT_FALSE(fs::exists(dir / "out/run_1/checkpoint")) << "generation 0 was abandoned";
  EXPECT_TRUE(test::temporaries_in(dir / "out/run_1").empty());
}
