#pragma once
// Scene loader with --set overrides: the input is TOML text; each line "#set KEY=VALUE" (a TOML
// comment, so the parser skips it) is also passed as a --set override, in order.
#include <vector>

#include "animat/scenes/scene.hpp"
#include "entries.hpp"

namespace animat::fuzz {

inline void scene_entry(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = as_text(data, size);
  std::vector<std::string> overrides;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    if (line.starts_with("#set ")) overrides.emplace_back(line.substr(5));
    pos = end + 1;
  }
  try {
    scenes::Scene s = scenes::parse_scene(text, "fuzz.toml", overrides);
    scenes::validate(s);
  } catch (const scenes::SceneError&) {
  }
}

}  // namespace animat::fuzz
