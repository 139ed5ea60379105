// The campaign of `animat reproduce` (reproduce.hpp): the graph's nodes planned from the settings
// and the earlier nodes' best.json files, checked for stale runs before anything is touched,
// then run in turn as jobs of the batch runner, with DIR/campaign.json rewritten as they end.
#include "animat/scenes/reproduce.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "animat/scenes/evolution_stage.hpp"
#include "animat/scenes/interrupt.hpp"
#include "animat/scenes/io/read_file.hpp"
#include "animat/scenes/output.hpp"
#include "animat/scenes/problem.hpp"
#include "animat/scenes/table1.hpp"

namespace animat::scenes::reproduce {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

constexpr const char* kFormat = "animat-reproduce 1";
constexpr const char* kCampaignFile = "campaign.json";
// campaign.json holds the settings, a line per run and one record per invocation: kilobytes.
constexpr std::uintmax_t kMaxCampaignBytes = std::uintmax_t{16} << 20;
constexpr std::uintmax_t kMaxCheckpointBytes = std::uintmax_t{1} << 30;  // the runner's bound

// Where a node's runs get their input controller.
enum class Input {
  None,     // the stage's own (Ekeberg's connectivity, or a segment evolved from nothing)
  PerRun,   // run k on run k of `from`
  Winner,   // every run on the run of `from` with the highest fitness
  Walking,  // Table 1: the first half on Ekeberg's controller, the rest on the winner of `from`
};

struct NodeDef {
  const char* name;  // also its stage and its directory
  Input input;
  const char* from;
  // Winner and Walking: where the winner comes from when no run of `from` swims (all best
  // fitness 0, as at the quick scale): the other stage (b) variant, on the same fitness.
  const char* fallback;
};

// In the order they run: every input is an earlier node.
constexpr NodeDef kNodes[] = {
    {"oscillator", Input::None, "", ""},
    {"coupling", Input::PerRun, "oscillator", ""},
    {"coupling_bio", Input::None, "", ""},
    {"feedback", Input::Winner, "coupling", "coupling_bio"},
    {"walking", Input::Walking, "coupling", "coupling_bio"},
    {"oscillator_bio", Input::None, "", ""},
};

std::size_t ekeberg_walking_runs(std::size_t runs) { return runs - runs / 2; }

std::string run_dir_name(std::uint64_t seed) { return "run_" + std::to_string(seed); }

// A run directory's committed state, from its checkpoint.
struct RunOnDisk {
  bool exists = false;
  bool finished = false;
  std::string spec;  // resolved StageSpec bytes
  ga::GaParameters params;
  std::size_t generation = 0;
  std::uint64_t evaluations = 0;
  double best_fitness = 0.0;
};

RunOnDisk read_run(const fs::path& run_dir) {
  RunOnDisk r;
  const fs::path ck = run_dir / "checkpoint";
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(ck, ec))) return r;
  std::string text;
  try {
    text = io::read_file(ck, kMaxCheckpointBytes, "checkpoint");
  } catch (const io::ReadError& e) {
    throw CampaignError(e.what());
  }
  const jobs::RunCheckpoint c = jobs::parse_checkpoint(text, ck);
  ga::GeneticAlgorithm g = [&] {
    try {
      return ga::GeneticAlgorithm::from_checkpoint(c.ga);
    } catch (const std::exception& e) {
      throw CampaignError(ck.string() + ": " + e.what());
    }
  }();
  r.exists = true;
  r.finished = g.finished();
  r.spec = c.spec;
  r.params = g.parameters();
  r.generation = g.generation();
  r.evaluations = g.evaluations();
  r.best_fitness = g.initialised() ? g.best().result.fitness : 0.0;
  return r;
}

// One run as the graph makes it now.
struct PlannedRun {
  std::uint64_t seed = 0;
  std::string input = "ekeberg";  // campaign.json's label: "ekeberg" or the best.json path relative to DIR
  RunOnDisk disk;
  std::string stale;  // why the run on disk is not the one the graph makes now; "" when it is (or absent)
};

