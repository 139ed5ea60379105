// `animat reproduce`: the whole graph at the quick scale (every node's job directory, its inputs,
// GA sizes and evaluation counts in campaign.json against the preset, the walking node read by
// `animat table1 --runs`), SIGKILL at fixed points then --resume ending with the uninterrupted
// campaign's best.json files and node results, a stale input reported without touching anything
// and redone only with --redo-stale, and the flags' errors. Each quick campaign takes seconds.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli.hpp"

using namespace animat;
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

const std::vector<std::string> kNodes{"oscillator", "coupling", "coupling_bio",
                                      "feedback",   "walking",  "oscillator_bio"};

std::string reproduce(const fs::path& dir, const std::string& args = "") {
  return "reproduce --scale quick --threads 2 --out " + test::shell_quote(dir) + (args.empty() ? "" : " " + args);
}

json campaign(const fs::path& dir) { return json::parse(test::read_file(dir / "campaign.json")); }

const json& node(const json& c, const std::string& name) {
  for (const json& n : c.at("nodes"))
    if (n.at("name") == name) return n;
  throw std::runtime_error("no node " + name);
}

// Every file of the campaign but the lock and the pictures, by path: what must not change.
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() != ".png")
      files[fs::relative(e.path(), dir).string()] = test::read_file(e.path());
  return files;
}

// The best.json of every run, by path.
std::map<std::string, std::string> best_files(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& [path, text] : tree(dir))
    if (fs::path(path).filename() == "best.json") files[path] = text;
  return files;
}

}  // namespace

