#include "animat/scenes/table1.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "animat/ga/evaluator.hpp"
#include "animat/ga/parallel.hpp"
#include "animat/scenes/output.hpp"

namespace animat::scenes {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw SceneError(file.string() + ": cannot read");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string run_name(int run) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "run%02d", run);
  return buf;
}

// The walking scene on the evolved swimming controller: the built-in walking scene as base, the
// evolved segment's connections replacing Ekeberg's.
std::string evolved_scene_toml(const fs::path& swimming_scene) {
  return walking_scene_on_swimmer(load_scene(swimming_scene),
                                  "the swimming controller of " + swimming_scene.filename().string());
}

std::string run_spec_json(const WalkingStageSpec& spec, const ga::GaParameters& ga, int run, const std::string& origin) {
  nlohmann::ordered_json j;
  j["run"] = run;
  j["origin"] = origin;
  j["stage"] = "walking";
  j["spec"] = nlohmann::json::parse(spec.to_bytes());
  j["ga"] = {{"population", ga.population}, {"children", ga.children},       {"p_xover", ga.p_xover},
             {"p_mut", ga.p_mut},           {"mutation_range", ga.mutation_range},
             {"selection_pressure", ga.selection_pressure}, {"seed", ga.seed}};  // not generations: a run may be extended
  return j.dump(2) + "\n";
}

std::string best_json(const ga::GeneticAlgorithm& g, int run, const std::string& origin) {
  const auto& b = g.best();
  nlohmann::ordered_json j;
  j["run"] = run;
  j["origin"] = origin;
  j["stage"] = "walking";
  j["seed"] = g.parameters().seed;
  j["generation"] = g.generation();
  j["fitness"] = b.result.fitness;
  j["failed"] = b.result.failed;
  j["failure"] = b.result.failure_reason;
  nlohmann::ordered_json m;
  for (const auto& [k, v] : b.result.metrics) m[k] = v;
  j["metrics"] = m;
  j["genome"] = b.genome;
  return j.dump(2) + "\n";
}

std::string log_line(const std::string& run, const ga::GenerationStats& s, double seconds) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s,%zu,%.6g,%.6g,%.6g,%zu,%llu,%zu,%.1f\n", run.c_str(), s.generation, s.best_fitness,
                s.mean_fitness, s.worst_fitness, s.evaluations, static_cast<unsigned long long>(s.total_evaluations),
                s.failures, seconds);
  return buf;
}

constexpr const char* kLogHeader = "run,generation,best,mean,worst,evaluations,total_evaluations,failures,wall_s\n";

struct RunPlan {
  int run = 0;
  std::string origin;
  WalkingStageSpec spec;
  ga::GaParameters ga;
};

void run_one(const fs::path& dir, const RunPlan& p, const std::function<void(const std::string&)>& log, std::mutex& mu) {
  const fs::path rd = dir / run_name(p.run);
  ensure_directory(rd);
  const std::string spec = run_spec_json(p.spec, p.ga, p.run, p.origin);
  const fs::path spec_path = rd / "spec.json", log_path = rd / "log.csv", best_path = rd / "best.json",
                 ck_path = rd / "checkpoint";
  if (fs::exists(spec_path)) {
    if (read_text(spec_path) != spec)
      throw SceneError(spec_path.string() + ": this run was started with another spec (stage, scene, levels or GA "
                       "parameters other than generations); use another --runs directory or remove this run");
  } else {
    write_file_atomically(spec_path, spec);
  }
  const WalkingProblem problem(p.spec);
  ga::ThreadPoolEvaluator evaluator(1);
  ga::GeneticAlgorithm g(p.ga);
  std::string text_log = kLogHeader;
  if (fs::exists(ck_path)) {
    g = ga::GeneticAlgorithm::from_checkpoint(read_text(ck_path));
    g.set_generations(std::max(g.generation(), p.ga.generations));
    // A log line ahead of the checkpoint cannot exist (they are committed together); keep what is there.
    if (fs::exists(log_path)) text_log = read_text(log_path);
  }
  const auto start = std::chrono::steady_clock::now();
  auto after = [&](const ga::GeneticAlgorithm& ga, const ga::GenerationStats& s) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::string line = log_line(run_name(p.run), s, t);
    text_log += line;
    PendingFile l(log_path, text_log), b(best_path, best_json(ga, p.run, p.origin)), c(ck_path, ga.checkpoint());
    commit_together({&l, &b, &c});
    if (log) {
      std::lock_guard<std::mutex> lock(mu);
      log(line.substr(0, line.size() - 1));
    }
  };
  if (!g.initialised()) after(g, g.init(problem, evaluator));
  while (!g.finished()) after(g, g.step_generation(problem, evaluator));
}