struct PlannedNode {
  const NodeDef* def = nullptr;
  NodeSettings settings;
  std::vector<PlannedRun> runs;
  std::string waiting;           // the input not ready yet; "" when every input is
  std::optional<jobs::Job> job;  // when the inputs are ready
  std::string winner;            // Winner and Walking inputs: the chosen best.json, relative to DIR
  double winner_fitness = 0.0;
  std::string unusable;  // why the node cannot run on its inputs; "" when it can
  // Better-ranked inputs the node cannot rest on, and why.
  std::vector<std::pair<std::string, std::string>> passed_over;
};

std::optional<engine::Backend> backend_for(const std::string& stage, const Settings& s) {
  const EvolutionStage& st = stage_named(stage);
  if (st.scene_kind() != StageSceneKind::Swimming) return std::nullopt;
  return s.backend;
}

class Planner {
 public:
  Planner(const CampaignOptions& o) : o_(o) {}

  PlannedNode plan(const NodeDef& def) const {
    PlannedNode n;
    n.def = &def;
    n.settings = o_.settings.nodes.at(def.name);
    const fs::path dir = o_.dir / def.name;
    const std::vector<std::uint64_t> seeds = jobs::run_seeds(o_.settings.seed, n.settings.runs);
    for (std::uint64_t seed : seeds) {
      PlannedRun r;
      r.seed = seed;
      r.disk = read_run(dir / run_dir_name(seed));
      n.runs.push_back(std::move(r));
    }
    // The inputs.
    if (def.input == Input::PerRun) {
      for (PlannedRun& r : n.runs) {
        r.input = std::string(def.from) + "/" + run_dir_name(r.seed) + "/best.json";
        if (n.waiting.empty() && !read_run(o_.dir / def.from / run_dir_name(r.seed)).finished) n.waiting = r.input;
      }
    } else if (def.input == Input::Winner || def.input == Input::Walking) {
      choose_winner(n);
      const std::string winner = n.waiting.empty() ? n.winner : "pending";
      for (std::size_t k = 0; k < n.runs.size(); ++k)
        if (def.input == Input::Winner || k >= ekeberg_walking_runs(n.runs.size())) n.runs[k].input = winner;
    }
    if (!n.waiting.empty() || !n.unusable.empty()) return n;
    n.job = make_job(n);
    // Staleness: the runner's own test of a resumed run (its resolved spec and GA sizes).
    for (std::size_t k = 0; k < n.runs.size(); ++k) {
      PlannedRun& r = n.runs[k];
      if (!r.disk.exists) continue;
      const jobs::RunPlan::Fresh& f = *n.job->runs[k].fresh;
      if (resolve_stage_spec(f.spec).to_bytes() != r.disk.spec)
        r.stale = r.input == "ekeberg"
                      ? "its stage spec differs from the one the settings make now"
                      : "its stage spec differs from the one its input " + r.input + " and the settings make now";
      else if (f.parameters.population != r.disk.params.population || f.parameters.children != r.disk.params.children)
        r.stale = "made with population " + std::to_string(r.disk.params.population) + " and children " +
                  std::to_string(r.disk.params.children) + ", the settings now ask for " +
                  std::to_string(f.parameters.population) + " and " + std::to_string(f.parameters.children);
      else if (f.parameters.generations < r.disk.generation)
        r.stale = "already at generation " + std::to_string(r.disk.generation) + ", the settings now ask for " +
                  std::to_string(f.parameters.generations);
    }
    return n;
  }

