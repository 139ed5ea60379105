#pragma once
// A run directory's checkpoint: the envelope (scenes::jobs::parse_checkpoint), then what it
// carries, the stage spec (StageSpec::from_bytes) and the GA's own text
// (GeneticAlgorithm::from_checkpoint); an input that starts as the GA's text is read as that
// alone. Each text is tried as it is and sealed again (its end line recomputed), so that a
// mutation behind a checksum still reaches the readers of the sections. Whatever is accepted
// must write back and read again to the same value; a refusal of its own output is a bug, so it
// is not caught.
#include <stdexcept>
#include <string>

#include "animat/ga/algorithm.hpp"
#include "animat/ga/hash.hpp"
#include "animat/scenes/jobs.hpp"
#include "animat/scenes/problem.hpp"
#include "entries.hpp"

namespace animat::fuzz {

// The text with its last line replaced by the end line that vouches for the rest.
inline std::string sealed(std::string_view text) {
  const auto last = text.size() < 2 ? std::string_view::npos : text.rfind('\n', text.size() - 2);
  const std::string body(last == std::string_view::npos ? std::string_view() : text.substr(0, last + 1));
  return body + "end " + std::to_string(body.size()) + " " + ga::hex64(ga::fnv1a64(body)) + "\n";
}

inline void ga_checkpoint_entry(std::string_view text) {
  for (const std::string& t : {std::string(text), sealed(text)}) {
    std::string written;
    try {
      written = ga::GeneticAlgorithm::from_checkpoint(t).checkpoint();
    } catch (const ga::CheckpointError&) {
      continue;
    }
    if (ga::GeneticAlgorithm::from_checkpoint(written).checkpoint() != written)
      throw std::logic_error("GA checkpoint: written back, it reads as another state");
  }
}

inline void checkpoint_entry(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = as_text(data, size);
  if (text.starts_with("animat-ga-checkpoint")) return ga_checkpoint_entry(text);
  for (const std::string& t : {std::string(text), sealed(text)}) {
    scenes::jobs::RunCheckpoint c;
    try {
      c = scenes::jobs::parse_checkpoint(t, "fuzz.checkpoint");
    } catch (const scenes::jobs::JobError&) {
      continue;
    }
    if (scenes::jobs::parse_checkpoint(scenes::jobs::checkpoint_text(c), "fuzz.checkpoint (written back)") != c)
      throw std::logic_error("checkpoint: written back, it reads as another envelope");
    try {
      const scenes::StageSpec spec = scenes::StageSpec::from_bytes(c.spec);
      if (scenes::StageSpec::from_bytes(spec.to_bytes()) != spec)
        throw std::logic_error("checkpoint: its spec, written back, reads as another spec");
    } catch (const scenes::SceneError&) {
    }
    ga_checkpoint_entry(c.ga);
  }
}

}  // namespace animat::fuzz
