#pragma once
// The measuring part of the reproduction report (`animat reproduce`, DIR/report.md): the campaign
// directory read back (DIR/campaign.json, every node's run_<seed>/best.json, the walking node's
// Table 1 rows), the few short re-simulations the claims need, and the one table of the paper's
// claims, each with the rule that turns its per-run figures into a verdict. Drawing the figures
// and writing the document are the tools' (tools/src/report/). docs/reproduction.md, "The
// reproduction report", says what each row means.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "animat/scenes/problem.hpp"
#include "animat/scenes/table1.hpp"

namespace animat::scenes::report {

// A campaign directory the report cannot be written from: the message names the file and field.
struct ReportError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr const char* kCampaignFormat = "animat-reproduce 1";  // campaign.json's "format"

// One node of the job graph as campaign.json records it.
struct CampaignNode {
  std::string name;                 // its directory under DIR, e.g. "coupling"
  std::string stage;                // the evolution stage its runs evolve
  std::vector<std::uint64_t> runs;  // seeds: DIR/<name>/run_<seed>/
  std::uint64_t population = 0, children = 0, generations = 0;
  std::uint64_t evaluations = 0;  // the node's evaluations when all its runs are done
  // Per seed (decimal text): the input controller's best.json, relative to DIR, or "ekeberg".
  std::vector<std::pair<std::string, std::string>> inputs;
  std::string state;                                   // e.g. "done", "partial", "pending"
  std::vector<std::string> overrides;                  // optional: the --set overrides its runs evolved with
  const std::string* input(std::uint64_t seed) const;  // null when the node has none for that seed
};

// One `animat reproduce` process that worked on the campaign.
struct Invocation {
  double wall_s = 0.0, cpu_s = 0.0;
  std::uint64_t peak_rss_kb = 0, threads = 0, ranks = 0, evaluations = 0;
  std::string machine;
};

struct Campaign {
  std::string format, scale, backend, command;
  std::uint64_t seed = 0;
  std::vector<CampaignNode> nodes;
  std::vector<Invocation> invocations;
  double wall_s = 0.0, cpu_s = 0.0;  // totals over the invocations
  std::uint64_t peak_rss_kb = 0, evaluations = 0;
  const CampaignNode* node(std::string_view name) const;  // null when absent
};

// Reads and checks DIR/campaign.json. Throws ReportError "<file>: <field>: <problem>".
Campaign read_campaign(const std::filesystem::path& file);

// The nodes the report knows, in the graph's order (their directory names).
const std::vector<std::string>& node_names();

// One run of a node, read back.
struct RunResult {
  std::uint64_t seed = 0;
  std::filesystem::path dir;       // DIR/<node>/run_<seed>
  std::optional<GenomeFile> best;  // run_<seed>/best.json
  std::string missing;             // why best is absent ("no best.json", or the reader's message)
};

struct NodeResults {
  std::string name;
  const CampaignNode* node = nullptr;  // null: not in campaign.json
  std::vector<RunResult> runs;         // one per seed of the node, in campaign.json's order
  std::size_t finished() const;        // runs with a best.json
  const RunResult* fittest() const;    // the finished run of the highest fitness, or null
};

struct CampaignResults {
  std::filesystem::path dir;
  Campaign campaign;
  std::vector<NodeResults> nodes;  // one per node_names() entry
  std::vector<Table1Row> walking;  // read_table1_runs(DIR/walking), empty when it has no runs
  std::string walking_missing;     // why walking is empty
  const NodeResults& node(std::string_view name) const;
};

// campaign.json and every run's best.json and the walking batch (re-measured, as `animat table1
// --runs DIR/walking`). Throws ReportError for a bad campaign.json; a missing or unreadable
// best.json leaves that run unfinished with the reason.
CampaignResults read_campaign_results(const std::filesystem::path& dir);

// A speed-against-drive curve: speeds at drive.global levels (extra drive of the scene).
struct SpeedCurve {
  std::string label;
  std::vector<double> drive;
  std::vector<std::optional<double>> speed_m_s;  // none: no speed (diverged, did not settle)
};

// What the claims need beyond best.json: Ekeberg's controller through each stage's own
// evaluation, and short re-simulations of the evolved controllers.
struct Measurements {
  using Metrics = std::vector<std::pair<std::string, double>>;
  std::optional<Metrics> ekeberg_segment;  // oscillator stage metrics of Ekeberg's segment
  std::optional<Metrics> ekeberg_chain;    // coupling stage metrics of Ekeberg's chain
  std::optional<Metrics> no_feedback;      // feedback stage metrics of its input controller, edge cells at 0
  std::vector<SpeedCurve> speed_vs_drive;  // Ekeberg's chain first, then every coupling and coupling_bio winner
  // Per coupling run (by position in its node): heading change at drive.asymmetry +a and −a minus
  // the symmetric run's, rad.
  std::vector<std::optional<std::pair<double, double>>> turning;
  // Per walking row: the salamander swimming with its limbs held (walking CPG silent) and the
  // lamprey on the same swimming controller, m/s.
  struct HeldSwim {
    std::optional<double> salamander_m_s, lamprey_m_s;
  };
  std::vector<HeldSwim> held_swims;
  std::vector<std::string> problems;  // re-simulations that failed, with their reason
};

inline constexpr double kTurningAsymmetry = 0.05;  // drive.asymmetry of the turning runs (docs/reproduction.md §5)
// drive.global levels of the speed-against-drive curves, at the scene's extra drive
const std::vector<double>& speed_drive_levels();

// Runs the re-simulations on `threads` threads (ga::parallel_for); deterministic.
Measurements measure_campaign(const CampaignResults& results, std::size_t threads);

// --- The claims ------------------------------------------------------------------------------

enum class Need {
  all,   // the paper says every run: reproduced only if all runs meet it
  most,  // reproduced if at least 80 % of the runs meet it
  half,  // reproduced if at least half the runs meet it (the paper's "5 of 10")
  one,   // reproduced if at least one run meets it (the paper's single run or best solution)
};
enum class Verdict { reproduced, partly, not_reproduced, not_run };
std::string verdict_text(Verdict v);
std::string need_text(Need n);  // "all", "most", "half", "one"
// The rule, for the report: reproduced if the criterion holds in the share of runs the claim
// needs (Need), partly if in at least one run, else not reproduced; not run without runs.
std::string verdict_rule_text();
Verdict verdict_of(Need need, std::size_t met, std::size_t runs);

// A claim's figures over the runs it is measured on.
struct ClaimValues {
  std::vector<double> values;  // the measured figure per run (NaN: run without it)
  std::vector<bool> met;       // the criterion per run (same length)
  std::string unit;            // of values, "" when dimensionless
  int decimals = 2;            // of values in the report
  std::string note;            // extra figure or caveat
  std::string not_run;         // non-empty: nothing to measure, and why
};

struct Claim {
  std::string id;        // e.g. "b.waves"
  std::string section;   // of the paper, e.g. "§3.2"
  std::string paper;     // the paper's statement or number
  std::string measured;  // how it is measured here, and the criterion per run
  Need need = Need::all;
  std::function<ClaimValues(const CampaignResults&, const Measurements&)> measure;
};

// The one table of claims, in the paper's order.
const std::vector<Claim>& claims();

struct ClaimRow {
  const Claim* claim = nullptr;
  ClaimValues values;
  std::size_t met = 0, runs = 0;
  Verdict verdict = Verdict::not_run;
  std::string figure;  // "median 0.41 (0.38–0.45) m/s over 10 runs; 7 of 10 meet it"
};
std::vector<ClaimRow> evaluate_claims(const CampaignResults& results, const Measurements& m);

// A metric of best.json by name, or none (also for a NaN: a quantity the run could not measure).
std::optional<double> metric(const std::vector<std::pair<std::string, double>>& metrics, std::string_view name);

}  // namespace animat::scenes::report