 private:
  // The stage (b) run a Winner or Walking node rests on: of `from`'s runs, by best fitness (the
  // lowest seed on a tie), the first that swims (fitness above 0) and that the node's stage can be
  // built on (the feedback stage sets its flow from the input's open-water speed; the walking
  // scene's connections keep their signs, so the swimmer's EIN must be excitatory and its CIN and
  // LIN inhibitory): an input that fails is passed over, with the reason kept; then the same among
  // `fallback`'s runs.
  void choose_winner(PlannedNode& n) const {
    const NodeDef& def = *n.def;
    for (const char* from : {def.from, def.fallback}) {
      std::vector<std::pair<double, std::uint64_t>> ranked;
      for (std::uint64_t seed : jobs::run_seeds(o_.settings.seed, o_.settings.nodes.at(from).runs)) {
        const RunOnDisk d = read_run(o_.dir / from / run_dir_name(seed));
        if (!d.finished) {
          n.waiting = std::string(from) + "/" + run_dir_name(seed);
          return;
        }
        if (d.best_fitness > 0) ranked.emplace_back(-d.best_fitness, seed);
      }
      std::sort(ranked.begin(), ranked.end());
      for (const auto& [minus_fitness, seed] : ranked) {
        const std::string path = std::string(from) + "/" + run_dir_name(seed) + "/best.json";
        if (const std::string why = why_not_input(def, path); !why.empty()) {
          n.passed_over.emplace_back(path, why);
          continue;
        }
        n.winner = path;
        n.winner_fitness = -minus_fitness;
        return;
      }
    }
    n.unusable = "no run of " + std::string(def.from) + " or " + def.fallback + " swims" +
                 (n.passed_over.empty() ? " (every best fitness is 0)"
                                        : " in a way node " + std::string(def.name) + " can rest on") +
                 ": give those nodes larger GA sizes";
  }

  // "" when the node's stage can be built on the input `path` (relative to DIR), else why not.
  // Building it may run simulations (the feedback stage's open-water swim), so each input's
  // answer is kept, by its text.
  std::string why_not_input(const NodeDef& def, const std::string& path) const {
    std::string text;
    try {
      text = io::read_file(o_.dir / path, kMaxFromGenomeBytes, "genome");
    } catch (const io::ReadError& e) {
      throw CampaignError(e.what());
    }
    const std::string key = std::string(def.name) + "\n" + path + "\n" + text;
    auto it = input_checks_.find(key);
    if (it == input_checks_.end()) {
      std::string why;
      const NodeSettings& s = o_.settings.nodes.at(def.name);
      try {
        if (def.input == Input::Walking) {
          NodeSettings one = s;
          one.runs = 2;  // one run on Ekeberg's controller, one on the swimmer
          make_stage_problem(table1_job(walking_batch(one, path)).runs.back().fresh->spec);
        } else {
          make_stage_problem(
              stage_spec_from_files(def.name, "", s.overrides, o_.dir / path, backend_for(def.name, o_.settings)));
        }
      } catch (const SceneError& e) {
        why = e.what();
      }
      it = input_checks_.emplace(key, why).first;
    }
    return it->second;
  }

  // The walking node as Table 1's batch; its evolved runs on the swimmer of best.json `swimmer`
  // (relative to DIR), its scene as `simulate --genome X --save-scene` makes it, held in memory.
  Table1Batch walking_batch(const NodeSettings& s, const std::string& swimmer) const {
    Table1Batch b;
    b.dir = o_.dir / "walking";
    b.spec.overrides = s.overrides;
    b.spec.levels = s.levels;
    b.ga.population = s.population;
    b.ga.children = s.children;
    b.ga.generations = s.generations;
    b.ga.seed = o_.settings.seed;
    b.ekeberg_runs = static_cast<int>(ekeberg_walking_runs(s.runs));
    b.evolved_runs = static_cast<int>(s.runs / 2);
    b.max_steps = o_.max_steps;
    if (b.evolved_runs > 0) {
      b.evolved_swimmer = scene_for_genome(GenomeFile::read(o_.dir / swimmer));
      b.evolved_swimmer_name = swimmer;
    }
    return b;
  }

