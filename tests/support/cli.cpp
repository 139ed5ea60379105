#include "cli.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

namespace animat::test {
std::filesystem::path animat_binary() { return ANIMAT_BINARY; }

int run_animat(const std::string& args, std::string* output) {
  return run_command(shell_quote(animat_binary()) + " " + args, output);
}

std::string evolve_fitness_columns(const std::filesystem::path& log) {
  std::istringstream in(read_file(log));
  std::string text;
  for (std::string line; std::getline(in, line);) {
    auto j = nlohmann::json::parse(line);
    j.erase("wall_time_s");
    j.erase("evaluator");
    text += j.dump() + "\n";
  }
  return text;
}

std::string report_numbers(const std::filesystem::path& dir) {
  if (!std::filesystem::is_regular_file(dir / "report.md")) return "";
  const std::string md = read_file(dir / "report.md");
  const auto from = md.find("## Claims"), to = md.find("## Figures");
  return from == std::string::npos || to == std::string::npos || to < from ? "" : md.substr(from, to - from);
}

pid_t spawn_animat(const std::vector<std::string>& args, const std::filesystem::path& log,
                   const std::vector<int>& ignored) {
  const std::string bin = animat_binary().string();
  std::vector<std::string> argv_text{bin};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    for (const int sig : ignored) ::signal(sig, SIG_IGN);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

bool wait_until(pid_t pid, const std::function<bool()>& ready, std::chrono::seconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (ready()) return true;
    siginfo_t info{};
    // Ended (and left for wait_exit to reap)?
    if (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid)
      return ready();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

int wait_exit(pid_t pid, std::chrono::seconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (true) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0) return -1;
    if (std::chrono::steady_clock::now() >= end) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (WIFSIGNALED(status)) return 1000 + WTERMSIG(status);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

long line_count(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) return 0;
  const std::string text = read_file(file);
  return static_cast<long>(std::count(text.begin(), text.end(), '\n'));
}
}  // namespace animat::test
