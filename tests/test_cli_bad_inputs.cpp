// The bad-input corpus: one or more hostile inputs of every defect class (crashes, hangs and
// unbounded work, the smaller ones) against every command that reads them. For each: the process
// exits by itself (no signal, no hang: `timeout` would kill it, and its status is then outside
// 1-3), with status 1-3, a message naming the file, key or line, and the output directory exactly
// as it was before (no new file, no temporary left, the old outputs byte for byte).
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli.hpp"
#include "paths.hpp"

using namespace animat;
namespace fs = std::filesystem;

namespace {

// Every case runs under this bound; a hang is killed and fails the exit-status check.
constexpr const char* kTimeout = "timeout -s KILL 60 ";

std::map<std::string, std::string> snapshot(const fs::path& dir) { return test::directory_snapshot(dir); }

// A short run's trace to corrupt: neural only (the segment) and closed loop (the swimmer).
const fs::path& trace_of(const std::string& scene) {
  static std::map<std::string, fs::path> made;
  auto it = made.find(scene);
  if (it != made.end()) return it->second;
  const fs::path dir = test::scratch_dir("bad-inputs-source-" + scene);
  std::string out;
  const int rc = test::run_animat("simulate --scene " + test::shell_quote(test::shipped_scene(scene + ".toml")) +
                                      " --duration 2 --out " + test::shell_quote(dir),
                                  &out);
  EXPECT_EQ(rc, 0) << out;
  return made[scene] = dir / "trace.csv";
}

// The trace text with column `column` of data row `row` (0-based, after the header) set to
// `value`; row -1 is the last row, and `all` rows when all is true. corrupt() starts from a
// shipped scene's short run.
std::string corrupt_text(const std::string& text, const std::string& column, int row, const std::string& value,
                         bool all = false) {
  std::vector<std::string> lines;
  for (std::size_t start = 0; start < text.size();) {
    const std::size_t end = text.find('\n', start);
    lines.push_back(text.substr(start, end - start));
    start = end == std::string::npos ? text.size() : end + 1;
  }
  std::size_t header = 0;
  while (lines[header].rfind("#", 0) == 0) ++header;
  std::vector<std::string> names;
  for (std::size_t s = 0, e; s <= lines[header].size(); s = e + 1) {
    e = lines[header].find(',', s);
    if (e == std::string::npos) e = lines[header].size();
    names.push_back(lines[header].substr(s, e - s));
  }
  std::size_t col = 0;
  while (col < names.size() && names[col] != column) ++col;
  EXPECT_LT(col, names.size()) << column;
  const int rows = static_cast<int>(lines.size() - header - 1);
  for (int r = 0; r < rows; ++r) {
    if (!all && r != (row < 0 ? rows + row : row)) continue;
    std::string& line = lines[header + 1 + static_cast<std::size_t>(r)];
    std::vector<std::string> f;
    for (std::size_t s = 0, e; s <= line.size(); s = e + 1) {
      e = line.find(',', s);
      if (e == std::string::npos) e = line.size();
      f.push_back(line.substr(s, e - s));
    }
    f[col] = value;
    line.clear();
    for (std::size_t k = 0; k < f.size(); ++k) line += (k ? "," : "") + f[k];
  }
  std::string result;
  for (const auto& l : lines) result += l + "\n";
  return result;
}

std::string corrupt(const std::string& scene, const std::string& column, int row, const std::string& value,
                    bool all = false) {
  return corrupt_text(test::read_file(trace_of(scene)), column, row, value, all);
}

std::string repeat(const std::string& s, int n) {
  std::string r;
  for (int i = 0; i < n; ++i) r += s;
  return r;
}

struct BadInput {
  const char* name;
  // Writes the inputs into `dir` and returns the command's arguments; OUT is replaced by the
  // output directory (or a file in it).
  std::function<std::string(const fs::path& dir)> setup;
  std::vector<std::string> expected;  // substrings of the message
};

std::string scene_file(const fs::path& dir, const std::string& text) {
  test::write_file(dir / "scene.toml", text);
  return test::shell_quote(dir / "scene.toml");
}

std::string shipped(const std::string& name) { return test::shell_quote(test::shipped_scene(name)); }

std::string simulate(const std::string& scene, const std::string& more = "") {
  return "simulate --scene " + scene + " " + more + " --out OUT";
}

std::string trace_file(const fs::path& dir, const std::string& text) {
  test::write_file(dir / "trace.csv", text);
  return test::shell_quote(dir / "trace.csv");
}

class CliBadInputs : public ::testing::TestWithParam<BadInput> {};

}  // namespace

