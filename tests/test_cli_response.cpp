// `animat response` end to end: bad input (exit 1, the option named, nothing written), the
// response.csv layout, independence of the thread count, agreement of the two backends on the
// prescribed-wave frequency response, and the physics docs/reproduction.md "Speed and frequency"
// rests on. Runs are short (4 s, settled at 2 s) so the file stays within a few seconds.
#include <cmath>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "cli.hpp"
#include "paths.hpp"

using namespace animat;
namespace fs = std::filesystem;

namespace {

const std::string kShort = " --set analysis.settle_s=2 --set simulation.duration_s=4 ";

std::string lamprey() { return " --scene " + test::shell_quote(test::shipped_scene("lamprey_swim.toml")) + " "; }

// response.csv as one map per row, keyed by the header.
std::vector<std::map<std::string, std::string>> read_response(const fs::path& file) {
  std::istringstream in(test::read_file(file));
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::string::size_type start = 0;
    while (true) {
      const auto at = line.find(',', start);
      f.push_back(line.substr(start, at == std::string::npos ? std::string::npos : at - start));
      if (at == std::string::npos) break;
      start = at + 1;
    }
    if (header.empty()) {
      header = f;
      continue;
    }
    EXPECT_EQ(f.size(), header.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < f.size(); ++i) row[header[i]] = f[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

double num(const std::map<std::string, std::string>& row, const std::string& key) {
  const auto it = row.find(key);
  if (it == row.end() || it->second.empty()) {
    ADD_FAILURE() << "no value for " << key;
    return std::nan("");
  }
  return std::stod(it->second);
}

std::vector<std::map<std::string, std::string>> response(const std::string& name, const std::string& args) {
  auto dir = test::scratch_dir(name);
  std::string out;
  EXPECT_EQ(test::run_animat("response" + lamprey() + args + " --out " + test::shell_quote(dir / "r"), &out), 0) << out;
  return read_response(dir / "r" / "response.csv");
}

}  // namespace

struct ResponseBad {
  const char* name;
  const char* args;
  std::vector<std::string> expected;  // substrings of the message
};

class CliResponseErrors : public ::testing::TestWithParam<ResponseBad> {};

TEST_P(CliResponseErrors, ExitOneNameTheOptionWriteNothing) {
  const auto& c = GetParam();
  auto dir = test::scratch_dir(std::string("response-bad-") + c.name);
  std::string out;
  const int rc = test::run_animat("response" + lamprey() + c.args + " --out " + test::shell_quote(dir / "out"), &out);
  EXPECT_EQ(rc, 1) << out;
  for (const auto& e : c.expected) EXPECT_NE(out.find(e), std::string::npos) << "expected \"" << e << "\" in: " << out;
  EXPECT_FALSE(fs::exists(dir / "out" / "response.csv"));
}

INSTANTIATE_TEST_SUITE_P(
    Table, CliResponseErrors,
    ::testing::Values(ResponseBad{"zero_step", "--frequencies 1:5:0", {"--frequencies 1:5:0", "STEP must be > 0"}},
                      ResponseBad{"two_field_range", "--frequencies 1:5", {"a range is START:STOP:STEP"}},
                      ResponseBad{"reversed", "--frequencies 5:1:1", {"STOP must be >= START"}},
                      ResponseBad{"not_a_number", "--frequencies 1,x", {"'x' is not a finite number"}},
                      ResponseBad{"zero_frequency", "--frequencies 0,1", {"0 Hz is outside (0, 250]"}},
                      ResponseBad{"too_fast_for_dt", "--frequencies 300", {"300 Hz is outside (0, 250]"}},
                      ResponseBad{"amplitude", "--amplitude 1.5", {"--amplitude 1.5: must be in [0, 1]"}},
                      ResponseBad{"zero_lag", "--lag 0", {"--lag 0: must be in [-1, 1]"}},
                      ResponseBad{"no_whole_cycle",
                                  "--set analysis.settle_s=9.5 --frequencies 1",
                                  {"1 Hz has no whole cycle", "analysis.settle_s = 9.5"}},
                      ResponseBad{"bad_set", "--set muscle.trunk.beta=-1", {"--set: muscle.trunk.beta = -1"}},
                      ResponseBad{"neural_only", "--set body.kind=none", {"body.kind = none"}}),
    [](const auto& p) { return std::string(p.param.name); });

TEST(CliResponse, UsageErrorsExitTwo) {
  auto dir = test::scratch_dir("response-usage");
  std::string out;
  EXPECT_EQ(test::run_animat("response" + lamprey(), &out), 2) << out;  // no --out
  EXPECT_EQ(test::run_animat("response" + lamprey() + "--threads 0 --out " + test::shell_quote(dir / "o"), &out), 2)
      << out;
  EXPECT_EQ(test::run_animat("response --help", &out), 0) << out;
  EXPECT_NE(out.find("response.csv"), std::string::npos) << out;
  EXPECT_NE(out.find("--frequencies"), std::string::npos) << out;
}

// One row per frequency in order, every column filled, the wave speed and slip as defined, whole
// cycles after the settle time.
TEST(CliResponse, TableLayoutAndDefinitions) {
  const auto rows = response("response-layout", kShort + "--frequencies 2:3:0.5 --amplitude 0.4 --lag 0.05");
  ASSERT_EQ(rows.size(), 3u);
  const std::vector<double> f{2.0, 2.5, 3.0};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    EXPECT_DOUBLE_EQ(num(r, "frequency_hz"), f[i]);
    EXPECT_EQ(r.at("amplitude"), "0.40000000000000002");
    EXPECT_EQ(r.at("diverged"), "0");
    EXPECT_EQ(num(r, "cycles"), std::floor(2.0 * f[i] + 1e-9));  // 2 s of measurement
    // lag 0.05 cycles per 30 mm joint spacing: a 0.6 m wave.
    EXPECT_NEAR(num(r, "wave_speed_m_s"), f[i] * 0.6, 1e-12);
    EXPECT_NEAR(num(r, "slip"), num(r, "speed_m_s") / num(r, "wave_speed_m_s"), 1e-12);
    for (int j = 0; j < 9; ++j) {
      char a[32], p[32];
      std::snprintf(a, sizeof a, "joint%02d_amplitude_rad", j);
      std::snprintf(p, sizeof p, "joint%02d_phase_deg", j);
      EXPECT_GT(num(r, a), 0.01);
      EXPECT_LE(std::abs(num(r, p)), 180.0);
    }
  }
}

// Determinism: the same bytes on one and on two threads.
TEST(CliResponse, ThreadCountDoesNotChangeTheTable) {
  auto dir = test::scratch_dir("response-threads");
  const std::string args = "response" + lamprey() + kShort + "--frequencies 1.5,4,7 ";
  std::string out;
  ASSERT_EQ(test::run_animat(args + "--threads 1 --out " + test::shell_quote(dir / "t1"), &out), 0) << out;
  ASSERT_EQ(test::run_animat(args + "--threads 2 --out " + test::shell_quote(dir / "t2"), &out), 0) << out;
  const std::string a = test::read_file(dir / "t1" / "response.csv");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, test::read_file(dir / "t2" / "response.csv"));
}

