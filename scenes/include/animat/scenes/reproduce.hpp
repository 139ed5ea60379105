#pragma once
// The paper's whole experiment as one resumable job graph (`animat reproduce`): stage (a) runs,
// stage (b) on each stage (a) winner, the biological variants, stage (c) on the best stage (b)
// winner and Table 1's walking runs on Ekeberg's controller and on that swimmer. Each node is a
// job of the batch runner (jobs.hpp) in DIR/<node>/, fed the earlier nodes' best.json files; a
// finished run is never redone, and a run whose spec the graph would now make differently (its
// inputs or settings changed) is stale: reported, and redone only when asked. DIR/campaign.json
// records the plan, each node's state and evaluations, and every invocation's cost.
// docs/evolution.md, section 5.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "animat/engine/mechanics.hpp"
#include "animat/ga/evaluator.hpp"
#include "animat/scenes/jobs.hpp"

namespace animat::scenes::reproduce {

// A campaign that cannot start or go on: bad settings, a directory holding an earlier campaign,
// stale runs without --redo-stale. what() names the node, file or flag and what to do.
struct CampaignError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What one node runs: its runs (seeds S .. S + runs − 1), GA sizes, the --set overrides of its
// stage's scene and, for the walking node, the drive levels.
struct NodeSettings {
  std::size_t runs = 0;
  std::size_t population = 0, children = 0, generations = 0;
  std::vector<std::string> overrides;
  std::vector<double> levels;  // walking only; empty: the stage's own

  friend bool operator==(const NodeSettings&, const NodeSettings&) = default;
};

// The graph's nodes, in the order they run: oscillator, coupling, coupling_bio, feedback,
// walking, oscillator_bio (each is its stage's name). feedback and walking rest on the coupling
// run of the highest fitness that swims and that their stage can be built on, else the
// coupling_bio run chosen so (docs/evolution.md 5.1).
const std::vector<std::string>& node_names();

struct Settings {
  std::string preset = "paper";            // "paper" or "quick": where the node settings started
  bool custom = false;                     // some node setting given explicitly (campaign.json's scale "custom")
  std::uint64_t seed = 1;                  // run k of every node has seed + k − 1
  std::optional<engine::Backend> backend;  // of the swimming stages; unset: the stages' defaults
  std::map<std::string, NodeSettings> nodes;

  friend bool operator==(const Settings&, const Settings&) = default;
};

// The settings of a preset: "paper" (the paper's runs, docs/evolution.md 2.5's GA sizes and
// Table 1's walking settings of 4.3) or "quick" (the whole graph in a couple of minutes on 2
// cores). Throws CampaignError for another name.
Settings preset(const std::string& name);

// A scene override of `--set [NODE:]KEY=VALUE`, the way a second reconstruction (another muscle
// set, say) is run as a campaign: KEY=VALUE joins the overrides of NODE, or without NODE of every
// node whose stage simulates a body (coupling, coupling_bio, feedback, walking: the oscillator
// stages have one segment and no body). It follows the preset's own overrides, so it replaces a
// preset's value of the same key. Throws CampaignError for an unknown node or a text that is not
// KEY=VALUE; the key and value are checked against the scenes by check_settings.
void add_scene_override(Settings& s, const std::string& text);

// Checks the settings against the graph (e.g. coupling needs an oscillator run for each of its
// runs) and every node's overrides against its stage's scene. Throws CampaignError naming the
// flag.
void check_settings(const Settings& s);

// The settings recorded in DIR/campaign.json, if there is one. Throws CampaignError for a file that
// is not a campaign's.
std::optional<Settings> recorded_settings(const std::filesystem::path& dir);

// Who runs this invocation, for campaign.json's cost record.
struct Invocation {
  std::string command;  // the command line as given
  std::size_t threads = 1, ranks = 1;
};

struct CampaignOptions {
  std::filesystem::path dir;
  Settings settings;
  Invocation invocation;
  bool resume = false;      // continue the campaign in dir (a missing or empty dir starts one)
  bool redo_stale = false;  // redo stale runs (their directories are removed first)
  double max_steps = kDefaultMaxSteps;
};

// Runs (or resumes) the campaign on `evaluator` until every node is done or a signal of the
// interrupt module arrives: 0, or the runner's interrupt status (every run keeps its last
// committed generation). Throws CampaignError before anything is touched when dir holds a
// campaign and resume is false, or when a node is stale and redo_stale is false; JobError or
// SceneError as the runner does. campaign.json is written at the start, after every node and at
// the end, this invocation's cost record with it.
int run_campaign(const CampaignOptions& options, ga::Evaluator& evaluator, const jobs::JobHooks& hooks);

}  // namespace animat::scenes::reproduce
