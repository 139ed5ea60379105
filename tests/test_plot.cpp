// Plots: files exist, are valid PNG (signature and decode) or SVG (XML with the axis labels),
// show the data, and bad input gives one clear error and no file.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <set>
#include <sstream>

#include "animat/scenes/trace.hpp"
#include "animat/tools/plot.hpp"
#include "animat/tools/render.hpp"
#include "paths.hpp"
#include "synthetic_trace.hpp"

namespace {
using namespace animat::tools;
using animat::test::SyntheticBody;
using animat::test::SyntheticTraceSpec;

std::string bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
bool is_png(const std::filesystem::path& p) { return bytes_of(p).rfind("\x89PNG\r\n\x1a\n", 0) == 0; }

// Well-formed enough to be read as XML: the declaration, one <svg> root closed at the end, and
// every element opened is closed (self-closing tags aside).
void expect_svg(const std::filesystem::path& p, const std::vector<std::string>& labels) {
  const std::string s = bytes_of(p);
  ASSERT_EQ(s.rfind("<?xml", 0), 0u) << p;
  EXPECT_NE(s.find("<svg"), std::string::npos);
  EXPECT_EQ(s.substr(s.find_last_not_of(" \n") - 5, 6), "</svg>");
  long depth = 0;
  for (std::size_t i = s.find("<svg"); i != std::string::npos && i < s.size(); i = s.find('<', i + 1)) {
    const std::size_t end = s.find('>', i);
    ASSERT_NE(end, std::string::npos);
    if (s[i + 1] == '/')
      --depth;
    else if (s[end - 1] != '/' && s[i + 1] != '?' && s[i + 1] != '!')
      ++depth;
    ASSERT_GE(depth, 0);
  }
  EXPECT_EQ(depth, 0) << "unbalanced elements in " << p;
  for (const auto& l : labels)
    EXPECT_NE(s.find(">" + l + "</text>"), std::string::npos) << "label '" << l << "' missing in " << p;
}

struct PlotTest : ::testing::Test {
  std::filesystem::path dir = animat::test::scratch_dir("plot");
  std::filesystem::path swim() {
    SyntheticTraceSpec s;
    s.duration_s = 1.0;
    const auto p = dir / "swim.csv";
    animat::test::write_synthetic_trace(p, s);
    return p;
  }
  std::string error_of(const std::function<void()>& f) {
    try {
      f();
    } catch (const std::exception& e) {
      return e.what();
    }
    return "(no error)";
  }
};

TEST_F(PlotTest, TracePlotsWritePngAndSvgWithAxisLabels) {
  const auto trace = swim();
  PlotOptions o;
  o.width_px = 640;
  o.height_px = 400;
  for (auto [kind, name] :
       {std::pair{TracePlot::activity, "activity"}, {TracePlot::heatmap, "heatmap"}, {TracePlot::joints, "joints"}}) {
    const auto png = dir / (std::string(name) + ".png");
    const auto svg = dir / (std::string(name) + ".svg");
    plot_trace(trace, kind, png, o);
    plot_trace(trace, kind, svg, o);
    ASSERT_TRUE(is_png(png)) << name;
    const Image img = read_png(png);
    EXPECT_EQ(img.width, 640);
    EXPECT_EQ(img.height, 400);
    const std::string y_label = kind == TracePlot::activity  ? "MN output"
                                : kind == TracePlot::heatmap ? "segment"
                                                             : "joint angle (rad)";
    expect_svg(svg, {"time (s)", y_label});
  }
  expect_svg(dir / "activity.svg", {"left MN", "right MN", "segment 10", "segment 90"});
  expect_svg(dir / "joints.svg", {"joint 0", "joint 8"});
}

TEST_F(PlotTest, ActivityPlotShowsBothSidesAndHeatMapShowsTheWave) {
  const auto trace = swim();
  PlotOptions o;
  o.width_px = 600;
  o.height_px = 300;
  o.segments = {50};
  plot_trace(trace, TracePlot::activity, dir / "a.png", o);
  const Image a = read_png(dir / "a.png");
  long blue = 0, red = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const auto p = a.at(x, y);
      blue += p.b > 150 && p.r < 90;
      red += p.r > 180 && p.g < 90 && p.b < 90;
    }
  // Each side is active half the time over 1 s at 2 Hz: a long line each.
  EXPECT_GT(blue, 500);
  EXPECT_GT(red, 300);
  plot_trace(trace, TracePlot::heatmap, dir / "h.png", o);
  const Image h = read_png(dir / "h.png");
  // Inside the left-MN panel, the colour changes along time (the bursts).
  std::set<int> reds;
  for (int x = 100; x < 450; x += 5) reds.insert(h.at(x, 80).r);
  EXPECT_GT(reds.size(), 10u);
}

