// The reproduction report (`animat report --dir DIR`, the call `animat reproduce --report-only`
// makes) on a tiny campaign made here with `animat evolve` and `animat table1`: a row and a
// verdict for every claim of the claims table, the header's GA sizes and evaluations against
// campaign.json and the runs' logs, rows that follow an edited best.json, "not run" rows for a
// missing node, and one clear error for a bad campaign.json.
#include <algorithm>
#include <regex>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "animat/scenes/report.hpp"
#include "cli.hpp"

using namespace animat;
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// The last line's total_evaluations of a run's log.jsonl.
std::uint64_t logged_evaluations(const fs::path& log) {
  std::string text = test::read_file(log);
  while (!text.empty() && text.back() == '\n') text.pop_back();
  return json::parse(text.substr(text.rfind('\n') + 1)).at("total_evaluations").get<std::uint64_t>();
}

struct NodePlan {
  std::string name;
  std::vector<int> seeds;
  int population, generations;
  std::string input;  // "ekeberg" or a best.json relative to the directory
};

const std::vector<NodePlan>& plans() {
  static const std::vector<NodePlan> p{
      {"oscillator", {1, 2}, 6, 2, "ekeberg"},
      {"coupling", {1}, 4, 1, "oscillator/run_1/best.json"},
      {"oscillator_bio", {1}, 4, 1, "ekeberg"},
      {"coupling_bio", {1}, 4, 1, "ekeberg"},
      {"feedback", {1}, 3, 1, "coupling_bio/run_1/best.json"},
      {"walking", {1}, 3, 1, "ekeberg"},
  };
  return p;
}

json campaign_json(const fs::path& dir) {
  json nodes = json::array();
  std::uint64_t total = 0;
  for (const NodePlan& p : plans()) {
    json n;
    n["name"] = p.name;
    n["stage"] = p.name;
    n["runs"] = p.seeds;
    n["population"] = p.population;
    n["children"] = p.population;
    n["generations"] = p.generations;
    std::uint64_t e = 0;
    json inputs = json::object();
    for (int s : p.seeds) {
      e += logged_evaluations(dir / p.name / ("run_" + std::to_string(s)) / "log.jsonl");
      inputs[std::to_string(s)] = p.input;
    }
    n["evaluations"] = e;
    n["inputs"] = inputs;
    n["state"] = "done";
    total += e;
    nodes.push_back(n);
  }
  json inv = {{"wall_s", 12.5},      {"cpu_s", 20.25}, {"peak_rss_kb", 61440},
              {"threads", 2},        {"ranks", 1},     {"machine", "test machine"},
              {"evaluations", total}};
  return {{"format", scenes::report::kCampaignFormat},
          {"scale", "tiny"},
          {"seed", 1},
          {"backend", "reference"},
          {"command", "animat reproduce --scale tiny --out DIR"},
          {"nodes", nodes},
          {"invocations", json::array({inv})},
          {"totals", {{"wall_s", 12.5}, {"cpu_s", 20.25}, {"peak_rss_kb", 61440}, {"evaluations", total}}}};
}

// Every node at the smallest scale that still gives each stage a winner; made once.
const fs::path& campaign() {
  static const fs::path dir = [] {
    const fs::path d = test::scratch_dir("report_campaign");
    const std::string q = test::shell_quote(d);
    const std::string lamprey = " --set simulation.duration_s=4 --set analysis.settle_s=1.5 --backend reference";
    const std::vector<std::string> commands{
        "evolve --stage oscillator --runs 2 --seed 1 --population 6 --children 6 --generations 2 --threads 2 "
        "--no-render --out " +
            q + "/oscillator",
        "evolve --stage coupling --from " + q +
            "/oscillator/run_1/best.json --seed 1 --population 4 --children 4 "
            "--generations 1" +
            lamprey + " --threads 2 --no-render --out " + q + "/coupling",
        "evolve --stage oscillator_bio --seed 1 --population 4 --children 4 --generations 1 --threads 2 --no-render "
        "--out " +
            q + "/oscillator_bio",
        "evolve --stage coupling_bio --seed 1 --population 4 --children 4 --generations 1" + lamprey +
            " --threads 2 --no-render --out " + q + "/coupling_bio",
        "evolve --stage feedback --from " + q +
            "/coupling_bio/run_1/best.json --seed 1 --population 3 --children 3 "
            "--generations 1 --backend reference --threads 2 --no-render --out " +
            q + "/feedback",
        "table1 --runs " + q +
            "/walking --evolve --population 3 --generations 1 --seed 1 --threads 2 --ekeberg-runs 1 "
            "--evolved-runs 0 --set simulation.duration_s=2 --set analysis.settle_s=1 --levels 0.3,0.9",
    };
    for (const auto& c : commands) {
      std::string out;
      if (test::run_animat(c, &out) != 0) ADD_FAILURE() << c << '\n' << out;
    }
    test::write_file(d / "campaign.json", campaign_json(d).dump(2));
    return d;
  }();
  return dir;
}

