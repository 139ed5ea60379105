// `animat sweep` and scenes/sweep.hpp: grid parsing, errors naming the key, sweep.csv layout,
// agreement with `animat simulate` point by point, independence of the thread count, the
// speed table that `animat plot --speed-vs-drive` reads, and outputs never clobbered by a failure.
// Runs are short (3-4 s, settled at 2 s) so the file stays within a few seconds.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "animat/scenes/scene.hpp"
#include "animat/scenes/sweep.hpp"
#include "cli.hpp"

using namespace animat;
namespace fs = std::filesystem;

namespace {

int animat_cmd(const std::string& args, std::string* out = nullptr) { return test::run_animat(args, out); }

// Short closed-loop runs: 4 s simulated, settled at 2 s; the analyser calibrates for 1 s after
// settling, which leaves the last second for bursts (3 at the slowest 3 Hz seen here).
// settle_s first: each --set is validated on its own, and settle_s must stay below duration_s.
const std::string kShort = " --set analysis.settle_s=2 --set simulation.duration_s=4 ";

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::string::size_type start = 0;
    while (true) {
      auto at = line.find(',', start);
      f.push_back(line.substr(start, at == std::string::npos ? std::string::npos : at - start));
      if (at == std::string::npos) break;
      start = at + 1;
    }
    rows.push_back(std::move(f));
  }
  return rows;
}

}  // namespace

TEST(SweepAxis, RangeIncludesStopAndPrintsTheValuesTyped) {
  const auto base = scenes::default_scene();
  const auto a = scenes::parse_sweep_axis("drive.global=0.2:1.0:0.1", base);
  EXPECT_EQ(a.key, "drive.global");
  // 0.8 / 0.1 is 7.999999999999999 in binary: the stop must still be included, and each value
  // must read as typed (0.2 + 3·0.1 would print as 0.50000000000000011 at full precision).
  const std::vector<std::string> expected{"0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1"};
  EXPECT_EQ(a.values, expected);
  const auto b = scenes::parse_sweep_axis("drive.extra = 0, 0.3,0.6", base);
  EXPECT_EQ(b.key, "drive.extra");
  EXPECT_EQ(b.values, (std::vector<std::string>{"0", "0.3", "0.6"}));
  const auto c = scenes::parse_sweep_axis("drive.extra_segments=1:9:4", base);
  EXPECT_EQ(c.values, (std::vector<std::string>{"1", "5", "9"}));
  const auto d = scenes::parse_sweep_axis("drive.global=0.5:0.5:0.1", base);
  EXPECT_EQ(d.values, (std::vector<std::string>{"0.5"}));
}

TEST(SweepAxis, GridIsOuterFirstAndEachPointCarriesItsValues) {
  const auto base = scenes::default_scene();
  std::vector<scenes::SweepAxis> axes{scenes::parse_sweep_axis("drive.global=0.3,0.5", base),
                                      scenes::parse_sweep_axis("drive.extra=0,0.1,0.2", base)};
  const auto scenes_ = scenes::sweep_scenes(base, axes);
  ASSERT_EQ(scenes_.size(), 6u);
  EXPECT_DOUBLE_EQ(scenes_[0].drive.global, 0.3);
  EXPECT_DOUBLE_EQ(scenes_[2].drive.extra, 0.2);
  EXPECT_DOUBLE_EQ(scenes_[3].drive.global, 0.5);
  EXPECT_DOUBLE_EQ(scenes_[3].drive.extra, 0.0);
  EXPECT_EQ(scenes_[4].origin.at("drive.extra"), "--vary");
}

struct SweepBad {
  const char* name;
  const char* args;
  std::vector<std::string> expected;  // substrings of the message
};

class CliSweepErrors : public ::testing::TestWithParam<SweepBad> {};

TEST_P(CliSweepErrors, ExitOneNameTheKeyWriteNothing) {
  const auto& c = GetParam();
  auto dir = test::scratch_dir(std::string("sweep-bad-") + c.name);
  std::string out;
  int rc = animat_cmd("sweep --scene " + test::shell_quote(test::shipped_scene("ekeberg_segment.toml")) + " " + c.args +
                          " --out " + test::shell_quote(dir / "out"),
                      &out);
  EXPECT_EQ(rc, 1) << out;
  for (const auto& e : c.expected) EXPECT_NE(out.find(e), std::string::npos) << "expected \"" << e << "\" in: " << out;
  EXPECT_FALSE(fs::exists(dir / "out" / "sweep.csv"));
}