TEST_P(CliBadInputs, CleanRefusalAndOutputsUntouched) {
  const BadInput& c = GetParam();
  const fs::path dir = test::scratch_dir(std::string("bad-input-") + c.name);
  const fs::path out = dir / "out";
  fs::create_directories(out);
  // The outputs of an earlier run, which a refused one must leave as they are.
  test::write_file(out / "trace.csv", "old trace\n");
  test::write_file(out / "metrics.json", "{\"old\": true}\n");
  test::write_file(out / "plot.png", "old plot\n");
  const auto before = snapshot(out);

  std::string args = c.setup(dir);
  for (std::size_t at; (at = args.find("OUT")) != std::string::npos;) args.replace(at, 3, out.string());
  std::string output;
  const int rc = test::run_command(kTimeout + test::shell_quote(test::animat_binary()) + " " + args, &output);
  EXPECT_GE(rc, 1) << output;
  EXPECT_LE(rc, 3) << "a signal, a hang (killed) or a usage error: " << output;
  for (const auto& e : c.expected)
    EXPECT_NE(output.find(e), std::string::npos) << "expected \"" << e << "\" in: " << output;
  EXPECT_EQ(snapshot(out), before) << output;
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, CliBadInputs,
    ::testing::Values(
        // --- Class 1: inputs that crashed. Deep TOML nesting of every kind is refused before
        // toml++ recurses into it.
        BadInput{"nested_header",
                 [](const fs::path& d) { return simulate(scene_file(d, "[" + repeat("a.", 20000) + "a]\n")); },
                 {"scene.toml:1:", "nest deeper than 64"}},
        BadInput{"nested_inline_tables",
                 [](const fs::path& d) {
                   return simulate(scene_file(d, "x = " + repeat("{a=", 5000) + "1" + repeat("}", 5000) + "\n"));
                 },
                 {"scene.toml:1:", "nest deeper"}},
        BadInput{"nested_arrays_in_set",
                 [](const fs::path&) {
                   return simulate(shipped("lamprey_swim.toml"),
                                   "--set 'body.trunk.widths_m=" + repeat("[", 5000) + repeat("]", 5000) + "'");
                 },
                 {"--set body.trunk.widths_m", "nest deeper"}},
        BadInput{"nested_array_table_header",
                 [](const fs::path& d) { return simulate(scene_file(d, "\n\n[[" + repeat("b.", 3000) + "b]]\n")); },
                 {"scene.toml:3:", "nest deeper"}},
        // Geometry that aborted inside ODE is outside the physical bounds, refused at load.
        BadInput{
            "tiny_density",
            [](const fs::path&) { return simulate(shipped("lamprey_swim.toml"), "--set body.density_kg_m3=1e-300"); },
            {"body.density_kg_m3 = 1e-300", "[1, 100000]"}},
        BadInput{
            "tiny_limb_width",
            [](const fs::path&) { return simulate(shipped("speed_barrier.toml"), "--set body.limbs.width_m=1e-200"); },
            {"body.limbs.width_m = 1e-200"}},
        BadInput{"tiny_height_in_file",
                 [](const fs::path& d) {
                   return simulate(
                       scene_file(d, "base = " + shipped("lamprey_swim.toml") + "\n[body.trunk]\nheight_m = 1e-300\n"));
                 },
                 {"scene.toml", "body.trunk.height_m = 1e-300"}},
        // Corrupt traces that crashed a plot: every reader refuses non-finite numbers.
        BadInput{"plot_inf_activity",
                 [](const fs::path& d) {
                   return "plot --kind activity --segments 0 --trace " +
                          trace_file(d, corrupt("ekeberg_segment", "mn_left_000", 7, "inf")) + " --out OUT/plot.png";
                 },
                 {"trace.csv:", "mn_left_000", "not a finite number"}},
        BadInput{"plot_minus_inf_time_heatmap",
                 [](const fs::path& d) {
                   return "plot --kind heatmap --trace " + trace_file(d, corrupt("ekeberg_segment", "t_s", 3, "-inf")) +
                          " --out OUT/plot.png";
                 },
                 {"trace.csv:", "t_s"}},
        BadInput{"plot_nan_joint",
                 [](const fs::path& d) {
                   return "plot --kind joints --trace " +
                          trace_file(d, corrupt("lamprey_swim", "joint03_rad", 5, "nan")) + " --out OUT/plot.png";
                 },
                 {"trace.csv:", "joint03_rad"}},
        BadInput{"render_nan_pose",
                 [](const fs::path& d) {
                   return "render --trace " + trace_file(d, corrupt("lamprey_swim", "link02_x_m", 0, "-nan")) +
                          " --out OUT/plot.png";
                 },
                 {"trace.csv:", "link02_x_m"}},

        // --- Class 2: hangs and unbounded work. Step counts: unrepresentable, then over the bound.
        BadInput{
            "dt_wraps_step_count",
            [](const fs::path&) { return simulate(shipped("ekeberg_chain.toml"), "--set simulation.dt_s=1e-300"); },
            {"simulation.dt_s = 1e-300", "steps"}},
        BadInput{"dt_runs_for_days",
                 [](const fs::path&) {
                   return simulate(shipped("lamprey_swim.toml"),
                                   "--set simulation.dt_s=1e-10 --set simulation.sample_interval_s=0.01");
                 },
                 {"simulation.duration_s", "simulation.dt_s = 1e-10", "--max-steps"}},
        BadInput{"duration_long",
                 [](const fs::path&) { return simulate(shipped("ekeberg_segment.toml"), "--duration 50000"); },
                 {"simulation.duration_s = 50000", "steps", "--max-steps"}},
        // Past the step bound on purpose, the trace would not fit on any disk.
        BadInput{"trace_larger_than_disk",
                 [](const fs::path&) {
                   return simulate(shipped("lamprey_swim.toml"),
                                   "--max-steps 1e11 --set simulation.duration_s=99999 --set simulation.dt_s=1e-6 "
                                   "--set simulation.sample_interval_s=1e-6");
                 },
                 {"simulation.sample_interval_s", "MB free"}},
        BadInput{"sweep_grid_total",
                 [](const fs::path&) {
                   return "sweep --scene " + shipped("ekeberg_chain.toml") +
                          " --vary drive.global=0:1:0.005 --vary drive.extra=0:1:0.005 --out OUT";
                 },
                 {"drive.global (201) x drive.extra (201)", "40401 points", "--max-points"}},
        BadInput{"sweep_point_steps",
                 [](const fs::path&) {
                   return "sweep --scene " + shipped("ekeberg_chain.toml") +
                          " --vary simulation.dt_s=1e-3,1e-10 --out OUT";
                 },
                 {"simulation.dt_s = 1e-10", "--max-steps"}},
        BadInput{"render_every_tiny",
                 [](const fs::path&) {
                   return "render --trace " + test::shell_quote(trace_of("lamprey_swim")) +
                          " --every 1e-15 --out OUT/plot.png";
                 },
                 {"more than 200 snapshots", "--every"}},
        BadInput{"render_late_time_every",
                 [](const fs::path& d) {
                   return "render --trace " + trace_file(d, corrupt("lamprey_swim", "t_s", -1, "1e19")) +
                          " --every 1e-12 --out OUT/plot.png";
                 },
                 {"more than 200 snapshots"}},
        BadInput{"render_not_a_body",
                 [](const fs::path& d) {
                   return "render --trace " + trace_file(d, corrupt("lamprey_swim", "link04_y_m", 0, "1e250", true)) +
                          " --out OUT/plot.png";
                 },
                 {"trace.csv", "link positions span"}},
        BadInput{"render_header_link_huge",
                 [](const fs::path& d) {
                   std::string text = test::read_file(trace_of("lamprey_swim"));
                   const std::string line = "# link=3,trunk,0.03,0.02\n";
                   const auto at = text.find(line);
                   EXPECT_NE(at, std::string::npos);
                   if (at != std::string::npos) text.replace(at, line.size(), "# link=3,trunk,1e308,1e308\n");
                   return "render --trace " + trace_file(d, text) + " --out OUT/plot.png";
                 },
                 {"trace.csv"}},
        BadInput{"video_frames",
                 [](const fs::path&) {
                   return "render --trace " + test::shell_quote(trace_of("lamprey_swim")) +
                          " --speed 1e-9 --video OUT/plot.mp4";
                 },
                 {"video frames", "--max-video-frames"}},
        BadInput{"scene_is_a_device",
                 [](const fs::path&) { return simulate("/dev/zero"); },
                 {"/dev/zero", "not a regular file"}},
        BadInput{"scene_is_a_fifo",
                 [](const fs::path& d) {
                   test::run_command("mkfifo " + test::shell_quote(d / "fifo.toml"));
                   return simulate(test::shell_quote(d / "fifo.toml"));
                 },
                 {"fifo.toml", "not a regular file"}},
        BadInput{"base_is_a_device",
                 [](const fs::path& d) { return simulate(scene_file(d, "base = \"/dev/urandom\"\n")); },
                 {"scene.toml", "base = \"/dev/urandom\"", "not a regular file"}},
        BadInput{"scene_too_large",
                 [](const fs::path& d) {
                   fs::path f = d / "huge.toml";
                   test::write_file(f, "");
                   fs::resize_file(f, 17u << 20);  // sparse: the size alone refuses it
                   return simulate(test::shell_quote(f));
                 },
                 {"huge.toml", "at most"}},
        BadInput{"connections_headers",
                 [](const fs::path& d) {
                   return simulate(scene_file(
                       d, repeat("[[neural.connections]]\nfrom = \"EIN\"\nto = \"MN\"\nweight = 1.0\n", 1500)));
                 },
                 {"scene.toml:4001:", "neural.connections", "more than 1000"}},
        BadInput{"connections_inline",
                 [](const fs::path& d) {
                   std::string list;
                   for (int i = 0; i < 50000; ++i)
                     list += std::string(i ? "," : "") + "{from=\"CIN\",to=\"LIN\",weight=-1}";
                   return simulate(scene_file(d, "[neural]\nconnections = [" + list + "]\n"));
                 },
                 {"scene.toml:2:", "neural.connections", "more than 1000"}},
        BadInput{"connections_past_the_bands",
                 [](const fs::path& d) {
                   return simulate(scene_file(
                       d, "[neural]\nsegments = 20\n" +
                              repeat("[[neural.connections]]\nfrom = \"LIN\"\nto = \"EIN\"\nweight = -0.5\n", 17)));
                 },
                 {"scene.toml", "neural.connections[16].to", "at most 16"}},

        // --- Class 4: the smaller ones.
        BadInput{"base_empty",
                 [](const fs::path& d) { return simulate(scene_file(d, "base = \"\"\n")); },
                 {"scene.toml", "base = \"\"", "empty"}},
        BadInput{"base_directory",
                 [](const fs::path& d) {
                   fs::create_directories(d / "scenes.d");
                   return simulate(scene_file(d, "base = \"scenes.d\"\n"));
                 },
                 {"scene.toml", "base = \"scenes.d\"", "directory"}},
        BadInput{"trace_time_decreases",
                 [](const fs::path& d) {
                   return "plot --kind activity --segments 0 --trace " +
                          trace_file(d, corrupt("ekeberg_segment", "t_s", 20, "0.01")) + " --out OUT/plot.png";
                 },
                 {"trace.csv:", "t_s", "not after the previous row"}},
        BadInput{"trace_time_repeats",
                 [](const fs::path& d) {
                   return "render --trace " + trace_file(d, corrupt("lamprey_swim", "t_s", 1, "0")) +
                          " --out OUT/plot.png";
                 },
                 {"trace.csv:", "t_s", "strictly increasing"}},
        BadInput{"trace_time_nan",
                 [](const fs::path& d) {
                   return "render --trace " + trace_file(d, corrupt("lamprey_swim", "t_s", 4, "nan")) +
                          " --out OUT/plot.png";
                 },
                 {"trace.csv:", "t_s"}},
        BadInput{"set_newline",
                 [](const fs::path&) {
                   return simulate(shipped("ekeberg_segment.toml"),
                                   "--set \"$(printf 'drive.global=0.5\\nsimulation.dt_s=1')\"");
                 },
                 {"--set", "drive.global", "control character"}},
        BadInput{"set_carriage_return_in_array",
                 [](const fs::path&) {
                   return simulate(shipped("lamprey_swim.toml"),
                                   "--set \"$(printf 'body.trunk.widths_m=[0.02,\\r0.02]')\"");
                 },
                 {"--set", "body.trunk.widths_m", "control character"}}),
    [](const ::testing::TestParamInfo<BadInput>& p) { return std::string(p.param.name); });