  jobs::Job make_job(PlannedNode& n) const {
    const NodeDef& def = *n.def;
    const NodeSettings& s = n.settings;
    jobs::Job job;
    if (def.input == Input::Walking) {
      job = table1_job(walking_batch(s, s.runs / 2 > 0 ? n.runs.back().input : ""));
    } else {
      ga::GaParameters params = stage_ga_defaults(def.name);
      params.population = s.population;
      params.children = s.children;
      params.generations = s.generations;
      std::map<std::string, StageSpec> specs;  // by input
      for (const PlannedRun& r : n.runs) {
        auto it = specs.find(r.input);
        if (it == specs.end())
          it = specs
                   .emplace(r.input, stage_spec_from_files(def.name, "", s.overrides,
                                                           r.input == "ekeberg" ? fs::path() : o_.dir / r.input,
                                                           backend_for(def.name, o_.settings)))
                   .first;
        params.seed = r.seed;
        job.runs.push_back({r.seed, jobs::RunPlan::Fresh{it->second, params}});
      }
      job.out = o_.dir / def.name;
      job.given.population = s.population;
      job.given.children = s.children;
      job.given.generations = s.generations;
      job.max_steps = o_.max_steps;
    }
    job.command = "reproduce";
    job.name = def.name;
    job.out_flag = "--out";
    job.resume_hint = "the same reproduce command with --resume";
    job.spec_flags = "the campaign's settings and the earlier nodes' best.json";
    job.resume = true;
    job.given.generations_never_shorten = false;
    return job;
  }

  const CampaignOptions& o_;
  mutable std::map<std::string, std::string> input_checks_;
};

std::string node_state(const PlannedNode& n) {
  bool any = false, all = true, stale = false;
  for (const PlannedRun& r : n.runs) {
    any = any || r.disk.exists;
    all = all && r.disk.finished && r.disk.params.generations >= n.settings.generations;
    stale = stale || !r.stale.empty();
  }
  if (stale) return "stale";
  if (all) return "done";
  return any ? "partial" : "pending";
}

std::string backend_name(engine::Backend b) { return b == engine::Backend::Reference ? "reference" : "ode"; }

// ---- the cost of an invocation ------------------------------------------------------------------

std::string machine_text() {
  std::string model = "unknown CPU", memory = "unknown RAM";
  std::ifstream cpu("/proc/cpuinfo");
  for (std::string line; std::getline(cpu, line);)
    if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  std::ifstream mem("/proc/meminfo");
  for (std::string line; std::getline(mem, line);)
    if (line.rfind("MemTotal:", 0) == 0) {
      std::istringstream in(line.substr(9));
      double kb = 0;
      in >> kb;
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.1f GiB RAM", kb / (1024.0 * 1024.0));
      memory = buf;
      break;
    }
  return std::to_string(std::thread::hardware_concurrency()) + " × " + model + ", " + memory;
}

struct Usage {
  double cpu_s = 0.0;
  long peak_rss_kb = 0;
};

Usage usage_now() {
  Usage u;
  for (int who : {RUSAGE_SELF, RUSAGE_CHILDREN}) {
    rusage r{};
    if (getrusage(who, &r) != 0) continue;
    u.cpu_s += static_cast<double>(r.ru_utime.tv_sec + r.ru_stime.tv_sec) +
               1e-6 * static_cast<double>(r.ru_utime.tv_usec + r.ru_stime.tv_usec);
    u.peak_rss_kb = std::max(u.peak_rss_kb, r.ru_maxrss);
  }
  return u;
}

// What one node cost in one invocation.
struct NodeCost {
  double wall_s = 0.0, cpu_s = 0.0;
  std::uint64_t evaluations = 0;
};

json cost_json(const NodeCost& c) {
  json j;
  j["wall_s"] = c.wall_s;
  j["cpu_s"] = c.cpu_s;
  j["evaluations"] = c.evaluations;
  return j;
}

// campaign.json: the settings, each node's plan and state, and the invocations' costs.
class Record {
 public:
  void add(const std::string& node, const NodeCost& c) {
    NodeCost& n = node_costs_[node];
    n.wall_s += c.wall_s, n.cpu_s += c.cpu_s, n.evaluations += c.evaluations;
  }

