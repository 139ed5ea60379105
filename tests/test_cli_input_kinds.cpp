// Every input surface of the scene, trace, table and batch commands (evolve's scene, base, --from
// and checkpoint; table1's swimming scene and its runs' best.json; reproduce's campaign.json) against the inputs that
// are not a file to read: a FIFO (no writer ever opens it: a reader that opened it blocking would hang), a device
// (/dev/zero: endless), a directory, and a regular file past the input's size bound (sparse: its size alone must refuse
// it). Each case must exit by itself (a time limit kills a hang, whose status then fails the check) with status 1-3,
// name the file and the reason, and leave the output directory byte for byte as it was. Also the integer options'
// decimal reading, --out "", and --set lists whose checks must not depend on their order.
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

constexpr const char* kTimeout = "timeout -s KILL 60 ";

std::map<std::string, std::string> snapshot(const fs::path& dir) { return test::directory_snapshot(dir); }

std::string q(const fs::path& p) { return test::shell_quote(p); }

int animat(const std::string& args, std::string* out) {
  return test::run_command(kTimeout + q(test::animat_binary()) + " " + args, out);
}

struct Surface {
  const char* name;
  std::uintmax_t limit;  // the input's size bound in bytes
  // The arguments reading `input` (OUT: the output directory); may write helper files into dir.
  std::function<std::string(const fs::path& input, const fs::path& dir)> args;
  // Where the input must sit, when the command finds it inside a directory it is given.
  const char* inside = nullptr;
  // A trace reader takes a run directory for its trace.csv: a directory is refused for its lack.
  const char* directory_reason = "not a regular file (a directory)";
  // The start of the oversize file, for a reader that bounds the rest by what its start says.
  const char* head = "";
};

// An envelope's start up to the GA's dimension line: a bound of about 0.25 MB follows from it.
constexpr const char* kCheckpointHead =
    "animat-run-checkpoint 2\nstage oscillator_bio\nspec 2\n{}\nlog 0 0000000000000000\nga 100\n"
    "animat-ga-checkpoint 1\npopulation 4\nchildren 2\np_xover 0.5\np_mut 0.1\nmutation_range 0.1\n"
    "generations 1\nselection_pressure 1.5\nseed 1\ndimension 3\n";

std::string shipped(const std::string& name) { return q(test::shipped_scene(name)); }

