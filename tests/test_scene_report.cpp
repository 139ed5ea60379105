// The reproduction report's measuring part (scenes/report.hpp): the verdict rule, the claims
// table's rows, and campaign.json read with one error naming the field. The report as the
// command writes it: test_cli_report.cpp.
#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "animat/scenes/report.hpp"
#include "paths.hpp"

using namespace animat::scenes::report;
namespace fs = std::filesystem;

TEST(SceneReport, VerdictFollowsTheShareOfRunsTheClaimNeeds) {
  EXPECT_EQ(verdict_of(Need::all, 10, 10), Verdict::reproduced);
  EXPECT_EQ(verdict_of(Need::all, 9, 10), Verdict::partly);
  EXPECT_EQ(verdict_of(Need::all, 0, 10), Verdict::not_reproduced);
  EXPECT_EQ(verdict_of(Need::most, 8, 10), Verdict::reproduced);
  EXPECT_EQ(verdict_of(Need::most, 7, 10), Verdict::partly);
  EXPECT_EQ(verdict_of(Need::most, 4, 5), Verdict::reproduced);
  EXPECT_EQ(verdict_of(Need::most, 3, 5), Verdict::partly);
  EXPECT_EQ(verdict_of(Need::most, 1, 1), Verdict::reproduced);
  EXPECT_EQ(verdict_of(Need::half, 5, 10), Verdict::reproduced);
  EXPECT_EQ(verdict_of(Need::half, 4, 10), Verdict::partly);
  EXPECT_EQ(verdict_of(Need::half, 1, 1), Verdict::reproduced);
  EXPECT_EQ(verdict_of(Need::one, 1, 10), Verdict::reproduced);
  EXPECT_EQ(verdict_of(Need::one, 0, 10), Verdict::not_reproduced);
  EXPECT_EQ(verdict_of(Need::all, 0, 0), Verdict::not_run);
}

TEST(SceneReport, EveryClaimIsOneCompleteRowWithItsOwnId) {
  std::set<std::string> ids;
  for (const Claim& c : claims()) {
    EXPECT_TRUE(ids.insert(c.id).second) << c.id << " appears twice";
    EXPECT_FALSE(c.section.empty()) << c.id;
    EXPECT_FALSE(c.paper.empty()) << c.id;
    EXPECT_FALSE(c.measured.empty()) << c.id;
    EXPECT_TRUE(c.measure) << c.id;
  }
  // The paper's sections 2-4, Table 1 and the Discussion each have claims.
  for (const char* prefix : {"e.", "a.", "abio.", "b.", "bbio.", "c.", "w."})
    EXPECT_TRUE(std::any_of(ids.begin(), ids.end(), [&](const std::string& id) { return id.rfind(prefix, 0) == 0; }))
        << prefix;
}

TEST(SceneReport, CampaignJsonFieldsAreCheckedAndNamed) {
  const fs::path dir = animat::test::scratch_dir("scene_report");
  const std::string good = R"({"format": "animat-reproduce 1", "scale": "quick", "seed": 3, "backend": "ode",
    "command": ["animat", "reproduce", "--out", "DIR"], "preset": "quick", "nodes": [
      {"name": "oscillator", "stage": "oscillator", "runs": [3, 4], "population": 4, "children": 4, "generations": 2,
       "evaluations": 24, "inputs": {"3": "ekeberg", "4": "ekeberg"}, "state": "done", "overrides": ["a.b=1"]}],
    "invocations": [{"wall_s": 1.5, "cpu_s": 2, "peak_rss_kb": 100, "threads": 2, "ranks": 1, "machine": "m",
                     "evaluations": 24}],
    "totals": {"wall_s": 1.5, "cpu_s": 2, "peak_rss_kb": 100, "evaluations": 24}})";
  animat::test::write_file(dir / "campaign.json", good);
  const Campaign c = read_campaign(dir / "campaign.json");
  EXPECT_EQ(c.command, "animat reproduce --out DIR");
  EXPECT_EQ(c.seed, 3u);
  ASSERT_EQ(c.nodes.size(), 1u);
  EXPECT_EQ(c.nodes[0].runs, (std::vector<std::uint64_t>{3, 4}));
  ASSERT_NE(c.nodes[0].input(4), nullptr);
  EXPECT_EQ(*c.nodes[0].input(4), "ekeberg");
  EXPECT_EQ(c.nodes[0].input(5), nullptr);
  EXPECT_EQ(c.nodes[0].overrides, (std::vector<std::string>{"a.b=1"}));
  EXPECT_EQ(c.invocations.at(0).machine, "m");
  EXPECT_DOUBLE_EQ(c.wall_s, 1.5);

  const auto error_of = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    animat::test::write_file(dir / "campaign.json", text);
    try {
      read_campaign(dir / "campaign.json");
    } catch (const ReportError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string f = (dir / "campaign.json").string() + ": ";
  EXPECT_EQ(error_of("\"seed\": 3", "\"seed\": -3"), f + "seed: expected a whole number ≥ 0");
  EXPECT_EQ(error_of("\"runs\": [3, 4]", "\"runs\": [3, \"4\"]"),
            f + "nodes[0].runs[1]: expected a seed (a whole number ≥ 0)");
  EXPECT_EQ(error_of("\"4\": \"ekeberg\"", "\"4\": 4"),
            f + "nodes[0].inputs.4: expected a best.json path relative to the directory, or \"ekeberg\"");
  EXPECT_EQ(error_of("\"cpu_s\": 2,", "\"cpu_s\": null,"), f + "invocations[0].cpu_s: expected a finite number ≥ 0");
  EXPECT_EQ(error_of("\"machine\": \"m\",", ""), f + "invocations[0].machine: missing");
  EXPECT_EQ(error_of("\"overrides\": [\"a.b=1\"]", "\"overrides\": \"a.b=1\""),
            f + "nodes[0].overrides: expected an array of \"key=value\" strings");
}