  Record(const CampaignOptions& o, std::uint64_t evaluations_before)
      : o_(o), start_(std::chrono::steady_clock::now()), evaluations_before_(evaluations_before) {
    const fs::path f = o.dir / kCampaignFile;
    std::error_code ec;
    if (fs::exists(f, ec)) {
      const json j = json::parse(io::read_file(f, kMaxCampaignBytes, "campaign"), nullptr, false);
      if (j.is_object() && j.contains("invocations") && j["invocations"].is_array()) earlier_ = j["invocations"];
    }
    if (!earlier_.is_array()) earlier_ = json::array();
  }

  void write(const std::vector<PlannedNode>& nodes, const std::string& status) const {
    const Settings& s = o_.settings;
    json j;
    j["format"] = kFormat;
    j["scale"] = s.custom ? "custom" : s.preset;
    j["preset"] = s.preset;
    j["seed"] = s.seed;
    j["backend"] = backend_name(s.backend.value_or(stage_named("coupling").default_backend()));
    j["command"] = o_.invocation.command;
    json jn = json::array();
    std::uint64_t evaluations = 0;
    for (const PlannedNode& n : nodes) {
      json x;
      x["name"] = n.def->name;
      x["stage"] = n.def->name;
      x["runs"] = json::array();
      for (const PlannedRun& r : n.runs) x["runs"].push_back(r.seed);
      x["population"] = n.settings.population;
      x["children"] = n.settings.children;
      x["generations"] = n.settings.generations;
      x["overrides"] = n.settings.overrides;
      if (std::string(n.def->name) == "walking") x["levels"] = n.settings.levels;
      std::uint64_t e = 0;
      json inputs = json::object(), results = json::object(), stale = json::object();
      for (const PlannedRun& r : n.runs) {
        e += r.disk.evaluations;
        inputs[std::to_string(r.seed)] = r.input;
        if (r.disk.exists) {
          json rr;
          rr["generation"] = r.disk.generation;
          rr["finished"] = r.disk.finished;
          rr["best_fitness"] = r.disk.best_fitness;
          rr["evaluations"] = r.disk.evaluations;
          results[std::to_string(r.seed)] = rr;
        }
        if (!r.stale.empty()) stale[std::to_string(r.seed)] = r.stale;
      }
      x["evaluations"] = e;
      x["inputs"] = inputs;
      x["state"] = node_state(n);
      if (n.def->input == Input::Winner || n.def->input == Input::Walking) {
        x["winner"] = n.waiting.empty() && n.unusable.empty() ? json(n.winner) : json(nullptr);
        json passed = json::object();
        for (const auto& [path, why] : n.passed_over) passed[path] = why;
        x["passed_over"] = passed;
      }
      x["results"] = results;
      if (!stale.empty()) x["stale"] = stale;
      evaluations += e;
      jn.push_back(x);
    }
    j["nodes"] = jn;
    json inv = earlier_;
    const Usage u = usage_now();
    json me;
    me["status"] = status;
    me["command"] = o_.invocation.command;
    me["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    me["cpu_s"] = u.cpu_s;
    me["peak_rss_kb"] = u.peak_rss_kb;
    me["threads"] = o_.invocation.threads;
    me["ranks"] = o_.invocation.ranks;
    me["machine"] = machine_text();
    me["evaluations"] = evaluations >= evaluations_before_ ? evaluations - evaluations_before_ : 0;
    me["nodes"] = json::object();
    for (const auto& [name, c] : node_costs_) me["nodes"][name] = cost_json(c);
    inv.push_back(me);
    j["invocations"] = inv;
    json totals;
    double wall = 0, cpu = 0;
    long rss = 0;
    std::uint64_t ev = 0;
    std::map<std::string, NodeCost> per_node;
    for (const json& i : inv) {
      wall += i.value("wall_s", 0.0);
      cpu += i.value("cpu_s", 0.0);
      rss = std::max(rss, i.value("peak_rss_kb", 0L));
      ev += i.value("evaluations", std::uint64_t{0});
      if (i.contains("nodes") && i["nodes"].is_object())
        for (const auto& [name, c] : i["nodes"].items())
          per_node[name].wall_s += c.value("wall_s", 0.0), per_node[name].cpu_s += c.value("cpu_s", 0.0),
              per_node[name].evaluations += c.value("evaluations", std::uint64_t{0});
    }
    totals["wall_s"] = wall;
    totals["cpu_s"] = cpu;
    totals["peak_rss_kb"] = rss;
    totals["evaluations"] = ev;
    totals["nodes"] = json::object();
    for (const auto& [name, c] : per_node) totals["nodes"][name] = cost_json(c);
    j["totals"] = totals;
    write_file_atomically(o_.dir / kCampaignFile, j.dump(2) + "\n");
  }

 private:
  const CampaignOptions& o_;
  std::chrono::steady_clock::time_point start_;
  std::uint64_t evaluations_before_;
  json earlier_;
  std::map<std::string, NodeCost> node_costs_;  // this invocation's
};

std::vector<PlannedNode> plan_all(const Planner& p) {
  std::vector<PlannedNode> nodes;
  for (const NodeDef& d : kNodes) nodes.push_back(p.plan(d));
  return nodes;
}

std::uint64_t evaluations_of(const std::vector<PlannedNode>& nodes) {
  std::uint64_t e = 0;
  for (const PlannedNode& n : nodes)
    for (const PlannedRun& r : n.runs) e += r.disk.evaluations;
  return e;
}

std::string stale_text(const fs::path& dir, const std::vector<PlannedNode>& nodes) {
  std::string t;
  for (const PlannedNode& n : nodes)
    for (const PlannedRun& r : n.runs)
      if (!r.stale.empty())
        t += "\n  " + (dir / n.def->name / run_dir_name(r.seed)).string() + " (node " + n.def->name + "): " + r.stale;
  return t;
}

bool directory_has_entries(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && !fs::is_empty(dir, ec);
}

}  // namespace

