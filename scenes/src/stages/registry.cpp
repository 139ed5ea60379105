// The registry of stages: the built-in ones in evolution order (one line each), then those a
// test or a study adds with register_stage. docs/evolution.md, "Adding a stage".
#include <mutex>

#include "common.hpp"

namespace animat::scenes {
namespace evolution {
// One factory per stage file.
std::unique_ptr<EvolutionStage> make_oscillator_stage();
std::unique_ptr<EvolutionStage> make_coupling_stage();
std::unique_ptr<EvolutionStage> make_feedback_stage();
std::unique_ptr<EvolutionStage> make_oscillator_bio_stage();
std::unique_ptr<EvolutionStage> make_coupling_bio_stage();
std::unique_ptr<EvolutionStage> make_walking_stage();
}  // namespace evolution

namespace {

struct Registry {
  std::mutex mutex;
  std::vector<std::unique_ptr<EvolutionStage>> list;
};

Registry& registry() {
  // Built on first use and kept for the program's life (a stage outlives every model of it).
  static Registry* const r = [] {
    auto* x = new Registry;
    x->list.push_back(evolution::make_oscillator_stage());
    x->list.push_back(evolution::make_coupling_stage());
    x->list.push_back(evolution::make_feedback_stage());
    x->list.push_back(evolution::make_oscillator_bio_stage());
    x->list.push_back(evolution::make_coupling_bio_stage());
    x->list.push_back(evolution::make_walking_stage());
    return x;
  }();
  return *r;
}

}  // namespace

std::vector<const EvolutionStage*> evolution_stages() {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<const EvolutionStage*> out;
  for (const auto& s : r.list) out.push_back(s.get());
  return out;
}

const EvolutionStage* find_stage(const std::string& name) {
  for (const EvolutionStage* s : evolution_stages())
    if (s->name() == name) return s;
  return nullptr;
}

const EvolutionStage& stage_named(const std::string& name) {
  if (const EvolutionStage* s = find_stage(name)) return *s;
  std::string all;
  for (const EvolutionStage* s : evolution_stages()) all += (all.empty() ? "" : ", ") + s->name();
  throw SceneError(evolution::stage_error(name, "unknown stage; allowed: " + all));
}

void register_stage(std::unique_ptr<EvolutionStage> stage) {
  if (!stage) throw SceneError("register_stage: no stage");
  if (find_stage(stage->name())) throw SceneError(evolution::stage_error(stage->name(), "already registered"));
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  r.list.push_back(std::move(stage));
}

}  // namespace animat::scenes
