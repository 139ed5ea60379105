// campaign.json and the node directories of an `animat reproduce` campaign, read back for the
// report: every field checked with its type, a bad one named with its file.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "animat/scenes/io/read_file.hpp"
#include "animat/scenes/jobs.hpp"
#include "animat/scenes/report.hpp"

namespace animat::scenes::report {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr std::uintmax_t kMaxCampaignBytes = 16u << 20;  // a few kB in practice

struct Reader {
  std::string file;
  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    throw ReportError(file + ": " + field + ": " + problem);
  }
  const json& at(const json& j, const std::string& key, const std::string& where) const {
    const std::string field = where.empty() ? key : where + "." + key;
    if (!j.is_object()) fail(where.empty() ? "(top level)" : where, "expected an object");
    const auto it = j.find(key);
    if (it == j.end()) fail(field, "missing");
    return *it;
  }
  std::string text(const json& j, const std::string& key, const std::string& where) const {
    const json& v = at(j, key, where);
    if (v.is_string()) return v.get<std::string>();
    // A command may be recorded as its argument list.
    if (v.is_array() && std::all_of(v.begin(), v.end(), [](const json& a) { return a.is_string(); })) {
      std::string out;
      for (const auto& a : v) out += (out.empty() ? "" : " ") + a.get<std::string>();
      return out;
    }
    fail(where.empty() ? key : where + "." + key, "expected a string");
  }
  std::uint64_t count(const json& j, const std::string& key, const std::string& where) const {
    const json& v = at(j, key, where);
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0))
      fail(where.empty() ? key : where + "." + key, "expected a whole number ≥ 0");
    return v.get<std::uint64_t>();
  }
  double number(const json& j, const std::string& key, const std::string& where) const {
    const json& v = at(j, key, where);
    if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0.0)
      fail(where.empty() ? key : where + "." + key, "expected a finite number ≥ 0");
    return v.get<double>();
  }
  const json& array(const json& j, const std::string& key, const std::string& where) const {
    const json& v = at(j, key, where);
    if (!v.is_array()) fail(where.empty() ? key : where + "." + key, "expected an array");
    return v;
  }
};

CampaignNode read_node(const Reader& r, const json& j, const std::string& where) {
  CampaignNode n;
  n.name = r.text(j, "name", where);
  n.stage = r.text(j, "stage", where);
  n.state = r.text(j, "state", where);
  const json& runs = r.array(j, "runs", where);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!runs[i].is_number_unsigned())
      r.fail(where + ".runs[" + std::to_string(i) + "]", "expected a seed (a whole number ≥ 0)");
    n.runs.push_back(runs[i].get<std::uint64_t>());
  }
  n.population = r.count(j, "population", where);
  n.children = r.count(j, "children", where);
  n.generations = r.count(j, "generations", where);
  n.evaluations = r.count(j, "evaluations", where);
  const json& in = r.at(j, "inputs", where);
  if (!in.is_object()) r.fail(where + ".inputs", "expected an object of seed: best.json path or \"ekeberg\"");
  for (const auto& [seed, path] : in.items()) {
    if (!path.is_string())
      r.fail(where + ".inputs." + seed, "expected a best.json path relative to the directory, or \"ekeberg\"");
    n.inputs.emplace_back(seed, path.get<std::string>());
  }
  if (const auto it = j.find("overrides"); it != j.end()) {
    if (!it->is_array()) r.fail(where + ".overrides", "expected an array of \"key=value\" strings");
    for (std::size_t i = 0; i < it->size(); ++i) {
      if (!(*it)[i].is_string())
        r.fail(where + ".overrides[" + std::to_string(i) + "]", "expected a \"key=value\" string");
      n.overrides.push_back((*it)[i].get<std::string>());
    }
  }
  return n;
}

}  // namespace

const std::string* CampaignNode::input(std::uint64_t seed) const {
  for (const auto& [s, p] : inputs)
    if (s == std::to_string(seed)) return &p;
  return nullptr;
}

const CampaignNode* Campaign::node(std::string_view name) const {
  for (const auto& n : nodes)
    if (n.name == name) return &n;
  return nullptr;
}