const std::vector<std::string>& node_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const NodeDef& d : kNodes) v.push_back(d.name);
    return v;
  }();
  return names;
}

Settings preset(const std::string& name) {
  Settings s;
  s.preset = name;
  if (name == "paper") {
    // The paper's runs per stage (docs/evolution.md 2.5) at the stages' GA sizes; Table 1 at the
    // walking study's scale and settings (4.3).
    const std::map<std::string, std::size_t> runs{{"oscillator", 10}, {"coupling", 10},       {"feedback", 5},
                                                  {"walking", 10},    {"oscillator_bio", 10}, {"coupling_bio", 5}};
    for (const NodeDef& d : kNodes) {
      const ga::GaParameters g = stage_ga_defaults(d.name);
      s.nodes[d.name] = {runs.at(d.name), g.population, g.children, g.generations, {}, {}};
    }
    // The walking reconstruction of docs/reproduction.md §7b ("Table 1 on the decided
    // reconstruction"): the stiff trunk set and ground μ 0.2, 150 generations for the runs to
    // converge.
    s.nodes["walking"] = {10,
                          30,
                          30,
                          150,
                          {"simulation.duration_s=4", "analysis.settle_s=1.5", "muscle.trunk.alpha=0.0099",
                           "muscle.trunk.gamma=50", "medium.ground.mu=0.2"},
                          {0.3, 0.6, 0.9}};
  } else if (name == "quick") {
    // The whole graph in a couple of minutes on 2 cores: two runs a node, a generation or two of a
    // few genomes, short simulations (the runs' speeds are those of the shortened windows).
    const std::vector<std::string> swim{"simulation.duration_s=3", "analysis.settle_s=1"};
    s.nodes["oscillator"] = {2, 4, 4, 2, {}, {}};
    s.nodes["oscillator_bio"] = {2, 4, 4, 2, {}, {}};
    s.nodes["coupling"] = {2, 3, 2, 1, swim, {}};
    s.nodes["coupling_bio"] = {2, 3, 2, 1, swim, {}};
    s.nodes["feedback"] = {2, 2, 1, 1, {"simulation.duration_s=3"}, {}};
    s.nodes["walking"] = {2, 3, 2, 1, {"simulation.duration_s=1", "analysis.settle_s=0.5"}, {0.5, 0.9}};
  } else {
    throw CampaignError("--scale " + name + ": allowed: paper, quick");
  }
  return s;
}