// A copy of the campaign directory to change.
fs::path copy_of_campaign(const std::string& name) {
  const fs::path d = test::scratch_dir(name);
  fs::remove_all(d);
  fs::copy(campaign(), d, fs::copy_options::recursive);
  return d;
}

std::string report(const fs::path& dir, int expected_status = 0) {
  std::string out;
  EXPECT_EQ(test::run_animat("reproduce --report-only --out " + test::shell_quote(dir), &out), expected_status) << out;
  return out;
}

// The claims table's row of a claim in report.md.
std::string row_of(const std::string& md, const std::string& id) {
  const std::string start = "\n| " + id + " |";
  const auto at = md.find(start);
  if (at == std::string::npos) return "";
  return md.substr(at + 1, md.find('\n', at + 1) - at - 1);
}

}  // namespace

TEST(CliReport, EveryClaimHasARowWithAFigureAndAVerdict) {
  const fs::path dir = copy_of_campaign("report_all");
  report(dir);
  const std::string md = test::read_file(dir / "report.md");
  for (const auto& c : scenes::report::claims()) {
    const std::string row = row_of(md, c.id);
    ASSERT_FALSE(row.empty()) << c.id << '\n' << md;
    EXPECT_TRUE(std::regex_search(row, std::regex(R"(\| \*\*(reproduced|partly|not reproduced|not run)\*\* \|$)")))
        << row;
    EXPECT_NE(row.find(c.paper), std::string::npos) << row;
  }
  // Every node ran: no claim is "not run" except where the campaign cannot measure it (only
  // Ekeberg-based walking runs: no comparison of the two swimming controllers).
  for (const auto& c : scenes::report::claims()) {
    if (c.id != "w.ekeberg_faster") {
      EXPECT_EQ(row_of(md, c.id).find("**not run**"), std::string::npos) << row_of(md, c.id);
    }
  }
  EXPECT_NE(md.find("Verdict: **reproduced** when"), std::string::npos) << "the rule is stated";
  // The runs behind the claims: every node's best.json figures and the Table 1 rows.
  for (const char* node : {"### oscillator\n", "### coupling\n", "### feedback\n", "### walking (Table 1)\n"})
    EXPECT_NE(md.find(node), std::string::npos) << node;
  EXPECT_NE(md.find("| run | origin | generation | fitness | max_speed_m_s |"), std::string::npos);
  // Every Markdown file the report names is one of the project's docs/, which its users have.
  const std::regex md_file(R"([A-Za-z0-9_./-]+\.md\b)");
  for (auto it = std::sregex_iterator(md.begin(), md.end(), md_file); it != std::sregex_iterator(); ++it)
    EXPECT_EQ(it->str().rfind("docs/", 0), 0u) << it->str();
  EXPECT_EQ(md.find("shared"), std::string::npos);

  // The figures beside report.md, the same inlined in report.html.
  const std::regex image(R"(!\[[^\]]*\]\(([^)]+\.png)\))");
  std::size_t images = 0;
  for (auto it = std::sregex_iterator(md.begin(), md.end(), image); it != std::sregex_iterator(); ++it, ++images)
    EXPECT_TRUE(fs::is_regular_file(dir / (*it)[1].str())) << (*it)[1];
  for (const char* f : {"fig_fitness_oscillator.png", "fig_fitness_walking.png", "fig_speed_vs_drive.png",
                        "fig_swimmer.png", "fig_walker.png", "fig_gait_run1.png"})
    EXPECT_NE(md.find(std::string("(") + f + ")"), std::string::npos) << f;
  const std::string html = test::read_file(dir / "report.html");
  std::size_t inlined = 0;
  for (std::size_t at = html.find("src=\"data:image/png;base64,"); at != std::string::npos;
       at = html.find("src=\"data:image/png;base64,", at + 1))
    ++inlined;
  EXPECT_EQ(inlined, images);
  EXPECT_EQ(html.find(".png\""), std::string::npos) << "no image is referenced by file";
  for (const auto& c : scenes::report::claims()) EXPECT_NE(html.find("<td>" + c.id + "</td>"), std::string::npos);
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().string().find("_trace.csv"), std::string::npos);
}

