#pragma once
// best.json reader: scenes::GenomeFile::from_json. A genome it accepts must write back (to_json)
// and read again to the same text; a refusal of its own output is a bug, so it is not caught.
#include <stdexcept>
#include <string>

#include "animat/scenes/problem.hpp"
#include "entries.hpp"

namespace animat::fuzz {

inline void genome_entry(const std::uint8_t* data, std::size_t size) {
  std::string written;
  try {
    written = scenes::GenomeFile::from_json(std::string(as_text(data, size)), "fuzz.json").to_json();
  } catch (const scenes::SceneError&) {
    return;
  }
  if (scenes::GenomeFile::from_json(written, "fuzz.json (written back)").to_json() != written)
    throw std::logic_error("best.json: written back, it reads as another genome");
}

}  // namespace animat::fuzz