void add_scene_override(Settings& s, const std::string& text) {
  const auto eq = text.find('=');
  const auto colon = text.find(':');
  const bool named = colon != std::string::npos && colon < eq;
  const std::string node = named ? text.substr(0, colon) : "";
  const std::string setting = named ? text.substr(colon + 1) : text;
  if (eq == std::string::npos || setting.front() == '=' || eq + 1 == text.size())
    throw CampaignError("--set " + text + ": expected [NODE:]KEY=VALUE (e.g. muscle.trunk.gamma=50)");
  bool any = false;
  for (const NodeDef& d : kNodes) {
    const bool body = stage_named(d.name).has_body();
    if (named ? node == d.name : body) {
      s.nodes[d.name].overrides.push_back(setting);
      any = true;
    }
  }
  if (!any) {
    std::string names;
    for (const NodeDef& d : kNodes) names += (names.empty() ? "" : ", ") + std::string(d.name);
    throw CampaignError("--set " + text + ": NODE " + node + " is not a node of the graph (" + names + ")");
  }
}

void check_settings(const Settings& s) {
  for (const NodeDef& d : kNodes) {
    const auto it = s.nodes.find(d.name);
    if (it == s.nodes.end()) throw CampaignError("node " + std::string(d.name) + ": no settings");
    const NodeSettings& n = it->second;
    if (n.runs < 1 || n.runs > 1000)
      throw CampaignError("--runs " + std::string(d.name) + "=" + std::to_string(n.runs) + ": allowed 1-1000");
    ga::GaParameters p = stage_ga_defaults(d.name);
    p.population = n.population, p.children = n.children, p.generations = n.generations;
    try {
      ga::validate(p);
    } catch (const ga::GaError& e) {
      throw CampaignError("node " + std::string(d.name) + ": " + e.what());
    }
    // The overrides on the stage's own scene and controller: a key or value the scene refuses is
    // named before any node runs, not when its node's turn comes.
    if (!n.overrides.empty()) try {
        stage_genes(stage_spec_from_files(d.name, "", n.overrides, {}, backend_for(d.name, s)));
      } catch (const SceneError& e) {
        throw CampaignError("node " + std::string(d.name) + " (its overrides, --set): " + e.what());
      }
  }
  jobs::run_seeds(s.seed, std::max_element(s.nodes.begin(), s.nodes.end(), [](const auto& a, const auto& b) {
                            return a.second.runs < b.second.runs;
                          })->second.runs);
  if (s.nodes.at("coupling").runs > s.nodes.at("oscillator").runs)
    throw CampaignError("--runs coupling=" + std::to_string(s.nodes.at("coupling").runs) +
                        ": coupling run k rests on oscillator run k, so at most the oscillator's " +
                        std::to_string(s.nodes.at("oscillator").runs) + " runs");
}

std::optional<Settings> recorded_settings(const fs::path& dir) {
  const fs::path f = dir / kCampaignFile;
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(f, ec))) return std::nullopt;
  std::string text;
  try {
    text = io::read_file(f, kMaxCampaignBytes, "campaign");
  } catch (const io::ReadError& e) {
    throw CampaignError(e.what());
  }
  try {
    const json j = json::parse(text);
    if (j.at("format").get<std::string>() != kFormat)
      throw CampaignError(f.string() + ": format " + j.at("format").dump() + ", not \"" + kFormat + "\"");
    Settings s;
    s.preset = j.at("preset").get<std::string>();
    s.custom = j.at("scale").get<std::string>() == "custom";
    s.seed = j.at("seed").get<std::uint64_t>();
    s.backend = j.at("backend").get<std::string>() == "reference" ? engine::Backend::Reference : engine::Backend::Ode;
    for (const json& n : j.at("nodes")) {
      NodeSettings x;
      x.runs = n.at("runs").size();
      x.population = n.at("population").get<std::size_t>();
      x.children = n.at("children").get<std::size_t>();
      x.generations = n.at("generations").get<std::size_t>();
      x.overrides = n.at("overrides").get<std::vector<std::string>>();
      if (n.contains("levels")) x.levels = n.at("levels").get<std::vector<double>>();
      s.nodes[n.at("name").get<std::string>()] = x;
    }
    return s;
  } catch (const json::exception& e) {
    throw CampaignError(f.string() + ": not a campaign file of animat reproduce (" + e.what() + ")");
  }
}