TEST(CliReport, HeaderGivesEachNodesGaSizesAndEvaluationsAndTheCost) {
  const fs::path dir = copy_of_campaign("report_header");
  report(dir);
  const std::string md = test::read_file(dir / "report.md");
  const json c = json::parse(test::read_file(dir / "campaign.json"));
  for (const auto& n : c.at("nodes")) {
    std::string seeds;
    for (const auto& s : n.at("runs")) seeds += (seeds.empty() ? "" : ", ") + std::to_string(s.get<int>());
    const std::string e = std::to_string(n.at("evaluations").get<std::uint64_t>());
    // population, children, generations, evaluations of campaign.json, then those the logs count
    const std::string row =
        "| " + n.at("name").get<std::string>() + " | " + n.at("stage").get<std::string>() + " | " + seeds + " | " +
        std::to_string(n.at("runs").size()) + " of " + std::to_string(n.at("runs").size()) + " | " +
        std::to_string(n.at("population").get<int>()) + " | " + std::to_string(n.at("children").get<int>()) + " | " +
        std::to_string(n.at("generations").get<int>()) + " | " + e + " | " + e + " |";
    EXPECT_NE(md.find(row), std::string::npos) << row << '\n' << md;
  }
  EXPECT_NE(md.find("| command | `animat reproduce --scale tiny --out DIR` |"), std::string::npos);
  EXPECT_NE(md.find("| wall time | 12.5 s"), std::string::npos);
  EXPECT_NE(md.find("| CPU time | 20.2 s |"), std::string::npos);
  EXPECT_NE(md.find("| peak memory (resident) | 60.0 MiB |"), std::string::npos);
  EXPECT_NE(md.find("test machine"), std::string::npos);
  // The reconstruction is read from the scenes the runs used.
  EXPECT_NE(md.find("| `muscle.trunk.alpha` | 0.003 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `mechanics.muscles` |"), std::string::npos);
}

TEST(CliReport, AnEditedBestJsonChangesItsRows) {
  const fs::path dir = copy_of_campaign("report_edit");
  report(dir);
  const std::string before = test::read_file(dir / "report.md");

  // Oscillator seed 2 now claims a 30 Hz range up to 40 Hz, and the feedback run no crossing.
  const fs::path osc = dir / "oscillator/run_2/best.json";
  json j = json::parse(test::read_file(osc));
  for (auto& m : j.at("metrics")) {
    if (m.at("name") == "range_hz") m["value"] = 30.0;
    if (m.at("name") == "f_hz@1.0") m["value"] = 40.0;
    if (m.at("name") == "f_hz@0.2") m["value"] = 10.0;
  }
  test::write_file(osc, j.dump());
  const fs::path fb = dir / "feedback/run_1/best.json";
  j = json::parse(test::read_file(fb));
  for (auto& m : j.at("metrics"))
    if (m.at("name") == "crossed") m["value"] = 0.0;
  test::write_file(fb, j.dump());

  report(dir);
  const std::string after = test::read_file(dir / "report.md");
  EXPECT_NE(row_of(before, "a.wider"), row_of(after, "a.wider"));
  EXPECT_NE(row_of(after, "a.wider").find("to 30.00) over 2 runs; met in 1 of 2"), std::string::npos)
      << row_of(after, "a.wider");
  EXPECT_NE(row_of(after, "a.widest").find("40.00 Hz"), std::string::npos) << row_of(after, "a.widest");
  EXPECT_NE(row_of(after, "a.widest").find("**reproduced**"), std::string::npos) << row_of(after, "a.widest");
  EXPECT_NE(row_of(after, "c.cross").find("met in 0 of 1"), std::string::npos) << row_of(after, "c.cross");
  EXPECT_NE(row_of(after, "c.cross").find("**not reproduced**"), std::string::npos) << row_of(after, "c.cross");
  EXPECT_EQ(row_of(before, "b.waves"), row_of(after, "b.waves")) << "the other rows stay";
}

// A best.json written before its stage measured a metric: the row re-evaluates the genome and
// takes the value only when the recorded fitness comes out to the bit.
TEST(CliReport, AMetricMissingFromAnOlderBestJsonIsReEvaluatedFromItsGenome) {
  const fs::path dir = copy_of_campaign("report_reevaluate");
  report(dir);
  const std::string before = row_of(test::read_file(dir / "report.md"), "a.interneurons_active");
  ASSERT_EQ(before.find("re-evaluated"), std::string::npos) << before;
  const auto drop_metric = [](const fs::path& file, bool change_fitness) {
    json j = json::parse(test::read_file(file));
    json kept = json::array();
    for (const auto& m : j.at("metrics"))
      if (m.at("name") != "active_interneurons") kept.push_back(m);
    j["metrics"] = kept;
    if (change_fitness) j["fitness"] = j.at("fitness").get<double>() + 0.125;
    test::write_file(file, j.dump());
  };
  for (const char* run : {"run_1", "run_2"}) drop_metric(dir / "oscillator" / run / "best.json", false);
  report(dir);
  const std::string after = row_of(test::read_file(dir / "report.md"), "a.interneurons_active");
  EXPECT_NE(after.find("2 runs re-evaluated from their genomes"), std::string::npos) << after;
  EXPECT_EQ(after.substr(0, after.find("; 2 runs re-evaluated")), before.substr(0, before.rfind(" | **")))
      << "the same figures as from the metric";

  // A fitness the genome does not give: that run has no value.
  drop_metric(dir / "oscillator/run_2/best.json", true);
  report(dir);
  const std::string changed = row_of(test::read_file(dir / "report.md"), "a.interneurons_active");
  EXPECT_NE(changed.find("1 runs re-evaluated"), std::string::npos) << changed;
  EXPECT_NE(changed.find("(1 without a value)"), std::string::npos) << changed;
}