Campaign read_campaign(const fs::path& file) {
  const Reader r{file.string()};
  std::string text;
  try {
    text = io::read_file(file, kMaxCampaignBytes, "campaign file");
  } catch (const io::ReadError& e) {
    throw ReportError(e.what());
  }
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw ReportError(r.file + ": not JSON (" + e.what() + ")");
  }
  Campaign c;
  c.format = r.text(j, "format", "");
  if (c.format != kCampaignFormat)
    r.fail("format", "\"" + c.format + "\"; this report reads \"" + std::string(kCampaignFormat) + "\"");
  c.scale = r.text(j, "scale", "");
  c.seed = r.count(j, "seed", "");
  c.backend = r.text(j, "backend", "");
  c.command = r.text(j, "command", "");
  const json& nodes = r.array(j, "nodes", "");
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    c.nodes.push_back(read_node(r, nodes[i], "nodes[" + std::to_string(i) + "]"));
    for (std::size_t k = 0; k + 1 < c.nodes.size(); ++k)
      if (c.nodes[k].name == c.nodes.back().name)
        r.fail("nodes[" + std::to_string(i) + "].name", "\"" + c.nodes.back().name + "\" appears twice");
  }
  const json& inv = r.array(j, "invocations", "");
  for (std::size_t i = 0; i < inv.size(); ++i) {
    const std::string w = "invocations[" + std::to_string(i) + "]";
    Invocation v;
    v.wall_s = r.number(inv[i], "wall_s", w);
    v.cpu_s = r.number(inv[i], "cpu_s", w);
    v.peak_rss_kb = r.count(inv[i], "peak_rss_kb", w);
    v.threads = r.count(inv[i], "threads", w);
    v.ranks = r.count(inv[i], "ranks", w);
    v.machine = r.text(inv[i], "machine", w);
    v.evaluations = r.count(inv[i], "evaluations", w);
    c.invocations.push_back(std::move(v));
  }
  const json& t = r.at(j, "totals", "");
  c.wall_s = r.number(t, "wall_s", "totals");
  c.cpu_s = r.number(t, "cpu_s", "totals");
  c.peak_rss_kb = r.count(t, "peak_rss_kb", "totals");
  c.evaluations = r.count(t, "evaluations", "totals");
  return c;
}

const std::vector<std::string>& node_names() {
  static const std::vector<std::string> names{"oscillator",   "coupling", "oscillator_bio",
                                              "coupling_bio", "feedback", "walking"};
  return names;
}

std::size_t NodeResults::finished() const {
  return static_cast<std::size_t>(
      std::count_if(runs.begin(), runs.end(), [](const RunResult& r) { return r.best.has_value(); }));
}

const RunResult* NodeResults::fittest() const {
  const RunResult* best = nullptr;
  for (const auto& r : runs)
    if (r.best && (!best || r.best->fitness > best->best->fitness)) best = &r;
  return best;
}

const NodeResults& CampaignResults::node(std::string_view name) const {
  for (const auto& n : nodes)
    if (n.name == name) return n;
  throw ReportError("no node \"" + std::string(name) + "\" in the report (known: oscillator, coupling, ...)");
}

CampaignResults read_campaign_results(const fs::path& dir) {
  CampaignResults out;
  out.dir = dir;
  out.campaign = read_campaign(dir / "campaign.json");
  for (const std::string& name : node_names()) {
    NodeResults n;
    n.name = name;
    n.node = out.campaign.node(name);
    if (n.node)
      for (const std::uint64_t seed : n.node->runs) {
        RunResult r;
        r.seed = seed;
        r.dir = dir / name / ("run_" + std::to_string(seed));
        const fs::path best = r.dir / "best.json";
        if (!fs::exists(best)) {
          r.missing = "no best.json";
        } else {
          try {
            r.best = GenomeFile::read(best);
          } catch (const std::exception& e) {
            r.missing = e.what();
          }
        }
        n.runs.push_back(std::move(r));
      }
    out.nodes.push_back(std::move(n));
  }
  const NodeResults& walking = out.node("walking");
  if (walking.finished() == 0) {
    out.walking_missing = walking.node ? "no finished run" : "not in campaign.json";
  } else {
    try {
      out.walking = read_table1_runs(dir / "walking");
    } catch (const std::exception& e) {
      out.walking_missing = e.what();
    }
  }
  return out;
}

}  // namespace animat::scenes::report
