// The report's document: the header (reconstruction, seeds, GA sizes, cost), the claims table
// with its verdict rule, the figures and anything that could not be measured.
#include "report.hpp"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "animat/ga/number_text.hpp"
#include "animat/scenes/io/read_file.hpp"
#include "animat/scenes/io/shipped_scenes.hpp"
#include "animat/scenes/output.hpp"
#include "animat/scenes/report.hpp"
#include "animat/scenes/schema.hpp"
#include "animat/scenes/table1.hpp"
#include "animat/scenes/text.hpp"
#include "animat/scenes/walking_problem.hpp"
#include "document.hpp"
#include "figures.hpp"

namespace animat::report {
namespace fs = std::filesystem;
using namespace scenes::report;

namespace {

// The evaluations a run's log.jsonl counts (its last line's total_evaluations), or none.
std::optional<std::uint64_t> logged_evaluations(const fs::path& log) {
  std::string text;
  try {
    text = scenes::io::read_file(log, std::uintmax_t{1} << 30, "evolution log");
  } catch (const std::exception&) {
    return std::nullopt;
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  const auto nl = text.rfind('\n');
  const auto j = nlohmann::json::parse(text.substr(nl == std::string::npos ? 0 : nl + 1), nullptr, false);
  if (!j.is_object() || !j.contains("total_evaluations") || !j["total_evaluations"].is_number_unsigned())
    return std::nullopt;
  return j["total_evaluations"].get<std::uint64_t>();
}

std::string overrides_text(const std::vector<std::string>& overrides) {
  std::string s;
  for (const auto& o : overrides) s += (s.empty() ? "`" : ", `") + o + "`";
  return s.empty() ? "none" : s;
}

std::string seeds_text(const std::vector<std::uint64_t>& seeds) {
  std::string s;
  for (auto x : seeds) s += (s.empty() ? "" : ", ") + std::to_string(x);
  return s.empty() ? "none" : s;
}

// The scene keys that say which reconstruction ran, from the scenes the campaign's controllers
// ran on (the shipped ones when a node has no finished run).
void reconstruction(Document& doc, const CampaignResults& r) {
  scenes::Scene swim, walk;
  std::string swim_from = "scenes/lamprey_swim.toml", walk_from = "scenes/salamander_walk.toml";
  if (const RunResult* b = r.node("coupling").fittest()) {
    swim = scenes::scene_for_genome(*b->best);
    swim_from = "the scene of coupling seed " + std::to_string(b->seed);
  } else {
    swim = scenes::load_scene(scenes::shipped_scene_file("lamprey_swim.toml"));
  }
  if (!r.walking.empty()) {
    walk = scenes::WalkingProblem(r.walking.front().spec).base_scene();
    walk_from = "the scene of Table 1 run 1";
  } else {
    walk = scenes::load_scene(scenes::shipped_scene_file("salamander_walk.toml"));
  }
  const auto swim_keys = scenes::scene_keys(swim), walk_keys = scenes::scene_keys(walk);
  auto shown = [](const std::string& k) {
    return k.rfind("muscle.", 0) == 0 || k == "mechanics.muscles" || k == "mechanics.backend" ||
           k == "simulation.dt_s" || k.rfind("feet.", 0) == 0 || k == "medium.ground.mu" || k == "drive.limb_flexor";
  };
  std::vector<std::vector<std::string>> rows;
  for (const auto& k : swim_keys) {
    if (!shown(k.key)) continue;
    std::string walk_value = "-";
    for (const auto& w : walk_keys)
      if (w.key == k.key) walk_value = w.value;
    rows.push_back({"`" + k.key + "`", k.value, walk_value, k.unit, k.tag, k.meaning});
  }
  doc.heading(2, "Reconstruction");
  doc.paragraph(
      "The model's mechanics as the campaign ran them (docs/model-mechanics.md gives each default and its "
      "source): swimming from " +
      swim_from + ", walking from " + walk_from + ".");
  doc.table({"scene key", "swimming", "walking", "unit", "source", "meaning"}, std::move(rows));
}

void header(Document& doc, const CampaignResults& r) {
  const Campaign& c = r.campaign;
  doc.paragraph(
      "Ijspeert, Hallam & Willshaw (1998): every claim of sections 2-4, "
      "Table 1 and the Discussion against the runs of one campaign of `animat reproduce`.");
  doc.table({"", ""},
            {{"command", "`" + c.command + "`"},
             {"scale", c.scale},
             {"first seed", std::to_string(c.seed)},
             {"backend (coupling and feedback stages)", c.backend},
             {"wall time",
              scenes::text::fixed(c.wall_s, 1) + " s over " + std::to_string(c.invocations.size()) + " invocation(s)"},
             {"CPU time", scenes::text::fixed(c.cpu_s, 1) + " s"},
             {"peak memory (resident)", scenes::text::fixed(static_cast<double>(c.peak_rss_kb) / 1024.0, 1) + " MiB"},
             {"evaluations", std::to_string(c.evaluations)}});
  reconstruction(doc, r);

  doc.heading(2, "Nodes");
  doc.paragraph(
      "One row per node of the job graph: its GA sizes and evaluation count as campaign.json records them, "
      "and the evaluations its runs' logs count (log.jsonl, total_evaluations of the last generation).");
  std::vector<std::vector<std::string>> rows;
  for (const NodeResults& n : r.nodes) {
    if (!n.node) {
      rows.push_back({n.name, "-", "-", "-", "-", "-", "-", "-", "-", "not in campaign.json", "-"});
      continue;
    }
    std::uint64_t logged = 0;
    for (const auto& run : n.runs) logged += logged_evaluations(run.dir / "log.jsonl").value_or(0);
    // Each input once, with the seeds that start from it.
    std::vector<std::pair<std::string, std::string>> by_input;
    for (const auto& [seed, in] : n.node->inputs) {
      auto it = std::find_if(by_input.begin(), by_input.end(), [&](const auto& p) { return p.first == in; });
      if (it == by_input.end())
        by_input.emplace_back(in, "seed " + seed);
      else
        it->second += ", " + seed;
    }
    std::string inputs;
    for (const auto& [in, seeds] : by_input) inputs += (inputs.empty() ? "" : "; ") + in + " (" + seeds + ")";
    rows.push_back({n.name, n.node->stage, seeds_text(n.node->runs),
                    std::to_string(n.finished()) + " of " + std::to_string(n.runs.size()),
                    std::to_string(n.node->population), std::to_string(n.node->children),
                    std::to_string(n.node->generations), std::to_string(n.node->evaluations), std::to_string(logged),
                    n.node->state + (inputs.empty() ? "" : "; input " + inputs), overrides_text(n.node->overrides)});
  }
  doc.table({"node", "stage", "seeds", "finished", "population", "children", "generations", "evaluations",
             "evaluations (logs)", "state, input", "overrides"},
            std::move(rows));

  std::vector<std::vector<std::string>> inv;
  for (std::size_t i = 0; i < c.invocations.size(); ++i) {
    const Invocation& v = c.invocations[i];
    inv.push_back({std::to_string(i + 1), scenes::text::fixed(v.wall_s, 1), scenes::text::fixed(v.cpu_s, 1),
                   scenes::text::fixed(static_cast<double>(v.peak_rss_kb) / 1024.0, 1), std::to_string(v.threads),
                   std::to_string(v.ranks), std::to_string(v.evaluations), v.machine});
  }
  if (!inv.empty()) {
    doc.heading(2, "Cost");
    doc.table({"invocation", "wall (s)", "CPU (s)", "peak RSS (MiB)", "threads", "ranks", "evaluations", "machine"},
              std::move(inv));
  }
}

void claims_section(Document& doc, const std::vector<ClaimRow>& rows) {
  std::size_t count[4] = {0, 0, 0, 0};
  for (const auto& r : rows) ++count[static_cast<int>(r.verdict)];
  doc.heading(2, "Claims");
  doc.paragraph(verdict_rule_text());
  doc.paragraph("Of " + std::to_string(rows.size()) + " claims: " + std::to_string(count[0]) + " reproduced, " +
                std::to_string(count[1]) + " partly, " + std::to_string(count[2]) + " not reproduced, " +
                std::to_string(count[3]) + " not run. Figures with `#` are digits the paper's text lost.");
  std::vector<std::vector<std::string>> t;
  for (const auto& r : rows)
    t.push_back({r.claim->id, r.claim->section, r.claim->paper, r.claim->measured, need_text(r.claim->need), r.figure,
                 "**" + verdict_text(r.verdict) + "**"});
  doc.table({"claim", "paper", "the paper says", "how measured (criterion per run)", "need", "measured", "verdict"},
            std::move(t));
}

std::string short_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

// Every finished run of every node: its best.json's fitness and metrics (the walking node: the
// Table 1 rows, table1_csv's columns, re-measured).
void runs_section(Document& doc, const CampaignResults& r) {
  doc.heading(2, "Runs");
  doc.paragraph(
      "The best genome of every finished run: its fitness and the metrics of its best.json (docs/evolution.md "
      "names them), from which the claims above are measured.");
  for (const NodeResults& n : r.nodes) {
    if (n.name == "walking") continue;
    const RunResult* first = nullptr;
    for (const auto& run : n.runs)
      if (run.best && !first) first = &run;
    if (!first) continue;
    std::vector<std::string> head{"seed", "input", "generation", "fitness"};
    for (const auto& [name, value] : first->best->metrics) head.push_back(name);
    std::vector<std::vector<std::string>> rows;
    for (const auto& run : n.runs) {
      if (!run.best) continue;
      const std::string* in = n.node ? n.node->input(run.seed) : nullptr;
      std::vector<std::string> row{std::to_string(run.seed), in ? *in : "-", std::to_string(run.best->generation),
                                   short_number(run.best->fitness)};
      for (std::size_t k = 4; k < head.size(); ++k) {
        const auto v = metric(run.best->metrics, head[k]);
        row.push_back(v ? short_number(*v) : "-");
      }
      rows.push_back(std::move(row));
    }
    doc.heading(3, n.name);
    doc.table(std::move(head), std::move(rows));
  }
  if (!r.walking.empty()) {
    doc.heading(3, "walking (Table 1)");
    std::vector<std::string> head;
    std::vector<std::vector<std::string>> rows;
    const std::string csv = scenes::table1_csv(r.walking);
    for (const auto& line : scenes::text::split(csv, '\n')) {
      if (line.empty()) continue;
      auto fields = scenes::text::split(line, ',');
      std::vector<std::string> cells;
      for (const auto& f : fields) cells.emplace_back(f);
      if (head.empty())
        head = std::move(cells);
      else
        rows.push_back(std::move(cells));
    }
    doc.table(std::move(head), std::move(rows));
  }
}

}  // namespace

int write_report(const fs::path& dir, std::ostream& log) {
  try {
    const CampaignResults results = read_campaign_results(dir);
    const std::size_t threads = std::max(1u, std::thread::hardware_concurrency());
    const Measurements m = measure_campaign(results, threads);
    const std::vector<ClaimRow> rows = evaluate_claims(results, m);
    std::vector<std::string> problems = m.problems;
    const std::vector<Figure> figures = draw_figures(results, m, threads, problems);

    Document doc;
    doc.title = "Reproduction report";
    header(doc, results);
    claims_section(doc, rows);
    runs_section(doc, results);
    doc.heading(2, "Figures");
    for (const Figure& f : figures) doc.image(f.file, f.caption);
    std::vector<std::string> missing;
    for (const NodeResults& n : results.nodes)
      for (const auto& r : n.runs)
        if (!r.best) missing.push_back(n.name + " seed " + std::to_string(r.seed) + ": " + r.missing);
    if (!results.walking_missing.empty()) missing.push_back("walking (Table 1): " + results.walking_missing);
    if (!missing.empty() || !problems.empty()) {
      doc.heading(2, "Not measured");
      std::string text;
      for (const auto& s : missing) text += (text.empty() ? "" : "\n") + std::string("- ") + s;
      for (const auto& s : problems) text += (text.empty() ? "" : "\n") + std::string("- ") + s;
      doc.paragraph(text);
    }
    scenes::PendingFile md(dir / "report.md", markdown(doc)), page(dir / "report.html", html(doc, dir));
    scenes::commit_together({&md, &page});
    log << "report: wrote " << (dir / "report.md").string() << " and " << (dir / "report.html").string() << " ("
        << rows.size() << " claims, " << figures.size() << " figures)\n";
    return 0;
  } catch (const std::exception& e) {
    log << "report: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace animat::report