TEST_F(PlotTest, SpeedAgainstDriveFromCsvAndJson) {
  const auto csv = dir / "speed.csv";
  std::ofstream(csv) << "# speed at each drive "
                        "level\ndrive,speed_m_s,series\n0.5,0.05,swim\n1.0,0.12,swim\n1.5,0.20,swim\n1.0,0.04,walk\n";
  plot_speed_vs_drive(csv, dir / "s.svg");
  expect_svg(dir / "s.svg", {"drive (tonic excitation)", "speed (m/s)", "swim", "walk"});
  const auto json = dir / "speed.json";
  std::ofstream(json) << R"([{"drive": 0.5, "speed_m_s": 0.05}, {"drive": 1.0, "speed_m_s": 0.12}])";
  plot_speed_vs_drive(json, dir / "s.png");
  EXPECT_TRUE(is_png(dir / "s.png"));
  EXPECT_GT(read_png(dir / "s.png").width, 0);
}

TEST_F(PlotTest, FitnessAgainstGenerationFromLog) {
  const auto log = dir / "log.jsonl";
  {
    std::ofstream o(log);
    for (int g = 0; g < 20; ++g)
      o << R"({"generation": )" << g << R"(, "best_fitness": )" << 0.05 * g << R"(, "mean_fitness": )" << 0.02 * g
        << R"(, "stage": "swim"})"
        << "\n";
  }
  plot_fitness(log, dir / "f.svg");
  expect_svg(dir / "f.svg", {"generation", "fitness", "best fitness", "mean fitness"});
  plot_fitness(log, dir / "f.png");
  EXPECT_TRUE(is_png(dir / "f.png"));
}

TEST_F(PlotTest, BadInputGivesOneClearErrorAndNoFile) {
  const auto trace = swim();
  const auto out = dir / "out.png";
  EXPECT_NE(error_of([&] { plot_trace(dir / "none.csv", TracePlot::activity, out); }).find("does not exist"),
            std::string::npos);
  PlotOptions o;
  o.segments = {10, 120};
  EXPECT_NE(error_of([&] { plot_trace(trace, TracePlot::activity, out, o); }).find("segment 120 is not in the trace"),
            std::string::npos);
  EXPECT_NE(error_of([&] { plot_trace(trace, TracePlot::joints, dir / "x.jpg"); }).find("use .png or .svg"),
            std::string::npos);
  EXPECT_NE(
      error_of([&] { plot_trace(trace, TracePlot::joints, dir / "missing_dir" / "x.png"); }).find("does not exist"),
      std::string::npos);
  SyntheticTraceSpec neural;
  neural.body = SyntheticBody::neural_only;
  neural.duration_s = 0.1;
  animat::test::write_synthetic_trace(dir / "neural.csv", neural);
  EXPECT_NE(error_of([&] { plot_trace(dir / "neural.csv", TracePlot::joints, out); }).find("no joint angle columns"),
            std::string::npos);
  const auto log = dir / "log.jsonl";
  std::ofstream(log) << R"({"generation": 0, "best_fitness": 0.1, "mean_fitness": 0.05})"
                     << "\n"
                     << R"({"generation": 1, "best_fitness": 0.2})"
                     << "\n";
  EXPECT_NE(
      error_of([&] { plot_fitness(log, out); }).find(log.string() + ":2: missing or non-numeric key 'mean_fitness'"),
      std::string::npos);
  std::ofstream(log) << "{not json\n";
  EXPECT_NE(error_of([&] { plot_fitness(log, out); }).find(log.string() + ":1: malformed JSON"), std::string::npos);
  const auto table = dir / "speed.csv";
  std::ofstream(table) << "drive,speed_m_s\n0.5,fast\n";
  EXPECT_NE(error_of([&] {
              plot_speed_vs_drive(table, out);
            }).find(table.string() + ":2: column 'speed_m_s': malformed number 'fast'"),
            std::string::npos);
  std::ofstream(table) << "level,v\n0.5,1\n";
  EXPECT_NE(error_of([&] { plot_speed_vs_drive(table, out); }).find("must name the columns 'drive' and 'speed_m_s'"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(out));
  std::vector<std::string> left;
  for (const auto& e : std::filesystem::directory_iterator(dir)) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"log.jsonl", "neural.csv", "speed.csv", "swim.csv"}));
}

}  // namespace