const std::vector<Surface>& surfaces() {
  static const std::vector<Surface> s = {
      {"simulate_scene", 16u << 20,
       [](const fs::path& p, const fs::path&) { return "simulate --scene " + q(p) + " --out OUT"; }},
      {"simulate_base", 16u << 20,
       [](const fs::path& p, const fs::path& d) {
         test::write_file(d / "scene.toml", "base = \"" + p.string() + "\"\n");
         return "simulate --scene " + q(d / "scene.toml") + " --out OUT";
       }},
      {"simulate_genome", 88u << 20,
       [](const fs::path& p, const fs::path&) { return "simulate --genome " + q(p) + " --out OUT"; }},
      {"save_scene_genome", 88u << 20,
       [](const fs::path& p, const fs::path&) { return "simulate --genome " + q(p) + " --save-scene OUT/x.toml"; }},
      {"sweep_scene", 16u << 20,
       [](const fs::path& p, const fs::path&) {
         return "sweep --scene " + q(p) + " --vary drive.global=0.5,1 --out OUT";
       }},
      {"response_scene", 16u << 20,
       [](const fs::path& p, const fs::path&) { return "response --scene " + q(p) + " --out OUT"; }},
      {"compare_scene", 16u << 20,
       [](const fs::path& p, const fs::path&) { return "compare --scene " + q(p) + " --out OUT"; }},
      {"render_trace", 16ull << 30,
       [](const fs::path& p, const fs::path&) { return "render --trace " + q(p) + " --out OUT/strip.png"; }, nullptr,
       "is a directory without a trace.csv"},
      {"plot_trace", 16ull << 30,
       [](const fs::path& p, const fs::path&) { return "plot --kind joints --trace " + q(p) + " --out OUT/plot.png"; },
       nullptr, "is a directory without a trace.csv"},
      {"plot_log", 256u << 20,
       [](const fs::path& p, const fs::path&) { return "plot --log " + q(p) + " --out OUT/plot.png"; }},
      {"plot_speed_table", 256u << 20,
       [](const fs::path& p, const fs::path&) { return "plot --speed-vs-drive " + q(p) + " --out OUT/plot.png"; }},
      {"plot_sweep", 256u << 20,
       [](const fs::path& p, const fs::path&) { return "plot --speed-vs-frequency " + q(p) + " --out OUT/plot.png"; }},
      {"analyze_sweep", 256u << 20,
       [](const fs::path& p, const fs::path&) { return "analyze --speed-at-wave " + q(p); }},
      {"evolve_scene", 16u << 20,
       [](const fs::path& p, const fs::path&) {
         return "evolve --stage oscillator_bio --seed 1 --scene " + q(p) + " --out OUT/job";
       }},
      {"evolve_base", 16u << 20,
       [](const fs::path& p, const fs::path& d) {
         test::write_file(d / "scene.toml", "base = \"" + p.string() + "\"\n");
         return "evolve --stage oscillator_bio --seed 1 --scene " + q(d / "scene.toml") + " --out OUT/job";
       }},
      {"evolve_from", 4u << 20,
       [](const fs::path& p, const fs::path&) {
         return "evolve --stage coupling_bio --seed 1 --from " + q(p) + " --out OUT/job";
       }},
      // The run directory's checkpoint, resumed: 1 MiB is past the bound its own start sets
      // (about 0.25 MB), far below any fixed bound.
      {"evolve_checkpoint", 1u << 20,
       [](const fs::path& p, const fs::path&) {
         return "evolve --resume --seed 1 --out " + q(p.parent_path().parent_path());
       },
       "job/run_1/checkpoint", "not a regular file (a directory)", kCheckpointHead},
      // CLI11 checks that the file exists and is not a directory before animat reads it.
      {"table1_swimming_scene", 16u << 20,
       [](const fs::path& p, const fs::path&) {
         return "table1 --runs OUT/b --evolve --population 3 --generations 1 --seed 7 --ekeberg-runs 0 "
                "--evolved-runs 1 --levels 0.5 --swimming-scene " +
                q(p);
       },
       nullptr, "File is actually a directory"},
      // A batch's run directory: its best.json is the table's input.
      {"table1_runs_best", 88u << 20,
       [](const fs::path& p, const fs::path&) { return "table1 --runs " + q(p.parent_path().parent_path()); },
       "b/run_1/best.json"},
      // A campaign's record, resumed and reported.
      {"reproduce_campaign", 16u << 20,
       [](const fs::path& p, const fs::path&) { return "reproduce --resume --out " + q(p.parent_path()); },
       "c/campaign.json"},
      {"reproduce_report", 16u << 20,
       [](const fs::path& p, const fs::path&) { return "reproduce --report-only --out " + q(p.parent_path()); },
       "c/campaign.json"},
      {"analyze_metrics", 16u << 20,
       [](const fs::path& p, const fs::path&) { return "analyze --mn-shape " + q(p.parent_path()); }, "metrics.json"},
  };
  return s;
}

enum class Kind { Fifo, Device, Directory, Oversize };

struct Case {
  std::string name;
  Surface surface;
  Kind kind;
};

std::vector<Case> cases() {
  std::vector<Case> all;
  for (const auto& s : surfaces())
    for (const auto& [k, n] : {std::pair{Kind::Fifo, "fifo"}, std::pair{Kind::Device, "device"},
                               std::pair{Kind::Directory, "directory"}, std::pair{Kind::Oversize, "oversize"}})
      all.push_back({std::string(s.name) + "_" + n, s, k});
  return all;
}

class CliInputKinds : public ::testing::TestWithParam<Case> {};