int run_campaign(const CampaignOptions& o, ga::Evaluator& evaluator, const jobs::JobHooks& hooks) {
  check_settings(o.settings);
  const fs::path& dir = o.dir;
  if (dir.empty()) throw CampaignError("--out is empty: give the campaign directory");
  std::error_code ec;
  if (fs::exists(fs::symlink_status(dir, ec)) && !fs::is_directory(dir, ec))
    throw CampaignError(dir.string() + ": exists and is not a directory");
  if (!o.resume && directory_has_entries(dir))
    throw CampaignError(dir.string() + (fs::exists(dir / kCampaignFile) ? "/campaign.json exists" : " is not empty") +
                        ": add --resume to continue that campaign, or choose another --out");
  auto say = [&](const std::string& line) {
    if (hooks.say) hooks.say(line);
  };
  const Planner planner(o);
  // Everything is read and checked before the first file is written.
  std::vector<PlannedNode> nodes = [&] {
    if (!fs::is_directory(dir, ec)) return plan_all(planner);
    const DirectoryLock lock(dir);
    return plan_all(planner);
  }();
  if (!o.redo_stale) {
    if (const std::string stale = stale_text(dir, nodes); !stale.empty())
      throw CampaignError(dir.string() +
                          ": stale runs, made from other inputs or settings than the campaign makes now:" + stale +
                          "\nnothing was changed; give --redo-stale to redo them (their run directories are "
                          "removed first)");
  }
  const DirectoryLock lock = lock_output_directory(dir);
  Record record(o, evaluations_of(nodes));
  record.write(nodes, "running");
  int status = 0;
  try {
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      nodes[i] = planner.plan(kNodes[i]);
      PlannedNode& n = nodes[i];
      if (!n.waiting.empty())
        throw CampaignError("node " + std::string(n.def->name) + ": its input " + n.waiting + " is not finished");
      if (!n.unusable.empty()) throw CampaignError("node " + std::string(n.def->name) + ": " + n.unusable);
      if (const std::string stale = stale_text(dir, {n}); !stale.empty()) {
        if (!o.redo_stale)
          throw CampaignError(dir.string() + ": stale runs:" + stale + "\ngive --redo-stale to redo them");
        for (PlannedRun& r : n.runs)
          if (!r.stale.empty()) {
            const fs::path rd = dir / n.def->name / run_dir_name(r.seed);
            say("reproduce: " + rd.string() + " is stale (" + r.stale + "): removed, redone");
            fs::remove_all(rd);
          }
        n = planner.plan(kNodes[i]);
      }
      if (node_state(n) == "done") {
        say("reproduce: node " + std::string(n.def->name) + " done, nothing to do");
        continue;
      }
      say("reproduce: node " + std::string(n.def->name) + " (" + std::to_string(i + 1) + "/" +
          std::to_string(nodes.size()) + ")");
      const Usage u0 = usage_now();
      const auto t0 = std::chrono::steady_clock::now();
      const std::uint64_t e0 = evaluations_of({n});
      status = jobs::run_job(*n.job, evaluator, hooks);
      n = planner.plan(kNodes[i]);
      record.add(n.def->name, {std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                               usage_now().cpu_s - u0.cpu_s, evaluations_of({n}) - e0});
      for (std::size_t k = i + 1; k < nodes.size(); ++k) nodes[k] = planner.plan(kNodes[k]);
      record.write(nodes, status == 0 ? "running" : "interrupted");
      if (status != 0) return status;
    }
  } catch (const std::exception&) {
    record.write(plan_all(planner), interrupt_signal() ? "interrupted" : "failed");
    throw;
  }
  record.write(nodes, "finished");
  return 0;
}

}  // namespace animat::scenes::reproduce