INSTANTIATE_TEST_SUITE_P(
    Table, CliSweepErrors,
    ::testing::Values(
        SweepBad{
            "unknown_key", "--vary drive.globl=0.2,0.4", {"--vary drive.globl=0.2,0.4", "drive.globl: unknown key"}},
        SweepBad{"no_equals", "--vary drive.global", {"--vary drive.global", "KEY=START:STOP:STEP"}},
        SweepBad{"two_field_range", "--vary drive.global=0.2:1", {"drive.global: a range is START:STOP:STEP"}},
        SweepBad{"zero_step", "--vary drive.global=0.2:1:0", {"drive.global: STEP must be > 0"}},
        SweepBad{"reversed", "--vary drive.global=1:0.2:0.1", {"drive.global: STOP must be >= START"}},
        SweepBad{"not_a_number", "--vary drive.global=0.2,x", {"drive.global: 'x' is not a finite number"}},
        SweepBad{"out_of_range", "--vary drive.global=0.2,11", {"drive.global = 11: must be a number in [0, 10]"}},
        SweepBad{"string_key", "--vary body.kind=1,2", {"body.kind is a string key"}},
        SweepBad{
            "same_key_twice", "--vary drive.global=0.2,0.3 --vary drive.global=0.4", {"drive.global is varied twice"}},
        SweepBad{"three_keys",
                 "--vary drive.global=0.2 --vary drive.extra=0 --vary drive.asymmetry=0",
                 {"given once or twice (got 3)"}},
        SweepBad{"bad_set", "--vary drive.extra=0.2 --set drive.global=-1", {"drive.global = -1"}}),
    [](const auto& p) { return std::string(p.param.name); });

// The table the command writes: header, one row per point in grid order, and each row equal to
// what `animat simulate` reports for the same point (the sweep adds nothing of its own).
TEST(CliSweep, RowsMatchSimulatePointByPoint) {
  auto dir = test::scratch_dir("sweep-rows");
  std::string out;
  ASSERT_EQ(
      animat_cmd("sweep --scene " + test::shell_quote(test::shipped_scene("lamprey_swim.toml")) + kShort +
                     "--vary drive.global=0.3:0.5:0.2 --vary drive.extra=0.3 --out " + test::shell_quote(dir / "sw"),
                 &out),
      0)
      << out;
  const auto rows = csv_rows(test::read_file(dir / "sw" / "sweep.csv"));
  ASSERT_EQ(rows.size(), 3u);
  const std::vector<std::string> header{"drive.global",
                                        "drive.extra",
                                        "oscillating",
                                        "frequency_hz",
                                        "lr_phase",
                                        "phase_lag_per_segment",
                                        "wavelength_body_lengths",
                                        "speed_m_s",
                                        "heading_change_rad",
                                        "diverged"};
  EXPECT_EQ(rows[0], header);
  EXPECT_EQ(rows[1][0], "0.3");
  EXPECT_EQ(rows[2][0], "0.5");
  for (size_t r = 1; r < rows.size(); ++r) {
    ASSERT_EQ(rows[r].size(), header.size());
    ASSERT_EQ(animat_cmd("simulate --scene " + test::shell_quote(test::shipped_scene("lamprey_swim.toml")) + kShort +
                             "--set drive.global=" + rows[r][0] + " --set drive.extra=0.3 --out " +
                             test::shell_quote(dir / ("sim" + std::to_string(r))),
                         &out),
              0)
        << out;
    const auto m = nlohmann::json::parse(test::read_file(dir / ("sim" + std::to_string(r)) / "metrics.json"));
    EXPECT_EQ(rows[r][2], "1");
    EXPECT_EQ(std::stod(rows[r][3]), m["frequency_hz"].get<double>());
    EXPECT_EQ(std::stod(rows[r][5]), m["phase_lag_per_segment"].get<double>());
    EXPECT_EQ(std::stod(rows[r][6]), m["wavelength_body_lengths"].get<double>());
    EXPECT_EQ(std::stod(rows[r][7]), m["speed_m_s"].get<double>());
    EXPECT_EQ(std::stod(rows[r][8]), m["heading_change_rad"].get<double>());
    EXPECT_EQ(rows[r][9], "0");
  }
  // The chain's frequency rises with the global drive (paper §2), here 0.3 → 0.5.
  EXPECT_GT(std::stod(rows[2][3]), std::stod(rows[1][3]) + 0.5);
}