TEST_P(CliInputKinds, RefusedNamedAndNothingOverwritten) {
  const Case& c = GetParam();
  const fs::path dir = test::scratch_dir("input-kinds-" + c.name);
  const fs::path out = dir / "out";
  fs::create_directories(out);
  test::write_file(out / "trace.csv", "old trace\n");
  test::write_file(out / "plot.png", "old plot\n");
  test::write_file(out / "strip.png", "old strip\n");
  test::write_file(out / "x.toml", "old scene\n");
  const auto before = snapshot(out);

  const fs::path holder = c.surface.inside ? dir / "run" : dir;
  fs::create_directories(holder);
  fs::path input = holder / (c.surface.inside ? c.surface.inside : "input");
  fs::create_directories(input.parent_path());
  std::string reason = "not a regular file";
  switch (c.kind) {
    case Kind::Fifo:
      ASSERT_EQ(test::run_command("mkfifo " + q(input)), 0);
      break;
    case Kind::Device:
      if (c.surface.inside) {
        fs::create_symlink("/dev/zero", input);
      } else {
        input = "/dev/zero";
      }
      break;
    case Kind::Directory:
      fs::create_directories(input);
      reason = c.surface.directory_reason;
      break;
    case Kind::Oversize:
      test::write_file(input, c.surface.head);
      fs::resize_file(input, c.surface.limit + 1);
      reason = "at most";
      break;
  }
  std::string args = c.surface.args(input, dir);
  for (std::size_t at; (at = args.find("OUT")) != std::string::npos;) args.replace(at, 3, out.string());
  std::string output;
  const int rc = animat(args, &output);
  EXPECT_GE(rc, 1) << args << "\n" << output;
  EXPECT_LE(rc, 3) << "a signal or a hang (killed): " << args << "\n" << output;
  EXPECT_NE(output.find(input.string()), std::string::npos) << "the message names " << input << ": " << output;
  EXPECT_NE(output.find(reason), std::string::npos) << "expected \"" << reason << "\" in: " << output;
  EXPECT_EQ(snapshot(out), before) << output;
  if (c.kind == Kind::Oversize) fs::remove(input);  // sparse, but large to copy by accident
}

INSTANTIATE_TEST_SUITE_P(Matrix, CliInputKinds, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& p) { return p.param.name; });

// The width of the PNG at `file` (IHDR, bytes 16-19, big-endian).
unsigned png_width(const fs::path& file) {
  const std::string b = test::read_file(file);
  if (b.size() < 24) return 0;
  return (static_cast<unsigned>(static_cast<unsigned char>(b[16])) << 24) |
         (static_cast<unsigned>(static_cast<unsigned char>(b[17])) << 16) |
         (static_cast<unsigned>(static_cast<unsigned char>(b[18])) << 8) |
         static_cast<unsigned>(static_cast<unsigned char>(b[19]));
}

// Integers are read in decimal whatever their leading zeros: "0400" is 400 (strtol's base 0, under
// CLI11, would read 256), "08" is 8 (not an invalid octal), and other bases are refused by name.
TEST(CliInputKinds, IntegersAreDecimal) {
  const fs::path dir = test::scratch_dir("input-kinds-decimal");
  std::string out;
  ASSERT_EQ(
      animat("simulate --scene " + shipped("ekeberg_segment.toml") + " --duration 1 --out " + q(dir / "run"), &out), 0)
      << out;
  const std::string trace = q(dir / "run" / "trace.csv");
  ASSERT_EQ(
      animat("plot --kind activity --segments 0 --trace " + trace + " --width 0400 --out " + q(dir / "a.png"), &out), 0)
      << out;
  EXPECT_EQ(png_width(dir / "a.png"), 400u);
  ASSERT_EQ(animat("plot --kind activity --segments 00 --trace " + trace + " --width 0500 --height 08 --out " +
                       q(dir / "b.png"),
                   &out),
            1)
      << out;  // 8 px is below the plot's minimum height: read, then refused by the plot itself
  for (const std::string bad : {"0x190", "4e2", "4 00", " 400", "400px", "+-4", "0o620"}) {
    EXPECT_EQ(animat("plot --kind activity --segments 0 --trace " + trace + " --width '" + bad + "' --out " +
                         q(dir / "c.png"),
                     &out),
              2)
        << bad << ": " << out;
    EXPECT_NE(out.find("--width"), std::string::npos) << bad << ": " << out;
  }
  EXPECT_FALSE(fs::exists(dir / "c.png"));
  EXPECT_EQ(animat("sweep --scene " + shipped("ekeberg_segment.toml") + " --vary drive.global=1 --threads 0x2 --out " +
                       q(dir / "s"),
                   &out),
            2)
      << out;
  EXPECT_NE(out.find("--threads"), std::string::npos) << out;
  EXPECT_NE(out.find("not a decimal integer"), std::string::npos) << out;
}

