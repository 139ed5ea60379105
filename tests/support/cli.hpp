#pragma once
// The built animat executable, for the CLI tests (test_cli_*.cpp), which alone depend on it.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "paths.hpp"

namespace animat::test {
std::filesystem::path animat_binary();
// The built animat with these arguments (already quoted as needed), via run_command.
int run_animat(const std::string& args, std::string* output = nullptr);
// The lines of an `animat evolve` log.jsonl without wall_time_s and evaluator: what must be the
// same whoever evaluated (threads, ranks) and however often the run was resumed.
std::string evolve_fitness_columns(const std::filesystem::path& log);
// The numbers of an `animat reproduce` report, DIR/report.md from its claims to its figures (the
// header's times differ from run to run); "" when the file or a section is missing.
std::string report_numbers(const std::filesystem::path& dir);

// `animat ARGS` started without a shell (so no signal is ignored because it runs in the
// background), stdout and stderr into `log`; the signals in `ignored` are ignored in the child
// before exec, as nohup does for SIGHUP.
pid_t spawn_animat(const std::vector<std::string>& args, const std::filesystem::path& log,
                   const std::vector<int>& ignored = {});
// Polls `ready` (every 5 ms) until it holds, the process ends, or `limit` passes; true if it held.
bool wait_until(pid_t pid, const std::function<bool()>& ready, std::chrono::seconds limit = std::chrono::seconds(120));
// The exit status, 1000 + the signal when killed by one; a process still running after `limit`
// is SIGKILLed and -1 returned, so a hang fails the test instead of blocking it.
int wait_exit(pid_t pid, std::chrono::seconds limit = std::chrono::seconds(120));
// Lines in a file (0 when it does not exist): a job's committed generations in its log.jsonl.
long line_count(const std::filesystem::path& file);
}  // namespace animat::test
