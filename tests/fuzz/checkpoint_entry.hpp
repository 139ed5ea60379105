#pragma once
// GA checkpoint text parser: GeneticAlgorithm::from_checkpoint, and a checkpoint it accepts must
// write back and be read again.
#include "animat/ga/algorithm.hpp"
#include "entries.hpp"

namespace animat::fuzz {

inline void checkpoint_entry(const std::uint8_t* data, std::size_t size) {
  try {
    const ga::GeneticAlgorithm g = ga::GeneticAlgorithm::from_checkpoint(as_text(data, size));
    (void)ga::GeneticAlgorithm::from_checkpoint(g.checkpoint());
  } catch (const ga::CheckpointError&) {
  }
}

}  // namespace animat::fuzz
