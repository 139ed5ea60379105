#pragma once
// The stage benchmarks' figures as data (docs/performance.md, "Lanes"): BM_StageLanes records
// evaluations per CPU second per stage, batch, backend and lane width, with the one-at-a-time
// figure of the same run; animat_bench --stage_results=FILE writes them, with the machine they were
// measured on, as JSON (tools/bench/stage_table.py turns the file into the docs' table).
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <tuple>

#include "animat/neural/network.hpp"

namespace animat::bench {

struct StageRate {
  double evals_per_cpu_s = 0.0;         // with the lanes
  double evals_per_cpu_s_lanes1 = 0.0;  // one genome at a time, the same iterations
  double ratio = 0.0;                   // median of the iterations' ratios
  long long evaluations = 0;            // of each path
};

// (stage, batch, backend, lanes) → the last run's figures (Google Benchmark calls a benchmark
// several times while it sizes the iterations; the last call is the measurement).
using StageRateKey = std::tuple<std::string, std::string, std::string, int>;
inline std::map<StageRateKey, StageRate>& stage_rates() {
  static std::map<StageRateKey, StageRate> r;
  return r;
}

inline std::string machine_text() {
  std::ifstream cpu("/proc/cpuinfo");
  std::string model = "unknown";
  for (std::string line; std::getline(cpu, line);)
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  return model;
}

inline std::string json_text(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}

// False when the file cannot be written.
inline bool write_stage_results(const std::string& path, unsigned cpus, const std::string& load) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  std::fprintf(f, "{\n  \"format\": \"animat.stage-rates\",\n  \"version\": 1,\n");
  std::fprintf(f, "  \"machine\": {\"cpu\": %s, \"cpus\": %u, \"update_kernel\": %s, \"load_average\": %s},\n",
               json_text(machine_text()).c_str(), cpus, json_text(std::string(neural::update_kernel_name())).c_str(),
               json_text(load).c_str());
  std::fprintf(f, "  \"rates\": [");
  bool first = true;
  for (const auto& [key, r] : stage_rates()) {
    const auto& [stage, batch, backend, lanes] = key;
    std::fprintf(f,
                 "%s\n    {\"stage\": %s, \"batch\": %s, \"backend\": %s, \"lanes\": %d, \"evaluations\": %lld, "
                 "\"evals_per_cpu_s\": %.6g, \"evals_per_cpu_s_lanes1\": %.6g, \"ratio_to_lanes1\": %.4f}",
                 first ? "" : ",", json_text(stage).c_str(), json_text(batch).c_str(), json_text(backend).c_str(),
                 lanes, r.evaluations, r.evals_per_cpu_s, r.evals_per_cpu_s_lanes1, r.ratio);
    first = false;
  }
  std::fprintf(f, "\n  ]\n}\n");
  return std::fclose(f) == 0;
}

}  // namespace animat::bench
