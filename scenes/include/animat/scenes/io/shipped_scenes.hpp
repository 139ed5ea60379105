#pragma once
// Where the scene files shipped with animat are found at run time (scenes/*.toml, scenes/genomes):
// no path of the build machine is compiled into the program, so a build tree or an install can be
// moved. The stages' own scenes and a `base` that is not beside its scene file are looked up here.
#include <filesystem>
#include <string_view>

namespace animat::scenes {

// The environment variable that names the shipped scenes' directory, overriding the search.
inline constexpr const char* kScenesDirVariable = "ANIMAT_SCENES_DIR";

// The first of, in order: $ANIMAT_SCENES_DIR (when set and not empty; it must then be a
// directory); share/animat/scenes in the running executable's directory or one of its three
// nearest ancestors (an install's PREFIX/bin/animat finds PREFIX/share/animat/scenes; the build
// tree links BUILD/share/animat/scenes to the source's scenes/ for every program under BUILD);
// scenes/ in the working directory (a checkout's root). A candidate counts when it holds
// lamprey_swim.toml. Throws SceneError naming every place looked in when none does.
std::filesystem::path shipped_scenes_dir();

// shipped_scenes_dir() / name, e.g. shipped_scene_file("salamander_walk.toml").
std::filesystem::path shipped_scene_file(std::string_view name);

}  // namespace animat::scenes
