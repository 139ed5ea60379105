// `animat render` and `animat plot` end to end: options reach the figure, bad input exits 1 with
// one message and leaves no file. The figures' content is checked by test_render and test_plot.
#include <gtest/gtest.h>

#include "animat/tools/render.hpp"
#include "cli.hpp"
#include "synthetic_trace.hpp"

namespace animat {
namespace {
using namespace animat::tools;
using test::SyntheticBody;
using test::SyntheticTraceSpec;

struct CliFigures : ::testing::Test {
  std::filesystem::path dir = test::scratch_dir("cli-figures");
  // A second of synthetic swimming (or walking) is all a command needs to draw from.
  std::filesystem::path write(const std::string& name, SyntheticBody body = SyntheticBody::lamprey) {
    SyntheticTraceSpec s;
    s.body = body;
    s.duration_s = 1.0;
    auto p = dir / name;
    test::write_synthetic_trace(p, s);
    return p;
  }
};

TEST_F(CliFigures, RenderWritesTheStripAndReportsErrors) {
  const auto walk = write("walk.csv", SyntheticBody::salamander);
  const auto swim = write("swim.csv");
  const auto fig = dir / "fig.png";
  std::string output;
  const std::string animat = test::animat_binary().string();
  int rc = test::run_command(animat + " render --trace " + walk.string() + " --trace " + swim.string() + " --out " +
                                 fig.string() + " --frames 4 --width 700",
                             &output);
  EXPECT_EQ(rc, 0) << output;
  EXPECT_EQ(read_png(fig).width, 700);
  rc = test::run_command(
      animat + " render --trace " + (dir / "nope.csv").string() + " --out " + (dir / "x.png").string(), &output);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(output.find("animat render: trace '" + (dir / "nope.csv").string() + "' does not exist"), std::string::npos)
      << output;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
  rc = test::run_command(
      animat + " render --trace " + swim.string() + " --out " + (dir / "y.png").string() + " --layout diagonal",
      &output);
  EXPECT_NE(rc, 0);
  EXPECT_NE(output.find("--layout"), std::string::npos) << output;
  // --every takes seconds or a unit; an interval longer than the trace is a unit slip, refused.
  rc = test::run_command(
      animat + " render --trace " + swim.string() + " --out " + (dir / "ms.png").string() + " --every 250ms --frames 3",
      &output);
  EXPECT_EQ(rc, 0) << output;
  rc = test::run_command(
      animat + " render --trace " + swim.string() + " --out " + (dir / "slip.png").string() + " --every 250", &output);
  EXPECT_EQ(rc, 1) << output;
  EXPECT_NE(output.find("--every 250 is longer than the trace"), std::string::npos) << output;
  EXPECT_FALSE(std::filesystem::exists(dir / "slip.png"));
}

TEST_F(CliFigures, PlotWritesTheFigureAndReportsErrors) {
  const auto trace = write("swim.csv");
  const std::string animat = test::animat_binary().string();
  std::string output;
  int rc = test::run_command(
      animat + " plot --trace " + trace.string() + " --kind activity --segments 5,95 --out " + (dir / "a.svg").string(),
      &output);
  EXPECT_EQ(rc, 0) << output;
  const std::string svg = test::read_file(dir / "a.svg");
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u) << "an SVG file";
  for (const char* label : {">segment 5</text>", ">segment 95</text>"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  rc = test::run_command(animat + " plot --out " + (dir / "b.png").string(), &output);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(output.find("give one input"), std::string::npos) << output;
  rc = test::run_command(animat + " plot --trace " + trace.string() + " --kind joints --out " +
                             (dir / "j.png").string() + " --joints 3,12",
                         &output);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(output.find("joint 12 is not in the trace"), std::string::npos) << output;
}

}  // namespace
}  // namespace animat
