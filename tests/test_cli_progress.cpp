// The progress line of long runs (tools/src/progress.hpp): drawn on stderr when it is a terminal,
// erased when the run ends, and absent when stderr is a pipe or a file (every other CLI test
// checks the latter through its captured output).
#include <fcntl.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli.hpp"
#include "paths.hpp"

using namespace animat;
namespace fs = std::filesystem;

namespace {

// Runs animat with its stderr on a pseudo-terminal (stdout into `out_log`); returns the exit
// status and what the terminal received.
int run_on_terminal(const std::vector<std::string>& args, const fs::path& out_log, std::string& terminal) {
  int master = -1, slave = -1;
  if (::openpty(&master, &slave, nullptr, nullptr, nullptr) != 0) return -1;
  const std::string bin = test::animat_binary().string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(master);
    const int fd = ::open(out_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(slave, 2);
    std::vector<char*> argv{const_cast<char*>(bin.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(slave);
  char buf[4096];
  for (ssize_t n; (n = ::read(master, buf, sizeof buf)) > 0;) terminal.append(buf, static_cast<std::size_t>(n));
  ::close(master);  // read() fails with EIO once the child has closed the terminal's last end
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(CliProgress, SimulateDrawsAProgressLineOnATerminalAndErasesIt) {
  const fs::path dir = test::scratch_dir("cli-progress");
  std::string terminal;
  ASSERT_EQ(run_on_terminal({"simulate", "--scene", test::shipped_scene("ekeberg_segment.toml").string(), "--duration",
                             "2", "--out", (dir / "out").string()},
                            dir / "stdout", terminal),
            0)
      << terminal;
  EXPECT_NE(terminal.find("\r\033[Ksimulate: "), std::string::npos) << terminal;
  EXPECT_NE(terminal.find(" %  t = "), std::string::npos) << terminal;
  EXPECT_EQ(terminal.substr(terminal.size() - 4), "\r\033[K") << terminal;  // erased at the end
  // The command's report goes to stdout as without a terminal, with no progress in it.
  const std::string out = test::read_file(dir / "stdout");
  EXPECT_FALSE(out.empty());
  EXPECT_EQ(out.find('\r'), std::string::npos) << out;
}