TEST(CliReproduce, QuickScaleRunsTheWholeGraph) {
  const fs::path dir = test::scratch_dir("reproduce_quick");
  std::string out;
  ASSERT_EQ(test::run_animat(reproduce(dir), &out), 0) << out;
  const json c = campaign(dir);
  EXPECT_EQ(c.at("format"), "animat-reproduce 1");
  EXPECT_EQ(c.at("scale"), "quick");
  EXPECT_EQ(c.at("seed"), 1);
  EXPECT_EQ(c.at("backend"), "ode");
  EXPECT_NE(c.at("command").get<std::string>().find("reproduce --scale quick"), std::string::npos);
  // The quick preset's sizes; every run evaluates its population once and its children each generation.
  const std::map<std::string, std::vector<std::size_t>> sizes{{"oscillator", {4, 4, 2}}, {"oscillator_bio", {4, 4, 2}},
                                                              {"coupling", {3, 2, 1}},   {"coupling_bio", {3, 2, 1}},
                                                              {"feedback", {2, 1, 1}},   {"walking", {3, 2, 1}}};
  std::uint64_t evaluations = 0;
  ASSERT_EQ(c.at("nodes").size(), kNodes.size());
  for (const std::string& name : kNodes) {
    SCOPED_TRACE(name);
    const json& n = node(c, name);
    const auto& s = sizes.at(name);
    EXPECT_EQ(n.at("stage"), name);
    EXPECT_EQ(n.at("state"), "done");
    EXPECT_EQ(n.at("runs"), json::array({1, 2}));
    EXPECT_EQ(n.at("population"), s[0]);
    EXPECT_EQ(n.at("children"), s[1]);
    EXPECT_EQ(n.at("generations"), s[2]);
    EXPECT_EQ(n.at("evaluations"), 2 * (s[0] + s[2] * s[1]));
    evaluations += n.at("evaluations").get<std::uint64_t>();
    for (const char* seed : {"1", "2"}) {
      const fs::path run = dir / name / (std::string("run_") + seed);
      for (const char* f : {"log.jsonl", "best.json", "checkpoint", "fitness.png"})
        EXPECT_TRUE(fs::exists(run / f)) << run / f;
      const json best = json::parse(test::read_file(run / "best.json"));
      EXPECT_EQ(best.at("stage"), name);
      EXPECT_EQ(n.at("results").at(seed).at("best_fitness").get<double>(), best.at("fitness").get<double>());
    }
  }
  // The inputs: coupling run k on oscillator run k; feedback and the second walking run on the
  // best swimmer of stage (b), walking run 1 on Ekeberg's controller.
  EXPECT_EQ(node(c, "coupling").at("inputs").at("2"), "oscillator/run_2/best.json");
  EXPECT_EQ(node(c, "coupling_bio").at("inputs").at("1"), "ekeberg");
  const std::string winner = node(c, "feedback").at("winner");
  EXPECT_EQ(node(c, "feedback").at("inputs").at("1"), winner);
  EXPECT_EQ(node(c, "walking").at("inputs").at("1"), "ekeberg");
  EXPECT_EQ(node(c, "walking").at("inputs").at("2"), winner);
  double best_b = 0;
  std::string best_at;
  for (const char* from : {"coupling", "coupling_bio"}) {
    for (const char* seed : {"1", "2"}) {
      const double f = node(c, from).at("results").at(seed).at("best_fitness");
      if (f > best_b) best_b = f, best_at = std::string(from) + "/run_" + seed + "/best.json";
    }
    if (best_b > 0) break;  // coupling_bio only when no coupling run swims
  }
  EXPECT_EQ(winner, best_at);
  const json feedback_best = json::parse(test::read_file(dir / "feedback/run_1/best.json"));
  EXPECT_EQ(feedback_best.at("spec").at("from_genome"), test::read_file(dir / winner))
      << "feedback rests on the winner";
  // The invocation's cost.
  ASSERT_EQ(c.at("invocations").size(), 1u);
  const json& inv = c.at("invocations")[0];
  EXPECT_EQ(inv.at("status"), "finished");
  EXPECT_EQ(inv.at("threads"), 2);
  EXPECT_EQ(inv.at("ranks"), 1);
  EXPECT_EQ(inv.at("evaluations"), evaluations);
  EXPECT_GT(inv.at("cpu_s").get<double>(), 0.0);
  EXPECT_GT(inv.at("wall_s").get<double>(), 0.0);
  EXPECT_GT(inv.at("peak_rss_kb").get<long>(), 0);
  EXPECT_EQ(c.at("totals").at("evaluations"), evaluations);
  for (const std::string& name : kNodes) {
    EXPECT_EQ(inv.at("nodes").at(name).at("evaluations"), node(c, name).at("evaluations")) << name;
    EXPECT_GT(inv.at("nodes").at(name).at("cpu_s").get<double>(), 0.0) << name;
    EXPECT_EQ(c.at("totals").at("nodes").at(name), inv.at("nodes").at(name)) << name;
  }

  // The walking node is a Table 1 batch, each node an evolve job.
  ASSERT_EQ(test::run_animat("table1 --runs " + test::shell_quote(dir / "walking"), &out), 0) << out;
  EXPECT_NE(test::read_file(dir / "walking/table1.csv").find("\n1,Ekeberg,"), std::string::npos);
  EXPECT_NE(test::read_file(dir / "walking/table1.csv").find("\n2,evolved,"), std::string::npos);
  ASSERT_EQ(test::run_animat("evolve --resume --no-render --out " + test::shell_quote(dir / "oscillator"), &out), 0)
      << out;
  EXPECT_NE(out.find("nothing to do"), std::string::npos) << out;

  // The same command again is refused; with --resume it is a no-op that records its invocation.
  const auto before = best_files(dir);
  EXPECT_EQ(test::run_animat(reproduce(dir), &out), 1) << out;
  EXPECT_NE(out.find("campaign.json exists: add --resume"), std::string::npos) << out;
  ASSERT_EQ(test::run_animat(reproduce(dir, "--resume"), &out), 0) << out;
  EXPECT_EQ(best_files(dir), before);
  const json again = campaign(dir);
  EXPECT_EQ(again.at("nodes"), c.at("nodes"));
  ASSERT_EQ(again.at("invocations").size(), 2u);
  EXPECT_EQ(again.at("invocations")[1].at("evaluations"), 0);
  EXPECT_EQ(again.at("totals").at("evaluations"), evaluations);
  // --resume alone takes the campaign's own settings.
  ASSERT_EQ(test::run_animat("reproduce --resume --out " + test::shell_quote(dir), &out), 0) << out;
  EXPECT_EQ(campaign(dir).at("nodes"), c.at("nodes"));
  ASSERT_EQ(test::run_animat("reproduce --report-only --out " + test::shell_quote(dir), &out), 0) << out;
}

