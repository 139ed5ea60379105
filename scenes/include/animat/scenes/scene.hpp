#pragma once
// A scene: everything one evaluation needs, resolved from built-in defaults (docs/model-neural.md,
// docs/model-mechanics.md), a TOML scene file (optionally inheriting a `base` file) and command-line overrides, then
// validated. The schema (every key, its type, unit, default, range and source tag) lives in schema.hpp.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "animat/engine/body.hpp"
#include "animat/engine/mechanics.hpp"
#include "animat/engine/medium.hpp"
#include "animat/neural/analysis.hpp"
#include "animat/neural/cpg.hpp"
#include "animat/neural/walking.hpp"

namespace animat::scenes {

// Bad scene input: a syntax error, an unknown key, a wrong type, a value out of range, a missing
// file. what() is one line: "<file>: <dotted.key> = <value>: <what is allowed>". The same parts
// apart, where the error knows them, for callers that show them their own way (the Python module).
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
  SceneError(const std::string& message, std::string key_at_fault, std::string in_file, int at_line = 0)
      : std::runtime_error(message), key(std::move(key_at_fault)), file(std::move(in_file)), line(at_line) {}
  std::string key;   // the dotted key at fault, e.g. "drive.global"; "" when not about one key
  std::string file;  // the scene file, or where an override came from ("--set"); "" when unknown
  int line = 0;      // 1-based line in `file`; 0 when unknown
};

struct SimulationParams {
  double duration_s = 10.0;          // simulated time, s [I] (numerics: measure after ≥ 2-3 s)
  double dt_s = 0.0005;              // fixed step, s: forward Euler at 0.5 ms (numerics [I])
  double sample_interval_s = 0.005;  // trace.csv row spacing, s; a whole multiple of dt_s [I]
};

struct InitialParams {
  // ξ+ given to the left EIN and CIN of every segment at t = 0 to break the left/right symmetry
  // (numerics [I]); dimensionless, 0 = no kick.
  double kick_left = 1.0;
};

// What the CPG drives: nothing (a neural-only scene), the lamprey's 10-link trunk, or the
// salamander (the same trunk plus four limbs).
enum class BodyKind { None, Lamprey, Salamander };
const char* to_string(BodyKind kind);

// Which controller drives the body: Ekeberg's swimming CPG alone (the lamprey), or the
// salamander's swimming + walking CPG (needs the salamander body).
enum class ControllerKind { Lamprey, Salamander };
const char* to_string(ControllerKind kind);

// The wiring keys (wiring.*): which MN segment drives each trunk joint (the wiring itself:
// wiring.hpp).
struct WiringParams {
  // Trunk joint j (0-based) takes its left/right MN outputs from segment
  // first_segment + j·segment_stride: paper §3.2 [I] "joint j ← segment 10·j" (1-based), i.e.
  // 9, 19, …, 89 in 0-based segments.
  int first_segment = 9;
  int segment_stride = 10;
  // Put one edge-cell pair at each trunk joint's segment (paper §3.3 [I]); their connections
  // come from the CPG parameters (neural.edge_cells).
  bool edge_cells_at_joints = false;
};

// The MN segment of every trunk joint, after validating that it exists in a chain of
// `segments`. Throws std::invalid_argument naming the wiring key.
std::vector<int> joint_segments(const WiringParams& params, int trunk_joints, int segments);

// The walking CPG as a scene gives it (keys walking.*).
struct WalkingSceneParams {
  // Trunk joints 0 .. anterior_joints − 1 (0-based) are the anterior (girdle) region the anterior
  // oscillator drives; the rest, to the tail, the posterior region. The paper does not say where
  // the split lies; 4 (joints 0-3, from the forelimb joint to the hindlimb joint) is our choice.
  int anterior_joints = 4;
  // ξ+ given at t = 0 to the left EIN, CIN and LIN of the anterior oscillator (the paper's
  // asymmetric initial state for walking), dimensionless; 0 = none.
  double kick_left = 1.0;
  // The evolved connections; by default the hand-picked controller below.
  std::vector<neural::WalkingConnection> connections = hand_picked_walking_connections();

  // A walking controller chosen by hand (not evolved) so that the salamander scenes step before
  // any evolution (docs/model-neural.md, "The walking CPG"): each oscillator's EIN excites its
  // girdle's ipsilateral flexor and contralateral extensor (so a foot is on the ground while the
  // EINs of its side fire, and left and right alternate) and the ipsilateral trunk MNs of its
  // region, its CIN inhibits the contralateral trunk MNs; the brainstem gives the flexors a tonic
  // bias; the anterior and posterior EINs excite each other's contralateral EIN, so fore and hind
  // oscillate in antiphase (a trot).
  static std::vector<neural::WalkingConnection> hand_picked_walking_connections();
};