// An empty path names no file: refused as a usage error naming the option, before any work.
TEST(CliInputKinds, AnEmptyPathNamesItsOption) {
  const fs::path dir = test::scratch_dir("input-kinds-empty");
  const std::string scene = shipped("ekeberg_segment.toml");
  for (const std::string& args :
       {"simulate --scene " + scene + " --out ''", "sweep --scene " + scene + " --vary drive.global=1 --out ''",
        "response --scene " + shipped("lamprey_swim.toml") + " --out ''",
        "compare --scene " + shipped("lamprey_swim.toml") + " --out ''",
        "plot --log " + q(dir / "log.jsonl") + " --out ''", "render --trace " + q(dir / "t.csv") + " --out ''"}) {
    std::string out;
    EXPECT_EQ(animat(args, &out), 2) << args << ": " << out;
    EXPECT_NE(out.find("--out"), std::string::npos) << args << ": " << out;
    EXPECT_NE(out.find("empty path"), std::string::npos) << args << ": " << out;
  }
}

// The cross-key checks see every --set at once: the same list in either order gives the same run.
TEST(CliInputKinds, SetChecksDoNotDependOnOrder) {
  const fs::path dir = test::scratch_dir("input-kinds-set-order");
  const std::string genome = shipped("genomes/swimming_coupling.best.json");
  // Alone, the larger step would exceed the default sample interval; together they agree.
  const std::string dt = "--set simulation.dt_s=0.002", sample = "--set simulation.sample_interval_s=0.02";
  std::string a, b;
  ASSERT_EQ(animat("simulate --genome " + genome + " --duration 1 " + dt + " " + sample + " --out " + q(dir / "a"), &a),
            0)
      << a;
  ASSERT_EQ(animat("simulate --genome " + genome + " --duration 1 " + sample + " " + dt + " --out " + q(dir / "b"), &b),
            0)
      << b;
  EXPECT_EQ(test::read_file(dir / "a" / "metrics.json"), test::read_file(dir / "b" / "metrics.json"));
}

// --out (table1: --runs) naming a FIFO, a device or a regular file: refused at once, naming it,
// with the file left as it was; no command opens it.
TEST(CliInputKinds, TheOutputDirectoryMustBeADirectory) {
  const fs::path dir = test::scratch_dir("input-kinds-out");
  ASSERT_EQ(test::run_command("mkfifo " + q(dir / "fifo")), 0);
  test::write_file(dir / "file", "an earlier file\n");
  const std::string scene = shipped("lamprey_swim.toml");
  const std::vector<std::string> commands = {
      "simulate --scene " + scene + " --duration 0.1 --out ",
      "sweep --scene " + scene + " --vary drive.global=0.5,1 --duration 0.1 --out ",
      "response --scene " + scene + " --out ",
      "compare --scene " + scene + " --out ",
      "evolve --stage oscillator_bio --seed 1 --out ",
      "table1 --evolve --population 3 --generations 1 --seed 7 --ekeberg-runs 1 --evolved-runs 0 --runs "};
  for (const fs::path& out : {dir / "fifo", fs::path("/dev/zero"), dir / "file"})
    for (const std::string& c : commands) {
      std::string output;
      const int rc = animat(c + q(out), &output);
      EXPECT_EQ(rc, 1) << c << out << "\n" << output;
      EXPECT_NE(output.find(out.string() + ": exists and is not a directory"), std::string::npos) << c << output;
    }
  EXPECT_EQ(test::read_file(dir / "file"), "an earlier file\n");
  EXPECT_TRUE(fs::is_fifo(dir / "fifo"));
}

}  // namespace
