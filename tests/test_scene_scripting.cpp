// What a script driving the libraries relies on (the Python module, tools/python): a SceneError's
// key, file and line apart from its message; an Experiment's network inputs written between steps;
// a motor command of the caller's in place of the controller's.
#include <cmath>
#include <span>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "animat/scenes/controller.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/scene.hpp"
#include "paths.hpp"

using namespace animat;
using animat::scenes::SceneError;

namespace {

SceneError error_of(std::string_view text, const std::vector<std::string>& sets = {}) {
  try {
    scenes::parse_scene(text, "x.toml", sets);
  } catch (const SceneError& e) {
    return e;
  }
  ADD_FAILURE() << "no error";
  return SceneError("(no error)");
}

scenes::Scene lamprey(double duration_s) {
  return scenes::load_scene(test::source_dir() / "scenes/lamprey_swim.toml",
                            {"simulation.duration_s=" + std::to_string(duration_s), "analysis.settle_s=0.1"});
}

// The trace row of a run stepped to its end.
std::vector<double> last_row(scenes::Experiment& e) {
  e.run();
  std::vector<double> row;
  e.sample(row);
  return row;
}

}  // namespace

TEST(SceneScripting, ErrorNamesKeyFileAndLine) {
  const auto e = error_of("description = \"x\"\n[drive]\nglobal = 0.4\nglobl = 0.5\n");
  EXPECT_EQ(e.key, "drive.globl");
  EXPECT_EQ(e.file, "x.toml");
  EXPECT_EQ(e.line, 4);
  EXPECT_NE(std::string(e.what()).find("drive.globl"), std::string::npos);

  const auto range = error_of("[simulation]\n\ndt_s = -1.0\n");
  EXPECT_EQ(range.key, "simulation.dt_s");
  EXPECT_EQ(range.line, 3);

  // An entry of an array of tables: the field's own line.
  const auto entry =
      error_of("[[neural.connections]]\nsource = \"EIN\"\ntarget = \"CIN\"\nweight = 1.0\nsidee = \"ipsi\"\n");
  EXPECT_EQ(entry.key, "neural.connections[0].sidee");
  EXPECT_EQ(entry.line, 5);

  const auto syntax = error_of("[drive]\nglobal = = 1\n");
  EXPECT_EQ(syntax.key, "");
  EXPECT_EQ(syntax.file, "x.toml");
  EXPECT_EQ(syntax.line, 2);
}

TEST(SceneScripting, OverrideAndCrossKeyErrorsNameTheirKey) {
  const auto set = error_of("", {"drive.global=50"});
  EXPECT_EQ(set.key, "drive.global");
  EXPECT_EQ(set.file, "--set");
  EXPECT_EQ(set.line, 0);
  const auto cross = error_of("[drive]\nwalking = 0.5\n");
  EXPECT_EQ(cross.key, "drive.walking");
  EXPECT_EQ(cross.file, "x.toml");
  try {
    scenes::load_scene(test::source_dir() / "no/such.toml");
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file, (test::source_dir() / "no/such.toml").string());
    EXPECT_EQ(e.key, "");
  }
}

TEST(SceneScripting, DriveWrittenBetweenStepsEqualsTheScenesDrive) {
  scenes::Scene with = lamprey(0.3);
  scenes::apply_override(with, "drive.global=0.6");
  scenes::Experiment a(with);
  scenes::Experiment b(lamprey(0.3));
  ASSERT_NE(b.network_inputs(), nullptr);
  neural::Drive drive = with.drive;  // the plan a caller's brainstem sets, applied as the controller does
  dynamic_cast<const scenes::LampreyController&>(b.controller()).cpg().apply_drive(drive, *b.network_inputs());
  EXPECT_EQ(last_row(a), last_row(b));
}

TEST(SceneScripting, MotorOverrideReplacesTheControllersCommand) {
  scenes::Experiment e(lamprey(0.3));
  const std::size_t n = e.plant()->body->joints.size();
  std::vector<double> left(n, 0.8), right(n, 0.0);
  e.override_motor(left, right);
  EXPECT_TRUE(e.motor_overridden());
  e.run();
  EXPECT_EQ(e.plant()->m_left, left);
  EXPECT_EQ(e.plant()->m_right, right);
  for (int j = 0; j < e.plant()->body->trunk_joint_count; ++j) EXPECT_GT(e.mechanics()->joint_angle(j), 0.0) << j;
  e.clear_motor_override();
  EXPECT_FALSE(e.motor_overridden());

  EXPECT_THROW(e.override_motor(std::vector<double>(n + 1, 0.0), std::vector<double>(n + 1, 0.0)),
               std::invalid_argument);
  EXPECT_THROW(e.override_motor(std::vector<double>(n, 1.5), right), std::invalid_argument);
  EXPECT_THROW(e.override_motor(std::vector<double>(n, std::nan("")), right), std::invalid_argument);
  scenes::Experiment neural(scenes::default_scene());
  EXPECT_THROW(neural.override_motor(left, right), std::invalid_argument);
}

TEST(SceneScripting, WithoutOverrideTheStepIsTheLoops) {
  scenes::Experiment a(lamprey(0.2));
  scenes::Experiment b(lamprey(0.2));
  const std::size_t n = b.plant()->body->joints.size();
  b.override_motor(std::vector<double>(n, 0.5), std::vector<double>(n, 0.5));
  b.clear_motor_override();
  EXPECT_EQ(last_row(a), last_row(b));
}
