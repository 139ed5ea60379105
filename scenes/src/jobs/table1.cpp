#include "animat/scenes/table1.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string_view>

#include "animat/ga/number_text.hpp"
#include "animat/scenes/output.hpp"
#include "animat/scenes/text.hpp"

namespace animat::scenes {
namespace {

namespace fs = std::filesystem;

}  // namespace

jobs::Job table1_job(const Table1Batch& b) {
  StageSpec ekeberg = b.spec;
  ekeberg.stage = kWalkingStage;
  std::optional<StageSpec> evolved;
  if (!b.evolved_swimming_scene.empty() || b.evolved_swimmer) {
    // The walking scene on the evolved swimming controller: the built-in walking scene as base, the
    // evolved segment's connections replacing Ekeberg's.
    const bool file = !b.evolved_swimming_scene.empty();
    const std::string name = file ? b.evolved_swimming_scene.filename().string() : b.evolved_swimmer_name;
    evolved = ekeberg;
    evolved->scene_toml = walking_scene_on_swimmer(file ? load_scene(b.evolved_swimming_scene) : *b.evolved_swimmer,
                                                   "the swimming controller of " + name);
    evolved->scene_name = "walking on " + name;
  }
  const std::size_t runs =
      static_cast<std::size_t>(b.ekeberg_runs) + (evolved ? static_cast<std::size_t>(b.evolved_runs) : 0);
  jobs::Job job;
  job.command = "table1";
  job.out_flag = "--runs";
  job.resume_hint = "the same table1 --evolve command";
  job.spec_flags = "--swimming-scene, --set, --setting, --levels";
  job.out = b.dir;
  job.resume = true;
  job.given.population = b.ga.population;
  job.given.children = b.ga.children;
  job.given.generations = b.ga.generations;
  job.given.generations_never_shorten = true;
  job.max_steps = b.max_steps;
  const std::vector<std::uint64_t> seeds = jobs::run_seeds(b.ga.seed, runs);
  for (std::size_t k = 0; k < runs; ++k) {
    ga::GaParameters p = b.ga;
    p.seed = seeds[k];
    job.runs.push_back(
        {seeds[k], jobs::RunPlan::Fresh{k < static_cast<std::size_t>(b.ekeberg_runs) ? ekeberg : *evolved, p}});
  }
  return job;
}

std::vector<Table1Row> read_table1_runs(const fs::path& dir) {
  std::vector<Table1Row> rows;
  if (!fs::is_directory(dir)) throw SceneError(dir.string() + ": no such directory (--runs)");
  const std::string ekeberg_network = network_toml(WalkingProblem(stage_spec(kWalkingStage, {}, "")).base_scene().cpg);
  for (const std::uint64_t seed : jobs::run_directories(dir, "best.json")) {
    const fs::path rd = dir / ("run_" + std::to_string(seed));
    try {
      const GenomeFile best = GenomeFile::read(rd / "best.json");
      if (best.stage != kWalkingStage)
        throw SceneError((rd / "best.json").string() + ": stage " + best.stage + ", not the walking stage of Table 1");
      Table1Row r;
      r.run = static_cast<int>(rows.size()) + 1;
      r.seed = best.seed;
      r.generation = best.generation;
      r.fitness = best.fitness;
      const WalkingProblem problem(best.spec);
      // Runs 1-5 walk on Ekeberg's swimming segment, the built-in network: the run's network is the
      // one of the shipped walking scene.
      r.origin = network_toml(problem.base_scene().cpg) == ekeberg_network ? "Ekeberg" : "evolved";
      r.spec = problem.spec();
      r.genome = best.genome;
      r.metrics = best.metrics;
      r.evaluation = problem.measure(best.genome);
      r.fastest_drive = problem.spec().levels[r.evaluation.fastest_level];
      const Scene scene = problem.scene_for(best.genome, r.fastest_drive);
      r.connections = scene.walking.connections;
      if (r.origin != "Ekeberg") r.swimming_network = network_toml(scene.cpg);
      rows.push_back(std::move(r));
    } catch (const std::exception& e) {
      const std::string what = e.what();
      if (what.rfind(rd.string(), 0) == 0) throw SceneError(what);
      throw SceneError(rd.string() + ": " + what);
    }
  }
  if (rows.empty()) throw SceneError(dir.string() + ": no run directory (run_<seed>/) with a best.json");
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
      {"fitness", [](const Table1Row& r) { return text::table_cell(r.fitness, "%.3f"); }},
      {"max_speed_m_s",
       [](const Table1Row& r) { return text::table_cell(r.evaluation.fitness.max_speed_m_s, "%.3f"); }},
      {"speed_range_m_s",
       [](const Table1Row& r) { return text::table_cell(r.evaluation.fitness.speed_range_m_s, "%.3f"); }},
      {"speeds_m_s",
       [](const Table1Row& r) {
         std::string t;
         for (double v : r.evaluation.speeds_m_s) t += (t.empty() ? "" : " / ") + text::table_cell(v, "%.3f");
         return t;
       }},
      {"speed_rises",
       [](const Table1Row& r) {
         const auto& s = r.evaluation.speeds_m_s;
         bool rises = s.size() >= 2;
         for (std::size_t i = 1; i < s.size(); ++i) rises = rises && s[i] > s[i - 1];
         return std::string(rises ? "yes" : "no");
       }},
      {"limbs_used", [](const Table1Row& r) { return std::to_string(r.evaluation.gait.limbs_used); }},
      {"fore_lr_phase",
       [](const Table1Row& r) { return text::table_cell(r.evaluation.gait.fore_left_right_phase, "%.2f"); }},
      {"hind_lr_phase",
       [](const Table1Row& r) { return text::table_cell(r.evaluation.gait.hind_left_right_phase, "%.2f"); }},
      {"fore_hind_phase",
       [](const Table1Row& r) { return text::table_cell(r.evaluation.gait.fore_hind_phase, "%.2f"); }},
      {"fore_hind", [](const Table1Row& r) { return r.evaluation.gait.fore_hind; }},
      {"duty_FL", [](const Table1Row& r) { return text::table_cell(r.evaluation.gait.limbs[0].duty_factor, "%.2f"); }},
      {"duty_FR", [](const Table1Row& r) { return text::table_cell(r.evaluation.gait.limbs[1].duty_factor, "%.2f"); }},
      {"duty_HL", [](const Table1Row& r) { return text::table_cell(r.evaluation.gait.limbs[2].duty_factor, "%.2f"); }},
      {"duty_HR", [](const Table1Row& r) { return text::table_cell(r.evaluation.gait.limbs[3].duty_factor, "%.2f"); }},
      {"stride_hz", [](const Table1Row& r) { return text::table_cell(r.evaluation.gait.stride_frequency_hz, "%.2f"); }},
      {"trunk_with_ipsi_flexor",
       [](const Table1Row& r) {
         return std::string(r.evaluation.gait.anterior_trunk_with_ipsilateral_flexor ? "yes" : "no") +
                " (r = " + text::table_cell(r.evaluation.gait.trunk_flexor_correlation, "%.2f") + ")";
       }},
      {"trunk_wave",
       [](const Table1Row& r) {
         const auto& g = r.evaluation.gait;
         return g.trunk_wave +
                (g.trunk_wave_coherence ? " (" + text::table_cell(*g.trunk_wave_coherence, "%.2f") + ")" : "");
       }},
      // Per level: fore left-right, hind left-right, fore-hind phase.
      {"phases_per_level",
       [](const Table1Row& r) {
         std::string t;
         for (const auto& g : r.evaluation.gaits)
           t += (t.empty() ? "" : " / ") + text::table_cell(g.fore_left_right_phase, "%.2f") + " " +
                text::table_cell(g.hind_left_right_phase, "%.2f") + " " + text::table_cell(g.fore_hind_phase, "%.2f");
         return t;
       }},
      {"trot_per_level",
       [](const Table1Row& r) {
         std::string t;
         for (const auto& g : r.evaluation.gaits) t += (t.empty() ? "" : " / ") + std::string(g.trot ? "yes" : "no");
         return t;
       }},
      // The walking oscillators at the fastest level: anterior, posterior.
      {"oscillators",
       [](const Table1Row& r) {
         const auto& g = r.evaluation.gait;
         std::string t;
         for (std::size_t k = 0; k < 2; ++k) {
           const auto& o = g.walking_oscillators[k];
           t += std::string(k ? "; post " : "ant ") + (o.oscillating
                                                           ? text::table_cell(o.frequency_hz, "%.2f") + " Hz LR " +
                                                                 text::table_cell(o.left_right_phase, "%.2f")
                                                           : "tonic " + text::table_cell(o.mean_output, "%.2f"));
         }
         return t + "; ant-post " + text::table_cell(g.oscillators_phase, "%.2f");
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
  std::string t = "# Table 1 run " + std::to_string(r.run) + " (" + r.origin + " swimming controller), seed " +
                  std::to_string(r.seed) + ", generation " + std::to_string(r.generation) + ": fitness " +
                  text::table_cell(r.fitness, "%.4f") + ", max speed " +
                  text::table_cell(r.evaluation.fitness.max_speed_m_s, "%.4f") +
                  " m/s.\n# Written by `animat table1` (docs/evolution.md, section 4).\n";
  t += "base = \"salamander_walk.toml\"\ndescription = \"Salamander walking: evolved walking controller of Table 1 "
       "run " +
       std::to_string(r.run) + "\"\n";
  // The run's --set overrides are keys of its scene, so the file is the scene it evolved on: dotted
  // keys before the tables, walking.* ones in the [walking] table the connections extend.
  // drive.walking is the fastest level's; a neural.* key is the network's, written below.
  static constexpr std::string_view kWalkingTable = "walking.";
  std::string keys, walking_keys, not_written;
  for (const std::string& o : r.spec.overrides) {
    const OverrideAsKey k = override_as_key(o);
    if (k.key == "drive.walking") continue;
    if (k.network_or_table_entry)
      not_written += (not_written.empty() ? "" : ", ") + o;
    else if (k.key.starts_with(kWalkingTable))
      walking_keys += k.key.substr(kWalkingTable.size()) + " = " + k.value + "\n";
    else
      keys += k.key + " = " + k.value + "\n";
  }
  if (!keys.empty() || !walking_keys.empty()) t += "# The --set overrides it evolved with.\n" + keys;
  if (!not_written.empty())
    t += "# Overrides of the network or of a table entry, not written as keys (the network below is the "
         "evolved one): " +
         not_written + "\n";
  t += "drive.walking = " + ga::exact_text(r.fastest_drive) + "\n";
  t += r.swimming_network;
  if (!walking_keys.empty()) t += "\n[walking]\n" + walking_keys;
  for (const auto& c : r.connections) {
    t += "\n[[walking.connections]]\nfrom = \"" + neural::to_string(c.from) + "\"\nto = \"" + neural::to_string(c.to) +
         "\"\nside = \"" + (c.contralateral ? "contralateral" : "ipsilateral") +
         "\"\nweight = " + ga::exact_text(c.weight) + "\n";
  }
  return t;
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