std::string fmt_opt(const std::optional<double>& v, const char* f) {
  if (!v || !std::isfinite(*v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, f, *v);
  return buf;
}

std::string fmt(double v, const char* f) { return fmt_opt(v, f); }

}  // namespace

void run_table1_batch(const Table1Batch& batch, const std::function<void(const std::string&)>& log) {
  ensure_directory(batch.dir);
  std::vector<RunPlan> plans;
  for (int i = 0; i < batch.ekeberg_runs; ++i) {
    RunPlan p{static_cast<int>(plans.size()) + 1, "Ekeberg", batch.spec, batch.ga};
    plans.push_back(p);
  }
  if (!batch.evolved_swimming_scene.empty()) {
    WalkingStageSpec evolved = batch.spec;
    evolved.scene_toml = evolved_scene_toml(batch.evolved_swimming_scene);
    evolved.scene_name = "walking on " + batch.evolved_swimming_scene.filename().string();
    for (int i = 0; i < batch.evolved_runs; ++i) {
      RunPlan p{static_cast<int>(plans.size()) + 1, "evolved", evolved, batch.ga};
      plans.push_back(p);
    }
  }
  for (auto& p : plans) p.ga.seed = batch.ga.seed + static_cast<std::uint64_t>(p.run) - 1;
  // Every problem is built once before any work, so a bad scene fails before the first run starts.
  for (const auto& p : plans) (void)WalkingProblem(p.spec);
  std::mutex mu;
  ga::parallel_for(plans.size(), std::max<std::size_t>(1, batch.threads),
                   [&](std::size_t i) { run_one(batch.dir, plans[i], log, mu); });
}

std::vector<Table1Row> read_table1_runs(const fs::path& dir) {
  std::vector<Table1Row> rows;
  if (!fs::is_directory(dir)) throw SceneError(dir.string() + ": no such directory (--runs)");
  for (int run = 1; run <= 99; ++run) {
    const fs::path rd = dir / run_name(run);
    if (!fs::exists(rd / "best.json")) continue;
    try {
      const auto spec = nlohmann::json::parse(read_text(rd / "spec.json"));
      const auto best = nlohmann::json::parse(read_text(rd / "best.json"));
      Table1Row r;
      r.run = run;
      r.origin = best.at("origin").get<std::string>();
      r.seed = best.at("seed").get<std::uint64_t>();
      r.generation = best.at("generation").get<std::size_t>();
      r.fitness = best.at("fitness").get<double>();
      const WalkingProblem problem(WalkingStageSpec::from_bytes(spec.at("spec").dump()));
      const auto genome = best.at("genome").get<std::vector<double>>();
      if (genome.size() != problem.dimension())
        throw SceneError("genome has " + std::to_string(genome.size()) + " genes, the walking stage " +
                         std::to_string(problem.dimension()));
      r.spec = problem.spec();
      r.genome = genome;
      for (const auto& [k, v] : best.at("metrics").items()) r.metrics.emplace_back(k, v.get<double>());
      r.evaluation = problem.measure(genome);
      r.fastest_drive = problem.spec().levels[r.evaluation.fastest_level];
      const Scene scene = problem.scene_for(genome, r.fastest_drive);
      r.connections = scene.walking.connections;
      if (r.origin != "Ekeberg") r.swimming_network = network_toml(scene.cpg);
      rows.push_back(std::move(r));
    } catch (const nlohmann::json::exception& e) {
      throw SceneError((rd / "best.json").string() + ": " + e.what());
    } catch (const std::exception& e) {
      throw SceneError(rd.string() + ": " + e.what());
    }
  }
  if (rows.empty()) throw SceneError(dir.string() + ": no run directory (run01 ..) with a best.json");
  return rows;
}