// The brainstem plan of a salamander scene: the two pathways, the limb hold, and an optional
// switch to a second plan during the run (walk, then swim).
struct SalamanderDriveParams {
  double walking = 0.0;            // drive.walking, dimensionless
  double walking_asymmetry = 0.0;  // drive.walking_asymmetry: + left, − right, dimensionless; kept after a switch
  double limb_flexor = 0.0;        // drive.limb_flexor: ξ+ input to every limb flexor MN, dimensionless
  bool walking_silent = false;  // drive.walking_silent: the walking oscillators held silent (neural::SalamanderDrive)
  double switch_time_s = 0.0;   // s; > 0: from this time the after_* levels apply; 0: no switch
  double after_global = 0.0;    // drive.after_switch.global (the swimming pathway's drive.global)
  double after_walking = 0.0;   // drive.after_switch.walking
  double after_limb_flexor = 0.0;     // drive.after_switch.limb_flexor
  bool after_walking_silent = false;  // drive.after_switch.walking_silent
};

struct Scene {
  std::filesystem::path path;  // the scene file as named by the caller ("" for built-in)
  std::string description;     // free text from the file
  neural::CpgParams cpg;       // network: segments, unit table, connections, drive weights, edge cells
  neural::Drive drive;         // brainstem drive plan (drive.global/extra/extra_segments/asymmetry)
  SimulationParams simulation;
  InitialParams initial;
  neural::AnalysisParams analysis;
  // Closed loop (ignored when body_kind is None).
  BodyKind body_kind = BodyKind::None;
  engine::BodyParams body = engine::lamprey_body_params();
  engine::Medium medium = engine::water_medium();
  engine::Backend backend = engine::Backend::Ode;
  engine::MechanicsOptions mechanics;
  WiringParams wiring;
  ControllerKind controller = ControllerKind::Lamprey;
  WalkingSceneParams walking;  // controller.kind = salamander only
  SalamanderDriveParams
      salamander_drive;  // drive.walking, drive.limb_flexor, drive.switch_time_s, drive.after_switch.*
  bool closed_loop() const { return body_kind != BodyKind::None; }
  // Where each key that is not at its built-in default was last set: a file path or "--set".
  std::map<std::string, std::string> origin;
};

// A scene with every built-in default (no file): the 100-segment Ekeberg chain.
Scene default_scene();

// Reads and validates a scene file, then applies `overrides` ("dotted.key=value", in order, each
// parsed with the key's type) and validates the result. Throws SceneError.
Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

// A scene file is a small hand-written text; a bigger one is a mistake (or /dev/zero) and is
// refused before it is read. Every reader of a scene file applies this bound.
inline constexpr std::uintmax_t kMaxSceneFileBytes = 16u << 20;  // 16 MiB: the shipped scenes are 1-3 KB
// The text of a scene file, refused unless it is a regular file of at most kMaxSceneFileBytes
// (io::read_file). Throws SceneError naming the file.
std::string read_scene_file(const std::filesystem::path& file);

// The same from TOML text; `name` stands for the file in messages and for resolving `base`.
Scene parse_scene(std::string_view toml_text, const std::string& name, const std::vector<std::string>& overrides = {});

// The scene text with every `base` merged in and no `base` key left (a text without one is
// returned as it is): the same scene whatever directory it is read from and whatever the base
// files hold later. Throws SceneError as
// parse_scene; the file form reads with load_scene's checks (size bound, regular file).
std::string resolved_scene_toml(std::string_view toml_text, const std::string& name);
std::string resolved_scene_file(const std::filesystem::path& file);

// Applies one "dotted.key=value" override to a scene and re-validates it. Throws SceneError;
// `origin` names where the assignment came from in messages and in Scene::origin.
void apply_override(Scene& scene, const std::string& assignment, const std::string& origin = "--set");

// Applies overrides in order, each checked on its own (key, type, range), then validates the
// scene once: the cross-key checks see every override, so their order does not matter (one
// apply_override per assignment would check a half-applied list). Throws SceneError.
void apply_overrides(Scene& scene, const std::vector<std::string>& assignments, const std::string& origin = "--set");

// Cross-key checks (sample interval vs dt, extents vs chain length, ...). Throws SceneError.
// A run of fewer than two trace samples is refused: nothing could be measured.
void validate(const Scene& scene);

// Steps beyond this cannot be counted exactly (doubles stop at 2^53); validate() refuses them.
inline constexpr double kMaxRepresentableSteps = 1e15;
// The default bound on one run's steps: 1e7 is 10^4 s of model time at dt = 1 ms, a few minutes of
// the closed-loop swimmer on one core and a trace of about 4 GB at the usual 5 ms sampling. Longer
// runs are refused unless the command is told otherwise (--max-steps).
inline constexpr double kDefaultMaxSteps = 1e7;

// Throws SceneError naming simulation.duration_s and simulation.dt_s when the run takes more than
// `max_steps` steps; `flag` is how the user raises the bound, for the message.
void check_step_budget(const Scene& scene, double max_steps, const std::string& flag);

// A run asked to be shorter than analysis.settle_s still gives its metrics: the analysis window
// becomes the second half of the run (settle_s = duration / 2, past the start-up transient of
// the initial kick). Returns the one-line warning naming analysis.settle_s, or none if the
// window was already inside the run.
std::optional<std::string> fit_analysis_window(Scene& scene);

}  // namespace animat::scenes
