// `mpirun -np N animat reproduce ...`: the quick campaign with every rank evaluating gives the
// threaded campaign's best.json files byte for byte and its node results, and a campaign stopped
// through mpirun at a fixed point and resumed under mpirun ends the same. Oversubscribed on
// loopback, so it runs on any machine with mpirun.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <thread>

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

}  // namespace