// A failing run leaves an earlier response.csv as it was.
TEST(CliResponse, FailureKeepsTheEarlierTable) {
  auto dir = test::scratch_dir("response-keep");
  std::string out;
  const std::string o = " --out " + test::shell_quote(dir / "r");
  ASSERT_EQ(test::run_animat("response" + lamprey() + kShort + "--frequencies 3" + o, &out), 0) << out;
  const std::string before = test::read_file(dir / "r" / "response.csv");
  EXPECT_EQ(test::run_animat("response" + lamprey() + kShort + "--frequencies 3 --amplitude 2" + o, &out), 1) << out;
  EXPECT_EQ(test::read_file(dir / "r" / "response.csv"), before);
  EXPECT_FALSE(fs::exists(dir / "r" / "response.csv.tmp"));
}

// Both backends solve the same constraint equations (docs/model-mechanics.md: speeds agree to
// 3e-16 and joint angles to 1e-14 rad over 10 s), and the driven, damped body does not amplify
// round-off. So the whole response table must agree far below any physical effect: 1e-9 relative
// on speeds and amplitudes, 1e-6 degree on phases, leaves five orders of magnitude for compiler
// and FMA differences, while a 0.1 % change of any muscle constant moves the speed by more than
// 1e-5 relative (the constants tables of docs/reproduction.md "Speed and frequency").
TEST(ResponseBackends, OdeAndReferenceGiveTheSameFrequencyResponse) {
  const std::string args = kShort + "--frequencies 1.5,3,4.5,7 --threads 2";
  const auto ode = response("response-ode", args + " --backend ode");
  const auto ref = response("response-ref", args + " --backend reference");
  ASSERT_EQ(ode.size(), 4u);
  ASSERT_EQ(ref.size(), 4u);
  for (std::size_t i = 0; i < ode.size(); ++i) {
    for (const auto& [key, value] : ode[i]) {
      if (value.empty() || key == "diverged") continue;
      const double a = std::stod(value), b = num(ref[i], key);
      if (key.find("phase_deg") != std::string::npos) {
        EXPECT_NEAR(a, b, 1e-6) << key << " at " << ode[i].at("frequency_hz") << " Hz";
      } else if (key == "speed_m_s" || key == "slip" || key == "heading_change_rad") {
        EXPECT_NEAR(a, b, 1e-9 * std::max(std::abs(b), 0.01)) << key << " at " << ode[i].at("frequency_hz") << " Hz";
      } else {
        EXPECT_NEAR(a, b, 1e-9 * std::max(std::abs(b), 1e-3)) << key << " at " << ode[i].at("frequency_hz") << " Hz";
      }
    }
  }
}

