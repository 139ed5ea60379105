// animat reproduce: the paper's whole experiment as one resumable job graph. The graph, its
// inputs, staleness and campaign.json are scenes/reproduce.hpp; this file parses the command line,
// hands the campaign an evaluator (threads, or under mpirun every rank) and ends with the report.
#include <fstream>
#include <iostream>
#include <sstream>

#include "animat/scenes/output.hpp"
#include "animat/scenes/problem.hpp"
#include "animat/scenes/reproduce.hpp"
#include "command.hpp"
#include "report/report.hpp"
#include "evolve_run.hpp"

namespace animat::tools {
namespace {
namespace fs = std::filesystem;
namespace rp = scenes::reproduce;

// The report of a campaign directory (DIR/report.md, report.html and their figures), written at
// the end of every complete invocation and by --report-only. The one call site of the report
// writer: it becomes `return animat::report::write_report(dir, log);` (tools/src/report/report.hpp)
// when that writer is part of the build.
int write_campaign_report(const fs::path& dir, std::ostream& log) { return report::write_report(dir, log); }

struct Options {
  std::string out;
  std::optional<std::string> scale;
  std::optional<std::uint64_t> seed;
  std::optional<std::string> backend;
  std::vector<std::string> runs, population, children, generations, sets;
  std::size_t threads = 1;
  std::size_t lanes = 1;
  double max_steps = scenes::kDefaultMaxSteps;
  bool resume = false, redo_stale = false, report_only = false, render = true;
};

// The command line as given, from /proc/self/cmdline, each argument quoted when the shell would
// split or expand it.
std::string command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()), line;
  std::size_t start = 0;
  while (start < all.size()) {
    std::size_t end = all.find('\0', start);
    if (end == std::string::npos) end = all.size();
    std::string a = all.substr(start, end - start);
    // The program by its name, not the path of the machine it ran on, so a report can be shared.
    if (start == 0) a = fs::path(a).filename().string();
    const bool plain = !a.empty() && a.find_first_not_of(
                                         "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                         "-_./=:,+@%") == std::string::npos;
    if (!plain) {
      std::string q = "'";
      for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
      a = q + "'";
    }
    line += (line.empty() ? "" : " ") + a;
    start = end + 1;
  }
  return line;
}

std::string node_list() {
  std::string t;
  for (const auto& n : rp::node_names()) t += (t.empty() ? "" : ", ") + n;
  return t;
}

// NODE=N of --runs, --population, --children, --generations.
std::pair<std::string, std::size_t> node_value(const std::string& flag, const std::string& text) {
  const auto eq = text.find('=');
  const std::string node = text.substr(0, eq);
  if (eq == std::string::npos ||
      std::find(rp::node_names().begin(), rp::node_names().end(), node) == rp::node_names().end())
    throw UserError(flag + " " + text + ": expected NODE=N with NODE one of " + node_list());
  std::string digits = text.substr(eq + 1);
  if (!decimal_integer<std::size_t>()(digits).empty() || digits.empty() || digits.size() > 7)
    throw UserError(flag + " " + text + ": N must be a decimal integer, 1-10^6");
  const std::size_t v = std::stoul(digits);
  if (v < 1 || v > 1000000) throw UserError(flag + " " + text + ": N must be a decimal integer, 1-10^6");
  return {node, v};
}

rp::Settings settings_of(const Options& o) {
  std::optional<rp::Settings> recorded;
  if (o.resume) recorded = rp::recorded_settings(o.out);
  rp::Settings s = o.scale ? rp::preset(*o.scale) : recorded ? *recorded : rp::preset("paper");
  if (o.seed) s.seed = *o.seed;
  if (o.backend) s.backend = *o.backend == "reference" ? engine::Backend::Reference : engine::Backend::Ode;
  // In this order: --population sets the children too, which a --children given then replaces.
  const std::pair<std::string, const std::vector<std::string>*> flags[] = {{"--runs", &o.runs},
                                                                           {"--population", &o.population},
                                                                           {"--children", &o.children},
                                                                           {"--generations", &o.generations}};
  for (const auto& [flag, values] : flags)
    for (const auto& text : *values) {
      const auto [node, v] = node_value(flag, text);
      rp::NodeSettings& n = s.nodes[node];
      if (flag == "--runs") n.runs = v;
      if (flag == "--population") n.population = n.children = v;
      if (flag == "--children") n.children = v;
      if (flag == "--generations") n.generations = v;
      s.custom = true;
    }
  // The --set overrides are the campaign's whole set: given on a resume, they replace the recorded
  // ones (back to the preset's own first); not given, a resume keeps the recorded ones.
  if (!o.sets.empty() && !o.scale && recorded) {
    const rp::Settings base = rp::preset(recorded->preset);
    for (auto& [name, n] : s.nodes) n.overrides = base.nodes.at(name).overrides;
  }
  for (const auto& text : o.sets) rp::add_scene_override(s, text);
  return s;
}

int run(const Options& o) {
  if (o.report_only) {
    std::error_code ec;  // another kind of file is named by the campaign reader
    if (!fs::exists(fs::symlink_status(fs::path(o.out) / "campaign.json", ec)))
      throw UserError("--report-only: " + (fs::path(o.out) / "campaign.json").string() +
                      " does not exist: run the campaign first (animat reproduce --out DIR)");
    const scenes::DirectoryLock lock(o.out);
    return write_campaign_report(o.out, std::cerr);
  }
  rp::CampaignOptions c;
  c.dir = o.out;
  c.resume = o.resume;
  c.redo_stale = o.redo_stale;
  c.max_steps = o.max_steps;
  c.invocation.command = command_line();
  c.invocation.threads = o.threads;
  try {
    c.settings = settings_of(o);
    rp::check_settings(c.settings);
  } catch (const rp::CampaignError& e) {
    throw UserError(e.what());
  }
  bool worker = false;
  const int status = evolve::run_on_evaluator(
      "reproduce", o.threads, o.lanes, o.render,
      [&c](ga::Evaluator& evaluator, const scenes::jobs::JobHooks& hooks, std::size_t ranks) {
        c.invocation.ranks = ranks;
        return rp::run_campaign(c, evaluator, hooks);
      },
      &worker);
  if (status != 0 || worker) return status;
  std::cerr << "reproduce: campaign complete: " << (fs::path(o.out) / "campaign.json").string() << "\n";
  const scenes::DirectoryLock lock(o.out);
  return write_campaign_report(o.out, std::cerr);
}

const RegisterCommand reg{
    {"reproduce", "the paper's whole experiment as one resumable job graph (all stages, Table 1), then its report",
     [](CLI::App& sub) -> std::function<int()> {
       auto o = std::make_shared<Options>();
       const std::string nodes = node_list();
       sub.add_option("--out", o->out, "campaign directory: campaign.json and one job directory per node")
           ->required()
           ->check(non_empty_path());
       auto* scale = sub.add_option_function<std::string>(
                            "--scale", [o](const std::string& v) { o->scale = v; },
                            "paper (the default: the paper's runs and GA sizes) or quick (the whole graph in under a "
                            "minute on 2 cores); on --resume the campaign's own when omitted")
                         ->check(CLI::IsMember({"paper", "quick"}));
       auto* seed = sub.add_option_function<std::uint64_t>(
                           "--seed", [o](const std::uint64_t& v) { o->seed = v; },
                           "seed S: run k of every node has seed S + k - 1 (default 1)")
                        ->transform(decimal_integer<std::uint64_t>());
       auto* backend = sub.add_option_function<std::string>(
                              "--backend", [o](const std::string& v) { o->backend = v; },
                              "mechanics of the swimming stages (coupling, coupling_bio, feedback): ode or reference; "
                              "default: the stages' own (" +
                                  scenes::stage_backends_text() + "); walking is always ode")
                           ->check(CLI::IsMember({"ode", "reference"}));
       auto* runs = sub.add_option("--runs", o->runs,
                                   "NODE=N: N runs of that node (repeatable; nodes: " + nodes +
                                       "; walking's first half rests on Ekeberg's controller, the rest on the "
                                       "stage (b) winner)")
                        ->type_name("NODE=N");
       auto* pop = sub.add_option("--population", o->population,
                                  "NODE=N: that node's population (and children, unless --children gives them)")
                       ->type_name("NODE=N");
       auto* ch = sub.add_option("--children", o->children, "NODE=N: that node's children per generation")
                      ->type_name("NODE=N");
       auto* gen =
           sub.add_option("--generations", o->generations, "NODE=N: that node's generations")->type_name("NODE=N");
       auto* sets = sub.add_option("--set", o->sets,
                                   "[NODE:]KEY=VALUE: a scene override (repeatable, as for simulate) of NODE, or "
                                   "without NODE of every node with a body (coupling, coupling_bio, feedback, "
                                   "walking): a second reconstruction, e.g. --set muscle.trunk.alpha=0.0099 --set "
                                   "muscle.trunk.gamma=50; after the preset's own, and recorded in campaign.json")
                        ->type_name("[NODE:]KEY=VALUE");
       sub.add_option("--threads", o->threads,
                      "threads evaluating (under mpirun: on every rank), 1-1024, default 1; the results do not "
                      "depend on it")
           ->transform(decimal_integer<std::size_t>())
           ->check(CLI::Range(1, 1024));
       add_lanes_option(sub, o->lanes);
       auto* steps = sub.add_option("--max-steps", o->max_steps,
                                    "bound on the steps of one evaluation's runs (duration / dt), as for evolve")
                         ->check(CLI::Range(1.0, scenes::kMaxRepresentableSteps));
       auto* resume = sub.add_flag("--resume", o->resume,
                                   "continue the campaign in --out (a missing or empty directory starts one)");
       auto* redo = sub.add_flag("--redo-stale", o->redo_stale,
                                 "redo the runs made from other inputs or settings than the campaign makes now "
                                 "(their run directories are removed first)");
       auto* render =
           sub.add_flag("!--no-render", o->render, "skip each run's fitness.png and best_strip.png at its end");
       sub.add_flag("--report-only", o->report_only, "rewrite the report from --out's campaign; run nothing")
           ->excludes(scale)
           ->excludes(seed)
           ->excludes(backend)
           ->excludes(runs)
           ->excludes(pop)
           ->excludes(ch)
           ->excludes(gen)
           ->excludes(sets)
           ->excludes(steps)
           ->excludes(resume)
           ->excludes(redo)
           ->excludes(render);
       sub.footer(
           "The nodes, in the order they run, each a job directory DIR/<node>/ of `animat evolve` (run_<seed>/ with "
           "log.jsonl, best.json, checkpoint; run k has seed S + k - 1): oscillator; coupling, run k on oscillator "
           "run k's best.json; coupling_bio, on Ekeberg's segment; feedback, on the stage (b) winner (the coupling "
           "run of the highest fitness that swims and that the stage can be built on, else the coupling_bio one "
           "chosen so; campaign.json names the runs passed over and why); walking (laid out for "
           "`animat table1 --runs DIR/walking`), its first half on Ekeberg's controller and the rest on that winner; "
           "oscillator_bio. A finished run is not redone; a run whose inputs or settings changed is stale: the "
           "command names it and exits 1 without touching anything unless --redo-stale is given. DIR/campaign.json "
           "holds the settings, each node's runs, inputs, state and evaluations, and every invocation's wall time, "
           "CPU time and peak memory. SIGINT, SIGTERM and SIGHUP stop as for evolve (every run keeps its last "
           "committed generation; exit 130, 143, 129); the same command with --resume continues. Under mpirun "
           "every rank evaluates (docs/cluster.md). docs/evolution.md, section 5.");
       return [o] { return run(*o); };
     }}};

}  // namespace
}  // namespace animat::tools