// The gait diagram: one row per limb with a bar while the foot is in stance. The synthetic trace
// trots (fore-left with hind-right), each foot on the ground half the cycle.
TEST_F(PlotTest, GaitDiagramShowsStancePhasesAndStackAddsHeights) {
  SyntheticTraceSpec spec;
  spec.body = animat::test::SyntheticBody::salamander;
  spec.duration_s = 1.0;
  const auto trace = dir / "walk.csv";
  animat::test::write_synthetic_trace(trace, spec);
  EXPECT_THROW(plot_trace(swim(), TracePlot::gait, dir / "none.png", {}), animat::scenes::TraceError);
  PlotOptions o;
  o.width_px = 600;
  o.height_px = 260;
  plot_trace(trace, TracePlot::gait, dir / "g.png", o);
  plot_trace(trace, TracePlot::gait, dir / "g.svg", o);
  expect_svg(dir / "g.svg", {"time (s)", "fore-left", "hind-right"});
  const Image g = read_png(dir / "g.png");
  const double top = 42, h = 260 - 42 - 56, row = h / 4;
  std::array<std::vector<bool>, 4> dark;
  for (int k = 0; k < 4; ++k) {
    const int y = static_cast<int>(top + row * (k + 0.5));
    for (int x = 100; x < 600 - 34; ++x) dark[static_cast<std::size_t>(k)].push_back(g.at(x, y).r < 80);
  }
  auto fraction = [](const std::vector<bool>& v) {
    return static_cast<double>(std::count(v.begin(), v.end(), true)) / static_cast<double>(v.size());
  };
  auto agree = [](const std::vector<bool>& a, const std::vector<bool>& b) {
    long same = 0;
    for (std::size_t i = 0; i < a.size(); ++i) same += a[i] == b[i];
    return static_cast<double>(same) / static_cast<double>(a.size());
  };
  for (const auto& d : dark) EXPECT_NEAR(fraction(d), 0.5, 0.08);
  EXPECT_GT(agree(dark[0], dark[3]), 0.9);  // fore-left with hind-right
  EXPECT_LT(agree(dark[0], dark[1]), 0.1);  // left and right alternate
  stack_png({dir / "g.png", dir / "g.png"}, dir / "s.png");
  const Image s = read_png(dir / "s.png");
  EXPECT_EQ(s.width, 600);
  EXPECT_EQ(s.height, 520);
  EXPECT_THROW(stack_png({dir / "missing.png"}, dir / "t.png"), PlotError);
  EXPECT_FALSE(std::filesystem::exists(dir / "t.png"));
}