// The explanation of docs/reproduction.md "Speed and frequency": the body with quadratic water
// drag has no time scale of its own except the muscles' stiffness against the links' inertia, so
// multiplying α and β by 4 and δ by 2 is the same body at half the time scale: the response at 2f
// (stepped at dt/2, settled and run for half the time) is the shipped response at f, with every
// angle and amplitude the same and the speed doubled. Exact in exact arithmetic except for the
// constraint force mixing (cfm = 1e-10, divided by dt), and the scalings are powers of two, so the
// tolerance is round-off plus that: 1e-8 relative (measured 1e-11).
TEST(ResponsePhysics, StiffnessAgainstInertiaSetsTheTimeScale) {
  const auto slow =
      response("response-slow", " --set analysis.settle_s=3 --set simulation.duration_s=6 --frequencies 2,3,4");
  const auto fast =
      response("response-fast",
               " --set analysis.settle_s=1.5 --set simulation.duration_s=3 --set simulation.dt_s=0.0005"
               " --set muscle.trunk.alpha=12e-3 --set muscle.trunk.beta=12e-4 --set muscle.trunk.delta=6e-5"
               " --frequencies 4,6,8");
  ASSERT_EQ(slow.size(), 3u);
  ASSERT_EQ(fast.size(), 3u);
  for (std::size_t i = 0; i < slow.size(); ++i) {
    EXPECT_EQ(slow[i].at("cycles"), fast[i].at("cycles"));
    EXPECT_NEAR(num(fast[i], "speed_m_s"), 2.0 * num(slow[i], "speed_m_s"), 1e-8 * num(slow[i], "speed_m_s"));
    EXPECT_NEAR(num(fast[i], "slip"), num(slow[i], "slip"), 1e-8);
    EXPECT_NEAR(num(fast[i], "tail_amplitude_m"), num(slow[i], "tail_amplitude_m"), 1e-8 * 0.1);
    for (int j = 0; j < 9; ++j) {
      char a[32], p[32];
      std::snprintf(a, sizeof a, "joint%02d_amplitude_rad", j);
      std::snprintf(p, sizeof p, "joint%02d_phase_deg", j);
      EXPECT_NEAR(num(fast[i], a), num(slow[i], a), 1e-8) << a;
      EXPECT_NEAR(num(fast[i], p), num(slow[i], p), 1e-6) << p;
    }
  }
}

// The shipped muscles under a one-body-length wave at the default amplitude 0.5: the speed peaks
// between 2 and 3 Hz (0.242 m/s at 2.5 Hz), below the CPG's 3.4-5 Hz, and falls at every step over
// 3-5 Hz; the tail amplitude falls at every step from 1.5 to 5 Hz; the mid-body joint (joint 4)
// passes a 90 degree lag behind its MN wave between 2 and 2.5 Hz: above that it is inertia-bound.
// With α and β four times larger (same static bend, twice the natural frequency) the speed rises
// at every step over 3-4.5 Hz instead.
TEST(ResponsePhysics, ShippedMusclesPeakBelowTheCpgBandStifferOnesWithinIt) {
  const std::string run =
      " --set analysis.settle_s=3 --set simulation.duration_s=6 --frequencies 1.5:5:0.5 --threads 2";
  const auto ship = response("response-ship", run);
  ASSERT_EQ(ship.size(), 8u);  // 1.5, 2, ..., 5 Hz
  std::size_t peak = 0;
  for (std::size_t i = 0; i < ship.size(); ++i)
    if (num(ship[i], "speed_m_s") > num(ship[peak], "speed_m_s")) peak = i;
  EXPECT_GE(num(ship[peak], "frequency_hz"), 2.0);
  EXPECT_LE(num(ship[peak], "frequency_hz"), 3.0);
  for (std::size_t i = 4; i < ship.size(); ++i)  // 3 Hz on
    EXPECT_LT(num(ship[i], "speed_m_s"), num(ship[i - 1], "speed_m_s")) << ship[i].at("frequency_hz");
  for (std::size_t i = 1; i < ship.size(); ++i)
    EXPECT_LT(num(ship[i], "tail_amplitude_m"), num(ship[i - 1], "tail_amplitude_m")) << ship[i].at("frequency_hz");
  EXPECT_GT(num(ship[1], "joint04_phase_deg"), -90.0);  // 2 Hz
  EXPECT_LT(num(ship[2], "joint04_phase_deg"), -90.0);  // 2.5 Hz

  const auto stiff = response("response-stiff", run + " --set muscle.trunk.alpha=12e-3 --set muscle.trunk.beta=12e-4");
  ASSERT_EQ(stiff.size(), 8u);
  for (std::size_t i = 4; i <= 6; ++i)  // 3 → 4.5 Hz
    EXPECT_GT(num(stiff[i], "speed_m_s"), num(stiff[i - 1], "speed_m_s")) << stiff[i].at("frequency_hz");
}