// Huge but finite values are data, not errors: every plot draws them (no integer overflow on the
// way to a pixel or a colour) and exits 0.
TEST(CliBadInputs, HugeFiniteValuesPlot) {
  const fs::path dir = test::scratch_dir("bad-input-huge-values");
  std::string text = corrupt("lamprey_swim", "mn_left_003", 10, "1e308");
  test::write_file(dir / "a.csv", text);
  text = corrupt("lamprey_swim", "joint02_rad", 11, "-1.7e308");
  test::write_file(dir / "b.csv", text);
  // Both signs in one column and row: every difference of two values overflows.
  test::write_file(dir / "c.csv",
                   corrupt_text(corrupt("lamprey_swim", "joint04_rad", 12, "-1.7e308"), "joint04_rad", 13, "1.7e308"));
  test::write_file(dir / "d.csv",
                   corrupt_text(corrupt("lamprey_swim", "mn_left_005", 12, "-1.7e308"), "mn_left_005", 13, "1.7e308"));
  for (const char* kind : {"activity", "heatmap", "joints"})
    for (const char* file : {"a.csv", "b.csv", "c.csv", "d.csv"}) {
      std::string out;
      const int rc = test::run_command(std::string(kTimeout) + test::shell_quote(test::animat_binary()) +
                                           " plot --kind " + kind + " --trace " + test::shell_quote(dir / file) +
                                           " --out " + test::shell_quote(dir / "p.png"),
                                       &out);
      EXPECT_EQ(rc, 0) << kind << " " << file << ": " << out;
    }
  // The same for the table plots: an evolution log and a speed table.
  test::write_file(dir / "log.jsonl",
                   "{\"generation\":0,\"best_fitness\":1e308,\"mean_fitness\":-1e308}\n"
                   "{\"generation\":1,\"best_fitness\":-1.7e308,\"mean_fitness\":1.7e308}\n");
  test::write_file(dir / "speed.csv", "drive,speed_m_s\n1.7e308,1.7e308\n-1.7e308,-1.7e308\n");
  test::write_file(dir / "flat.csv", "drive,speed_m_s\n1.7e308,1.7e308\n1.7e308,1.7e308\n");
  for (const std::string& args :
       {"--log " + test::shell_quote(dir / "log.jsonl"), "--speed-vs-drive " + test::shell_quote(dir / "speed.csv"),
        "--speed-vs-drive " + test::shell_quote(dir / "flat.csv")}) {
    std::string out;
    const int rc = test::run_command(std::string(kTimeout) + test::shell_quote(test::animat_binary()) + " plot " +
                                         args + " --out " + test::shell_quote(dir / "p.png"),
                                     &out);
    EXPECT_EQ(rc, 0) << args << ": " << out;
  }
}