TEST(CliReport, AMissingNodeGivesNotRunRows) {
  const fs::path dir = copy_of_campaign("report_missing");
  json c = json::parse(test::read_file(dir / "campaign.json"));
  auto& nodes = c.at("nodes");
  nodes.erase(std::remove_if(nodes.begin(), nodes.end(), [](const json& n) { return n.at("name") == "feedback"; }),
              nodes.end());
  test::write_file(dir / "campaign.json", c.dump());
  fs::remove_all(dir / "walking/run_1");     // in campaign.json, not run yet
  fs::remove_all(dir / "oscillator/run_2");  // a node partly run
  report(dir);
  const std::string md = test::read_file(dir / "report.md");
  for (const auto& claim : scenes::report::claims()) {
    const std::string row = row_of(md, claim.id);
    const bool missing = claim.id.rfind("c.", 0) == 0 || claim.id.rfind("w.", 0) == 0;
    EXPECT_EQ(row.find("**not run**") != std::string::npos, missing) << row;
  }
  EXPECT_NE(row_of(md, "c.cross").find("node feedback not in the campaign"), std::string::npos);
  EXPECT_NE(md.find("| feedback | - |"), std::string::npos);
  EXPECT_NE(md.find("walking seed 1: no best.json"), std::string::npos);
  for (const char* id : {"a.regular", "a.wider", "a.interneurons"}) {
    EXPECT_TRUE(std::regex_search(row_of(md, id), std::regex("; met in [01] of 1;"))) << row_of(md, id);
    EXPECT_NE(row_of(md, id).find("node oscillator partly run: 1 of 2 runs finished"), std::string::npos)
        << row_of(md, id);
  }
}

TEST(CliReport, ABadCampaignJsonIsOneErrorNamingTheFileAndField) {
  const fs::path dir = test::scratch_dir("report_bad");
  const json good = json::parse(R"({"format": "animat-reproduce 1", "scale": "tiny", "seed": 1, "backend": "ode",
    "command": "animat reproduce --out DIR", "nodes": [
      {"name": "oscillator", "stage": "oscillator", "runs": [1], "population": 4, "children": 4, "generations": 1,
       "evaluations": 8, "inputs": {"1": "ekeberg"}, "state": "pending"},
      {"name": "coupling", "stage": "coupling", "runs": [1], "population": 4, "children": 4, "generations": 1,
       "evaluations": 8, "inputs": {"1": "oscillator/run_1/best.json"}, "state": "pending"}],
    "invocations": [], "totals": {"wall_s": 0, "cpu_s": 0, "peak_rss_kb": 0, "evaluations": 0}})");
  json c = good;
  c["nodes"][1]["population"] = "six";
  test::write_file(dir / "campaign.json", c.dump());
  std::string out = report(dir, 1);
  EXPECT_EQ(out,
            "report: " + (dir / "campaign.json").string() + ": nodes[1].population: expected a whole number ≥ 0\n");
  EXPECT_FALSE(fs::exists(dir / "report.md"));

  c = good;
  c.erase("totals");
  test::write_file(dir / "campaign.json", c.dump());
  out = report(dir, 1);
  EXPECT_EQ(out, "report: " + (dir / "campaign.json").string() + ": totals: missing\n");

  c = good;
  c["format"] = "animat-reproduce 0";
  test::write_file(dir / "campaign.json", c.dump());
  out = report(dir, 1);
  EXPECT_NE(out.find("campaign.json: format: \"animat-reproduce 0\""), std::string::npos) << out;

  test::write_file(dir / "campaign.json", "{\"format\": ");
  out = report(dir, 1);
  EXPECT_NE(out.find("campaign.json: not JSON"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;

  fs::remove(dir / "campaign.json");
  out = report(dir, 1);
  EXPECT_NE(out.find("campaign.json does not exist"), std::string::npos) << out;

  // Nothing run yet: a report of "not run" rows, not an error.
  test::write_file(dir / "campaign.json", good.dump());
  report(dir, 0);
  const std::string md = test::read_file(dir / "report.md");
  EXPECT_NE(row_of(md, "a.regular").find("no finished run of node oscillator"), std::string::npos) << md;
}