// Determinism whatever the thread count: byte-identical tables on 1 and 2 threads.
TEST(CliSweep, ThreadCountDoesNotChangeTheTable) {
  auto dir = test::scratch_dir("sweep-threads");
  const std::string args = "sweep --scene " + test::shell_quote(test::shipped_scene("lamprey_swim.toml")) + kShort +
                           "--vary drive.global=0.3,0.4,0.6 --vary drive.extra=0.2,0.4 ";
  std::string out;
  ASSERT_EQ(animat_cmd(args + "--threads 1 --out " + test::shell_quote(dir / "t1"), &out), 0) << out;
  ASSERT_EQ(animat_cmd(args + "--threads 2 --out " + test::shell_quote(dir / "t2"), &out), 0) << out;
  const std::string a = test::read_file(dir / "t1" / "sweep.csv"), b = test::read_file(dir / "t2" / "sweep.csv");
  EXPECT_EQ(csv_rows(a).size(), 7u);
  EXPECT_EQ(a, b);
}

// A neural-only scene has no speed: the locomotion fields are empty, not made-up zeros; the
// speed table leaves those points out and says so.
TEST(CliSweep, NeuralOnlySceneHasEmptyLocomotionFields) {
  auto dir = test::scratch_dir("sweep-neural");
  std::string out;
  ASSERT_EQ(animat_cmd("sweep --scene " + test::shell_quote(test::shipped_scene("ekeberg_segment.toml")) +
                           " --set simulation.duration_s=5 --vary drive.global=0.2,1.0 "
                           "--speed-table --out " +
                           test::shell_quote(dir / "sw"),
                       &out),
            0)
      << out;
  const auto rows = csv_rows(test::read_file(dir / "sw" / "sweep.csv"));
  ASSERT_EQ(rows.size(), 3u);
  for (size_t r = 1; r < 3; ++r) {
    EXPECT_EQ(rows[r][1], "1");  // oscillating
    EXPECT_EQ(rows[r][5], "");   // wavelength: one segment has no lag
    EXPECT_EQ(rows[r][6], "");   // speed
    EXPECT_EQ(rows[r][7], "");   // heading
  }
  // docs/reproduction.md: the isolated segment runs at 1.65 Hz at drive 0.2 and 5.5 Hz at 1.0.
  EXPECT_NEAR(std::stod(rows[1][2]), 1.65, 0.1);
  EXPECT_NEAR(std::stod(rows[2][2]), 5.5, 0.2);
  const std::string speed = test::read_file(dir / "sw" / "speed.csv");
  EXPECT_EQ(csv_rows(speed).size(), 1u);  // the header alone
  EXPECT_NE(speed.find("2 point(s) without a speed"), std::string::npos) << speed;
}

// --speed-table writes what `animat plot --speed-vs-drive` reads, one series per second-axis value.
TEST(CliSweep, SpeedTableFeedsThePlot) {
  auto dir = test::scratch_dir("sweep-plot");
  std::string out;
  ASSERT_EQ(animat_cmd("sweep --scene " + test::shell_quote(test::shipped_scene("lamprey_swim.toml")) + kShort +
                           "--vary drive.global=0.4,0.6 --vary drive.extra=0.3,0.6 --threads 2 --speed-table --out " +
                           test::shell_quote(dir / "sw"),
                       &out),
            0)
      << out;
  const auto rows = csv_rows(test::read_file(dir / "sw" / "speed.csv"));
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"drive", "speed_m_s", "series"}));
  EXPECT_EQ(rows[1][0], "0.4");
  EXPECT_EQ(rows[1][2], "drive.extra=0.3");
  EXPECT_EQ(rows[2][2], "drive.extra=0.6");
  ASSERT_EQ(animat_cmd("plot --speed-vs-drive " + test::shell_quote(dir / "sw" / "speed.csv") + " --out " +
                           test::shell_quote(dir / "speed.svg"),
                       &out),
            0)
      << out;
  EXPECT_GT(fs::file_size(dir / "speed.svg"), 1000u);
}

// A failing sweep leaves the previous sweep.csv as it was.
TEST(CliSweep, FailureKeepsThePreviousTable) {
  auto dir = test::scratch_dir("sweep-keep");
  std::string out;
  const std::string scene = test::shell_quote(test::shipped_scene("ekeberg_segment.toml"));
  ASSERT_EQ(animat_cmd("sweep --scene " + scene +
                           " --set analysis.settle_s=1 --set simulation.duration_s=2 "
                           "--vary drive.global=0.5 --out " +
                           test::shell_quote(dir),
                       &out),
            0)
      << out;
  const std::string before = test::read_file(dir / "sweep.csv");
  ASSERT_FALSE(before.empty());
  EXPECT_EQ(animat_cmd("sweep --scene " + scene + " --vary drive.global=0.5,-1 --out " + test::shell_quote(dir), &out),
            1);
  EXPECT_EQ(test::read_file(dir / "sweep.csv"), before);
  EXPECT_TRUE(test::temporaries_in(dir).empty());
}
