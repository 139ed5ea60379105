// `mpirun -np N animat reproduce ...`: the quick campaign with every rank evaluating gives the
// threaded campaign's best.json files byte for byte and its node results, and a campaign stopped
// through mpirun at a fixed point, or SIGKILLed with its launcher and ranks at fixed points, and
// resumed under mpirun ends the same. Oversubscribed on loopback, so it runs on any machine with
// mpirun.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mpi_cli.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace animat;
using test::animat_cmd;
using test::mpirun;

std::string campaign(const fs::path& dir) {
  return " reproduce --scale quick --no-render --out " + test::shell_quote(dir);
}

std::map<std::string, std::string> best_files(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() == "best.json")
      files[fs::relative(e.path(), dir).string()] = test::read_file(e.path());
  return files;
}

nlohmann::json nodes(const fs::path& dir) {
  return nlohmann::json::parse(test::read_file(dir / "campaign.json")).at("nodes");
}

TEST(MpiCliReproduce, RanksGiveTheThreadedCampaignAndResumeAfterAStop) {
  const fs::path dir = test::scratch_dir("mpi_cli_reproduce");
  std::string out;
  ASSERT_EQ(test::run_command(animat_cmd(campaign(dir / "threads") + " --threads 2"), &out), 0) << out;
  ASSERT_EQ(test::run_command(mpirun(2, animat_cmd(campaign(dir / "ranks"))), &out), 0) << out;
  EXPECT_NE(out.find("evaluated on 2 MPI ranks"), std::string::npos) << out;
  EXPECT_EQ(best_files(dir / "ranks"), best_files(dir / "threads"));
  EXPECT_FALSE(test::report_numbers(dir / "threads").empty());
  EXPECT_EQ(test::report_numbers(dir / "ranks"), test::report_numbers(dir / "threads"));
  EXPECT_EQ(best_files(dir / "ranks").size(), 12u);
  EXPECT_EQ(nodes(dir / "ranks"), nodes(dir / "threads"));
  const auto invocation = nlohmann::json::parse(test::read_file(dir / "ranks/campaign.json")).at("invocations")[0];
  EXPECT_EQ(invocation.at("ranks"), 2);

  // SIGINT to mpirun once the coupling node has committed a generation, then --resume under mpirun.
  const fs::path stopped = dir / "stopped";
  const std::string line =
      "exec " + mpirun(2, animat_cmd(campaign(stopped))) + " > " + test::shell_quote(dir / "stopped.txt") + " 2>&1";
  const char* argv[] = {"/bin/sh", "-c", line.c_str(), nullptr};
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  for (int polls = 0; polls < 12000 && test::line_count(stopped / "coupling/run_1/log.jsonl") < 1; ++polls)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GE(test::line_count(stopped / "coupling/run_1/log.jsonl"), 1) << test::read_file(dir / "stopped.txt");
  ASSERT_EQ(kill(pid, SIGINT), 0);
  // Open MPI's mpiexec now and then leaves its ranks unreaped after forwarding the signal, though
  // both have ended: the ranks' own stop is what is asserted (rank 0's "interrupted" line), and a
  // launcher still waiting a minute later is stopped so the resume can be checked.
  int status = 0;
  bool reaped = false;
  for (int polls = 0; polls < 6000 && !reaped; ++polls) {
    reaped = waitpid(pid, &status, WNOHANG) == pid;
    if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_NE(test::read_file(dir / "stopped.txt").find("interrupted by"), std::string::npos)
      << test::read_file(dir / "stopped.txt");
  if (reaped) {
    ASSERT_TRUE(WIFEXITED(status)) << test::read_file(dir / "stopped.txt");
    EXPECT_NE(WEXITSTATUS(status), 0) << test::read_file(dir / "stopped.txt");
  } else {
    kill(pid, SIGKILL);
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
  }
  ASSERT_EQ(test::run_command(mpirun(2, animat_cmd(campaign(stopped) + " --resume")), &out), 0) << out;
  EXPECT_EQ(best_files(stopped), best_files(dir / "threads"));
  EXPECT_EQ(test::report_numbers(stopped), test::report_numbers(dir / "threads"));
  EXPECT_EQ(nodes(stopped), nodes(dir / "threads"));
}

// The processes started under `pid`, from /proc: mpirun starts each rank in a process group of
// its own, so a kill of the launcher's group does not reach them.
std::vector<pid_t> descendants(pid_t pid) {
  std::multimap<pid_t, pid_t> children;  // parent -> child
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state = 0;
    pid_t parent = 0;
    rest >> state >> parent;
    children.emplace(parent, static_cast<pid_t>(std::stol(name)));
  }
  std::vector<pid_t> all, todo{pid};
  while (!todo.empty()) {
    const pid_t p = todo.back();
    todo.pop_back();
    for (auto [it, end] = children.equal_range(p); it != end; ++it) {
      all.push_back(it->second);
      todo.push_back(it->second);
    }
  }
  return all;
}