// SIGKILL at fixed points (logged in the failure message), then --resume each time: the same
// best.json files, byte for byte, and the same node results as the campaign run without a stop.
TEST(CliReproduce, KilledAtFixedPointsResumesToTheUninterruptedCampaign) {
  const fs::path dir = test::scratch_dir("reproduce_kill");
  std::string out;
  ASSERT_EQ(test::run_animat(reproduce(dir / "whole", "--no-render"), &out), 0) << out;
  const fs::path job = dir / "killed";
  struct Point {
    std::string file;
    long lines;
  };
  // Inside the first node's generations, inside the stage (b) runs, inside Table 1's runs.
  const std::vector<Point> points{
      {"oscillator/run_1/log.jsonl", 2}, {"coupling_bio/run_2/log.jsonl", 1}, {"walking/run_1/log.jsonl", 1}};
  std::vector<std::string> args{"reproduce", "--scale",     "quick", "--threads",
                                "2",         "--no-render", "--out", job.string()};
  int kills = 0;
  for (const Point& p : points) {
    SCOPED_TRACE("kill once " + p.file + " has " + std::to_string(p.lines) + " lines");
    const fs::path said = dir / (std::to_string(&p - points.data()) + ".txt");
    const pid_t pid = test::spawn_animat(args, said);
    const bool reached = test::wait_until(pid, [&] { return test::line_count(job / p.file) >= p.lines; });
    if (::kill(pid, SIGKILL) == 0) ++kills;
    test::wait_exit(pid);
    ASSERT_TRUE(reached) << test::read_file(said);
    if (args.back() != "--resume") args.push_back("--resume");
  }
  EXPECT_GE(kills, 2) << "the campaign ended before most kill points";
  ASSERT_EQ(test::wait_exit(test::spawn_animat(args, dir / "last.txt")), 0) << test::read_file(dir / "last.txt");
  EXPECT_EQ(best_files(job), best_files(dir / "whole"));
  EXPECT_EQ(best_files(job).size(), 12u);
  EXPECT_EQ(campaign(job).at("nodes"), campaign(dir / "whole").at("nodes"));
  for (const std::string& n : kNodes)
    for (const char* run : {"run_1", "run_2"})
      EXPECT_EQ(test::evolve_fitness_columns(job / n / run / "log.jsonl"),
                test::evolve_fitness_columns(dir / "whole" / n / run / "log.jsonl"))
          << n << '/' << run;
  EXPECT_GE(campaign(job).at("invocations").size(), 2u);
  // The report's numbers: its claims and the runs they rest on.
  EXPECT_FALSE(test::report_numbers(dir / "whole").empty());
  EXPECT_EQ(test::report_numbers(job), test::report_numbers(dir / "whole"));
}

// A finished oscillator run's best.json edited: coupling run 1 (made from it) is stale. --resume
// names it and the flag and changes nothing; --redo-stale redoes it on the edited input.
TEST(CliReproduce, AStaleRunIsReportedAndRedoneOnlyWhenAsked) {
  const fs::path dir = test::scratch_dir("reproduce_stale");
  std::string out;
  ASSERT_EQ(test::run_animat(reproduce(dir, "--no-render"), &out), 0) << out;
  const fs::path input = dir / "oscillator/run_1/best.json";
  json best = json::parse(test::read_file(input));
  best["genome"][0] = best["genome"][0].get<double>() == 0.5 ? 0.25 : 0.5;
  test::write_file(input, best.dump(2) + "\n");
  const auto before = tree(dir);
  EXPECT_EQ(test::run_animat(reproduce(dir, "--resume --no-render"), &out), 1) << out;
  EXPECT_NE(out.find((dir / "coupling/run_1").string() + " (node coupling)"), std::string::npos) << out;
  EXPECT_EQ(out.find("coupling/run_2"), std::string::npos) << out;
  EXPECT_NE(out.find("--redo-stale"), std::string::npos) << out;
  EXPECT_EQ(tree(dir), before) << "nothing is touched";

  // Other GA sizes make a node stale too.
  EXPECT_EQ(test::run_animat(reproduce(dir, "--resume --no-render --population oscillator_bio=5"), &out), 1) << out;
  EXPECT_NE(out.find("(node oscillator_bio): made with population 4"), std::string::npos) << out;
  EXPECT_EQ(tree(dir), before);

  ASSERT_EQ(test::run_animat(reproduce(dir, "--resume --redo-stale --no-render"), &out), 0) << out;
  EXPECT_NE(out.find("coupling/run_1 is stale"), std::string::npos) << out;
  const json redone = json::parse(test::read_file(dir / "coupling/run_1/best.json"));
  EXPECT_EQ(redone.at("spec").at("from_genome"), test::read_file(input));
  EXPECT_EQ(test::read_file(dir / "coupling/run_2/best.json"), before.at("coupling/run_2/best.json"));
  const json done = campaign(dir);  // a named value: the loop must not outlive a temporary
  for (const json& n : done.at("nodes")) EXPECT_EQ(n.at("state"), "done") << n.at("name");
}

