// The outputs of a small `animat evolve` of every stage and of a small `animat table1 --evolve`,
// recorded as test data (tests/golden/stages/, with the commands), rerun: the same seeds give the
// same genes, fitness, metrics and log.jsonl fitness columns to the last bit. A run recorded on
// the reference mechanics reruns with --backend reference (the stages' default is ODE).
#include <algorithm>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>

#include "cli.hpp"
#include "paths.hpp"

using namespace animat;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  for (auto at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

// A metric's value as recorded: NaN was written null by the recording, "nan" by the genome file.
bool same_value(const json& recorded, const json& now) {
  const bool nan_then = recorded.is_null() || recorded == "nan";
  const bool nan_now = now.is_null() || now == "nan";
  if (nan_then || nan_now) return nan_then == nan_now;
  return recorded == now;
}

// The metrics of a best.json as name/value pairs, whether written as an array of {name, value} or
// as an object.
std::vector<std::pair<std::string, json>> metrics_of(const json& m) {
  std::vector<std::pair<std::string, json>> out;
  if (m.is_array()) {
    for (const auto& x : m) {
      if (x.is_array())
        out.emplace_back(x.at(0).get<std::string>(), x.at(1));
      else
        out.emplace_back(x.at("name").get<std::string>(), x.at("value"));
    }
  } else {
    for (const auto& [k, v] : m.items()) out.emplace_back(k, v);
  }
  return out;
}

// The best.json under `dir` (any run directory) whose seed is `seed`.
std::optional<json> best_of_seed(const fs::path& dir, std::uint64_t seed) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename() != "best.json") continue;
    json b = json::parse(test::read_file(e.path()));
    if (b.value("seed", std::uint64_t{0}) == seed) return b;
  }
  return std::nullopt;
}

void check_case(const std::string& name) {
  const json golden =
      json::parse(test::read_file(test::source_dir() / "tests" / "golden" / "stages" / (name + ".json")));
  const fs::path out = test::scratch_dir("stage_outputs_" + name) / "out";
  std::string command = golden.at("command").get<std::string>();
  ASSERT_EQ(command.rfind("animat ", 0), 0u);
  command = replaced(command.substr(7), "@SRC@", test::source_dir().string());
  command = replaced(command, "@OUT@", test::shell_quote(out));
  if (golden.at("recorded_backend") == "reference") command += " --backend reference";
  std::string output;
  ASSERT_EQ(test::run_animat(command, &output), 0) << command << "\n" << output;
  for (const auto& run : golden.at("runs")) {
    const auto seed = run.at("seed").get<std::uint64_t>();
    const auto best = best_of_seed(out, seed);
    ASSERT_TRUE(best) << name << ": no best.json of seed " << seed;
    EXPECT_EQ(best->at("genome"), run.at("genome")) << name << " seed " << seed;
    EXPECT_EQ(best->at("fitness").get<double>(), run.at("fitness").get<double>()) << name << " seed " << seed;
    EXPECT_EQ(best->at("failed"), run.at("failed")) << name;
    EXPECT_EQ(best->at("generation"), run.at("generation")) << name;
    const auto then = metrics_of(run.at("metrics"));
    auto now = metrics_of(best->at("metrics"));
    // A recording that kept the metrics as a JSON object holds them by name, not in order.
    if (run.at("metrics").is_object())
      std::sort(now.begin(), now.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    ASSERT_EQ(now.size(), then.size()) << name;
    for (std::size_t i = 0; i < then.size(); ++i) {
      EXPECT_EQ(now[i].first, then[i].first) << name;
      EXPECT_TRUE(same_value(then[i].second, now[i].second))
          << name << " " << then[i].first << ": " << then[i].second << " then, " << now[i].second << " now";
    }
    if (!run.contains("log")) continue;  // a table1 run: its best.json values
    fs::path log;
    for (const auto& e : fs::recursive_directory_iterator(out))
      if (e.path().filename() == "log.jsonl" && e.path().parent_path().filename() == run.at("run").get<std::string>())
        log = e.path();
    ASSERT_FALSE(log.empty()) << name;
    std::istringstream lines(test::evolve_fitness_columns(log));
    std::size_t k = 0;
    for (std::string line; std::getline(lines, line); ++k) {
      ASSERT_LT(k, run.at("log").size()) << name;
      EXPECT_EQ(json::parse(line), run.at("log")[k]) << name << " log line " << k;
    }
    EXPECT_EQ(k, run.at("log").size()) << name;
  }
}

TEST(StageOutputs, Oscillator) { check_case("oscillator"); }
TEST(StageOutputs, OscillatorBio) { check_case("oscillator_bio"); }
TEST(StageOutputs, Coupling) { check_case("coupling"); }
TEST(StageOutputs, CouplingBio) { check_case("coupling_bio"); }
TEST(StageOutputs, Feedback) { check_case("feedback"); }
TEST(StageOutputs, Walking) { check_case("walking"); }
TEST(StageOutputs, Table1) { check_case("table1"); }

}  // namespace