// Alive and not a zombie.
bool running(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = stat.rfind(')');
  return close != std::string::npos && close + 2 < stat.size() && stat[close + 2] != 'Z' && stat[close + 2] != 'X';
}

// A scheduler's kill: SIGKILL to the launcher and every rank it started, inside
// the stage (b) runs and inside Table 1's, then --resume under mpirun: the threaded campaign's
// best.json files, node results and report numbers.
TEST(MpiCliReproduce, KilledWithItsRanksAtFixedPointsResumesToTheThreadedCampaign) {
  const fs::path dir = test::scratch_dir("mpi_cli_reproduce_kill");
  std::string out;
  ASSERT_EQ(test::run_command(animat_cmd(campaign(dir / "threads") + " --threads 2"), &out), 0) << out;
  const fs::path killed = dir / "killed";
  int kills = 0;
  bool resume = false;
  for (const char* file : {"coupling/run_1/log.jsonl", "walking/run_1/log.jsonl"}) {
    SCOPED_TRACE(std::string("kill once ") + file + " has a line");
    const fs::path said = dir / (std::to_string(kills) + ".txt");
    const std::string line = "exec " + mpirun(2, animat_cmd(campaign(killed) + (resume ? " --resume" : ""))) + " > " +
                             test::shell_quote(said) + " 2>&1";
    const char* argv[] = {"/bin/sh", "-c", line.c_str(), nullptr};
    pid_t pid = 0;  // the launcher: the shell execs it
    ASSERT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
    bool reached = false;
    for (int polls = 0; polls < 12000 && !reached; ++polls) {
      reached = test::line_count(killed / file) >= 1;
      if (!reached) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const std::vector<pid_t> job = descendants(pid);
    for (const pid_t p : job) ::kill(p, SIGKILL);
    if (::kill(pid, SIGKILL) == 0) ++kills;
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(reached) << test::read_file(said);
    EXPECT_GE(job.size(), 2u) << "the ranks were found";
    // Nothing of the killed job still holds the campaign's lock when the next command starts.
    for (const pid_t p : job) {
      for (int polls = 0; polls < 1000 && running(p); ++polls)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      EXPECT_FALSE(running(p)) << "process " << p << " of the killed job is still alive";
    }
    resume = true;
  }
  EXPECT_EQ(kills, 2);
  ASSERT_EQ(test::run_command(mpirun(2, animat_cmd(campaign(killed) + " --resume")), &out), 0) << out;
  EXPECT_EQ(best_files(killed), best_files(dir / "threads"));
  EXPECT_EQ(nodes(killed), nodes(dir / "threads"));
  EXPECT_FALSE(test::report_numbers(dir / "threads").empty());
  EXPECT_EQ(test::report_numbers(killed), test::report_numbers(dir / "threads"));
  EXPECT_GE(nlohmann::json::parse(test::read_file(killed / "campaign.json")).at("invocations").size(), 3u);
}

}  // namespace