namespace {

struct Column {
  const char* name;
  std::function<std::string(const Table1Row&)> value;
};

const std::vector<Column>& columns() {
  static const std::vector<Column> c{
      {"run", [](const Table1Row& r) { return std::to_string(r.run); }},
      {"origin", [](const Table1Row& r) { return r.origin; }},
      {"generation", [](const Table1Row& r) { return std::to_string(r.generation); }},
      {"fitness", [](const Table1Row& r) { return fmt(r.fitness, "%.3f"); }},
      {"max_speed_m_s", [](const Table1Row& r) { return fmt(r.evaluation.fitness.max_speed_m_s, "%.3f"); }},
      {"speed_range_m_s", [](const Table1Row& r) { return fmt(r.evaluation.fitness.speed_range_m_s, "%.3f"); }},
      {"speeds_m_s", [](const Table1Row& r) {
         std::string t;
         for (double v : r.evaluation.speeds_m_s) t += (t.empty() ? "" : " / ") + fmt(v, "%.3f");
         return t;
       }},
      {"speed_rises", [](const Table1Row& r) {
         const auto& s = r.evaluation.speeds_m_s;
         bool rises = s.size() >= 2;
         for (std::size_t i = 1; i < s.size(); ++i) rises = rises && s[i] > s[i - 1];
         return std::string(rises ? "yes" : "no");
       }},
      {"limbs_used", [](const Table1Row& r) { return std::to_string(r.evaluation.gait.limbs_used); }},
      {"fore_lr_phase", [](const Table1Row& r) { return fmt_opt(r.evaluation.gait.fore_left_right_phase, "%.2f"); }},
      {"hind_lr_phase", [](const Table1Row& r) { return fmt_opt(r.evaluation.gait.hind_left_right_phase, "%.2f"); }},
      {"fore_hind_phase", [](const Table1Row& r) { return fmt_opt(r.evaluation.gait.fore_hind_phase, "%.2f"); }},
      {"fore_hind", [](const Table1Row& r) { return r.evaluation.gait.fore_hind; }},
      {"duty_FL", [](const Table1Row& r) { return fmt(r.evaluation.gait.limbs[0].duty_factor, "%.2f"); }},
      {"duty_FR", [](const Table1Row& r) { return fmt(r.evaluation.gait.limbs[1].duty_factor, "%.2f"); }},
      {"duty_HL", [](const Table1Row& r) { return fmt(r.evaluation.gait.limbs[2].duty_factor, "%.2f"); }},
      {"duty_HR", [](const Table1Row& r) { return fmt(r.evaluation.gait.limbs[3].duty_factor, "%.2f"); }},
      {"stride_hz", [](const Table1Row& r) { return fmt_opt(r.evaluation.gait.stride_frequency_hz, "%.2f"); }},
      {"trunk_with_ipsi_flexor", [](const Table1Row& r) {
         return std::string(r.evaluation.gait.anterior_trunk_with_ipsilateral_flexor ? "yes" : "no") + " (r = " +
                fmt_opt(r.evaluation.gait.trunk_flexor_correlation, "%.2f") + ")";
       }},
  };
  return c;
}

}  // namespace

std::string table1_markdown(const std::vector<Table1Row>& rows) {
  std::string t = "|";
  for (const auto& c : columns()) t += std::string(" ") + c.name + " |";
  t += "\n|";
  for (std::size_t i = 0; i < columns().size(); ++i) t += "---|";
  t += "\n";
  for (const auto& r : rows) {
    t += "|";
    for (const auto& c : columns()) {
      t += ' ';
      t += c.value(r);
      t += " |";
    }
    t += "\n";
  }
  return t;
}

std::string walking_scene_toml(const Table1Row& r) {
  char buf[64];
  std::string t = "# Table 1 run " + std::to_string(r.run) + " (" + r.origin + " swimming controller), seed " +
                  std::to_string(r.seed) + ", generation " + std::to_string(r.generation) + ": fitness " +
                  fmt(r.fitness, "%.4f") + ", max speed " + fmt(r.evaluation.fitness.max_speed_m_s, "%.4f") +
                  " m/s.\n# Written by `animat table1` (docs/evolution.md, section 4).\n";
  t += "base = \"salamander_walk.toml\"\ndescription = \"Salamander walking: evolved walking controller of Table 1 run " +
       std::to_string(r.run) + "\"\n\n[drive]\n";
  std::snprintf(buf, sizeof buf, "%.17g", r.fastest_drive);
  t += std::string("walking = ") + buf + "\n";
  t += r.swimming_network;
  for (const auto& c : r.connections) {
    std::snprintf(buf, sizeof buf, "%.17g", c.weight);
    t += "\n[[walking.connections]]\nfrom = \"" + neural::to_string(c.from) + "\"\nto = \"" + neural::to_string(c.to) +
         "\"\nside = \"" + (c.contralateral ? "contralateral" : "ipsilateral") + "\"\nweight = " + buf + "\n";
  }
  return t;
}

GenomeFile walking_genome_file(const Table1Row& r) {
  GenomeFile f;
  f.stage = kWalkingStage;
  f.spec = r.spec;
  f.genes = walking_stage_genes(f.spec);
  f.genome = r.genome;
  f.fitness = r.fitness;
  f.metrics = r.metrics;
  f.seed = r.seed;
  f.generation = r.generation;
  return f;
}

std::string table1_csv(const std::vector<Table1Row>& rows) {
  std::string t;
  for (std::size_t i = 0; i < columns().size(); ++i) t += std::string(i ? "," : "") + columns()[i].name;
  t += "\n";
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < columns().size(); ++i) {
      std::string v = columns()[i].value(r);
      if (v.find(',') != std::string::npos) v = "\"" + v + "\"";
      t += (i ? "," : "") + v;
    }
    t += "\n";
  }
  return t;
}

}  // namespace animat::scenes