TEST(CliReproduce, HelpAndBadFlags) {
  std::string out;
  ASSERT_EQ(test::run_animat("reproduce --help", &out), 0) << out;
  for (const std::string& n : kNodes) EXPECT_NE(out.find(n), std::string::npos) << n;
  for (const char* flag : {"--scale", "--resume", "--redo-stale", "--report-only", "--population", "--generations",
                           "--runs", "--backend", "--threads", "--set", "mpirun"})
    EXPECT_NE(out.find(flag), std::string::npos) << flag;
  const fs::path dir = test::scratch_dir("reproduce_flags");
  const std::string at = " --out " + test::shell_quote(dir / "c");
  EXPECT_EQ(test::run_animat("reproduce --population nosuch=3" + at, &out), 1) << out;
  EXPECT_NE(out.find("--population nosuch=3: expected NODE=N with NODE one of oscillator, coupling"), std::string::npos)
      << out;
  EXPECT_EQ(test::run_animat("reproduce --generations walking=0x10" + at, &out), 1) << out;
  EXPECT_NE(out.find("--generations walking=0x10: N must be"), std::string::npos) << out;
  EXPECT_EQ(test::run_animat("reproduce --scale quick --runs coupling=3" + at, &out), 1) << out;
  EXPECT_NE(out.find("--runs coupling=3"), std::string::npos) << out;
  EXPECT_EQ(test::run_animat("reproduce --scale huge" + at, &out), 2) << out;
  EXPECT_EQ(test::run_animat("reproduce --report-only --resume" + at, &out), 2) << out;
  EXPECT_EQ(test::run_animat("reproduce --report-only" + at, &out), 1) << out;
  EXPECT_NE(out.find("campaign.json does not exist"), std::string::npos) << out;
  EXPECT_EQ(test::run_animat("reproduce --scale quick", &out), 2) << out;
  EXPECT_FALSE(fs::exists(dir / "c")) << "no flag error leaves a directory";
}

// A second reconstruction (here the stiff trunk muscles of lamprey_swim_stiff) is a campaign of its
// own: the override reaches every node with a body, the report's reconstruction table shows it, a
// resume keeps it, and a resume with another value is stale.
TEST(CliReproduce, ASceneOverrideMakesTheCampaignsReconstruction) {
  const fs::path dir = test::scratch_dir("reproduce_set");
  const std::string stiff = "--set muscle.trunk.alpha=0.0099 --set muscle.trunk.gamma=50";
  std::string out;
  ASSERT_EQ(test::run_animat(reproduce(dir, stiff + " --no-render"), &out), 0) << out;
  const json c = campaign(dir);
  EXPECT_EQ(c.at("scale"), "quick");
  for (const std::string& n : kNodes) {
    const auto overrides = node(c, n).at("overrides").get<std::vector<std::string>>();
    const bool body = n != "oscillator" && n != "oscillator_bio";
    EXPECT_EQ(std::count(overrides.begin(), overrides.end(), "muscle.trunk.gamma=50"), body ? 1 : 0) << n;
  }
  for (const char* run : {"coupling/run_1", "feedback/run_2", "walking/run_1"}) {
    const json best = json::parse(test::read_file(dir / run / "best.json"));
    const auto o = best.at("spec").at("overrides").get<std::vector<std::string>>();
    EXPECT_NE(std::find(o.begin(), o.end(), "muscle.trunk.alpha=0.0099"), o.end()) << run;
  }
  const std::string report = test::read_file(dir / "report.md");
  EXPECT_NE(report.find("| `muscle.trunk.gamma` | 50 | 50 |"), std::string::npos) << report.substr(0, 3000);
  EXPECT_NE(report.find("| `muscle.trunk.alpha` | 0.0099 | 0.0099 |"), std::string::npos);

  const auto before = best_files(dir);
  // Without --set and without --scale the resume keeps the campaign's overrides; with them again,
  // the same; with another value the runs are stale and nothing is touched.
  EXPECT_EQ(test::run_animat("reproduce --resume --no-render --out " + test::shell_quote(dir), &out), 0) << out;
  EXPECT_EQ(test::run_animat("reproduce --resume --no-render --out " + test::shell_quote(dir) + " " + stiff, &out), 0)
      << out;
  EXPECT_EQ(best_files(dir), before) << "nothing redone";
  const auto done = tree(dir);
  EXPECT_EQ(test::run_animat(reproduce(dir, "--resume --no-render --set muscle.trunk.gamma=40"), &out), 1) << out;
  EXPECT_NE(out.find("(node coupling)"), std::string::npos) << out;
  EXPECT_NE(out.find("--redo-stale"), std::string::npos) << out;
  EXPECT_EQ(tree(dir), done) << "nothing is touched";
  EXPECT_EQ(test::run_animat(reproduce(dir, "--resume --set muscle.trunk.nosuch=1"), &out), 1) << out;
  EXPECT_NE(out.find("muscle.trunk.nosuch"), std::string::npos) << out;
}
