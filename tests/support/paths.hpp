#pragma once
// Where tests find the source tree (shipped scenes), scratch folders, files and shell commands.
// Needs none of animat's libraries; running the animat executable is cli.hpp's (CLI tests only).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace animat::test {
std::filesystem::path source_dir();
// A fresh, empty scratch directory under the test's temporary folder.
std::filesystem::path scratch_dir(const std::string& name);
// Runs a shell command, returns its exit status; stdout+stderr captured into `output`.
int run_command(const std::string& command, std::string* output = nullptr);
// The path in single quotes, for a shell command line.
std::string shell_quote(const std::filesystem::path& p);
// A shipped scene file, scenes/<name>.
std::filesystem::path shipped_scene(const std::string& name);
// Whole file as bytes ("" if it cannot be read); and the reverse.
std::string read_file(const std::filesystem::path& p);
void write_file(const std::filesystem::path& p, const std::string& text);
// Every file directly in `dir`, by name, with a digest of its bytes (size and hash, printable
// when a comparison fails): what a refused command must leave as it was.
std::map<std::string, std::string> directory_snapshot(const std::filesystem::path& dir);
// Names of the files in `dir` that are temporaries of scenes::PendingFile ("<name>.tmp.<pid>.<n>"),
// sorted: empty once every output is committed or abandoned.
std::vector<std::string> temporaries_in(const std::filesystem::path& dir);
}  // namespace animat::test
