#include "animat/scenes/io/shipped_scenes.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "animat/scenes/scene.hpp"

namespace animat::scenes {
namespace {

namespace fs = std::filesystem;

constexpr const char* kMarker = "lamprey_swim.toml";  // a scene every release ships
// Folders above the program looked in: build/tools/animat reaches build/, PREFIX/bin/animat the
// prefix; the Python module's library (build/tools/python/animat/_animat.so, or
// PREFIX/lib/pythonX.Y/dist-packages/animat/_animat.so) needs five.
constexpr int kImageAncestors = 5;

bool holds_scenes(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / kMarker, ec);
}

fs::path find_scenes_dir() {
  if (const char* env = std::getenv(kScenesDirVariable); env && *env) {
    const fs::path dir = env;
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
      throw SceneError(std::string(kScenesDirVariable) + "=" + dir.string() +
                       ": not a directory (it names where the shipped scene files are)");
    return dir;
  }
  std::vector<fs::path> looked;
  std::error_code ec;
  // The executable, then the shared object holding this code when it is not the executable (the
  // Python module): share/animat/scenes beside each or in a folder above it.
  std::vector<fs::path> images;
  if (const fs::path exe = fs::read_symlink("/proc/self/exe", ec); !ec) images.push_back(exe);
  static const char anchor = 0;  // an object of this library, to ask which file holds it
  Dl_info info{};
  if (dladdr(&anchor, &info) != 0 && info.dli_fname && *info.dli_fname) {
    const fs::path image = fs::weakly_canonical(info.dli_fname, ec);
    if (!ec && (images.empty() || image != images.front())) images.push_back(image);
  }
  for (const fs::path& image : images) {
    fs::path at = image.parent_path();
    for (int i = 0; i <= kImageAncestors && !at.empty(); ++i) {
      const fs::path candidate = at / "share" / "animat" / "scenes";
      if (holds_scenes(candidate)) return candidate;
      looked.push_back(candidate);
      if (at == at.parent_path()) break;
      at = at.parent_path();
    }
  }
  const fs::path cwd = fs::current_path(ec);
  if (!ec) {
    const fs::path candidate = cwd / "scenes";
    if (holds_scenes(candidate)) return candidate;
    looked.push_back(candidate);
  }
  std::string where;
  for (const auto& p : looked) where += (where.empty() ? "" : ", ") + p.string();
  throw SceneError("the shipped scene files were not found (no " + std::string(kMarker) + " in " + where + "); set " +
                   kScenesDirVariable + " to the scenes/ folder of animat");
}

}  // namespace

fs::path shipped_scenes_dir() {
  // Found once per process: the search reads the file system, and the answer does not change.
  static std::mutex mutex;
  static std::optional<fs::path> found;
  const std::lock_guard lock(mutex);
  if (!found) found = find_scenes_dir();
  return *found;
}

fs::path shipped_scene_file(std::string_view name) { return shipped_scenes_dir() / name; }

}  // namespace animat::scenes
