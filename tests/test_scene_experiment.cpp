// Experiment (the run loop) and TraceWriter in process.
#include <algorithm>
#include <fstream>
#include <span>
#include <sstream>

#include <gtest/gtest.h>

#include "animat/scenes/experiment.hpp"
#include "animat/scenes/metrics.hpp"
#include "animat/scenes/output.hpp"
#include "animat/scenes/trace.hpp"
#include "paths.hpp"

using namespace animat;
namespace fs = std::filesystem;

namespace {
std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}
}  // namespace

// The experiment's loop is the network's own step with the scene's drive and kick: the same MN
// outputs bit for bit as driving build_cpg + Network::step by hand.
TEST(Experiment, MatchesTheNetworkSteppedByHand) {
  scenes::Scene s = scenes::parse_scene(
      "neural.segments = 20\nanalysis.last_lag_segment = 18\n"
      "drive.global = 0.5\ndrive.extra = 0.2\ndrive.asymmetry = 0.05\n"
      "simulation.duration_s = 2.5\nanalysis.settle_s = 1\n",
      "x.toml");
  scenes::Experiment e(s);
  auto cpg = neural::build_cpg(s.cpg);
  auto state = cpg.network().initial_state();
  cpg.apply_drive(s.drive, state);
  cpg.kick_left(state, s.initial.kick_left);
  std::vector<double> row;
  for (int k = 0; k < 3000; ++k) {
    e.step();
    cpg.apply_drive(s.drive, state);
    cpg.network().step(state, s.simulation.dt_s);
  }
  e.sample(row);
  ASSERT_EQ(row.size(), 41u);
  EXPECT_DOUBLE_EQ(row[0], 1.5);
  double sum = 0;
  for (int seg = 0; seg < 20; ++seg) {
    EXPECT_EQ(row[1 + 2 * seg], state.output[static_cast<size_t>(cpg.mn(seg, neural::Side::Left))]) << seg;
    EXPECT_EQ(row[2 + 2 * seg], state.output[static_cast<size_t>(cpg.mn(seg, neural::Side::Right))]) << seg;
    sum += row[1 + 2 * seg] + row[2 + 2 * seg];
  }
  EXPECT_GT(sum, 0.0);
}

TEST(Experiment, RunSamplesAtTheStatedInterval) {
  scenes::Scene s = scenes::parse_scene(
      "neural.segments = 1\ndrive.extra_segments = 0\n"
      "simulation.duration_s = 3\nsimulation.sample_interval_s = 0.01\n"
      "[[neural.connections]]\nfrom = \"CIN\"\nto = \"MN\"\ncontralateral = true\nweight = -2\n",
      "x.toml");
  scenes::Experiment e(s);
  EXPECT_EQ(e.total_steps(), 6000);
  EXPECT_EQ(e.steps_per_sample(), 20);
  auto dir = test::scratch_dir("experiment-run");
  scenes::TraceWriter trace(dir / "trace.csv", e.trace_header(), e.trace_columns());
  auto r = e.run(&trace);
  trace.commit();
  EXPECT_EQ(r.steps, 6000);
  EXPECT_EQ(r.samples, 301);
  EXPECT_EQ(trace.rows(), 301);
  EXPECT_DOUBLE_EQ(r.simulated_s, 3.0);
  auto j = scenes::metrics_json(e, r);
  EXPECT_EQ(j["units"], 8);
  EXPECT_DOUBLE_EQ(j["sample_interval_s"].get<double>(), 0.01);
  EXPECT_EQ(j["steps"], 6000);
  std::string text = read(dir / "trace.csv");
  EXPECT_NE(text.find("\n# sample_interval_s=0.01\n"), std::string::npos);
  EXPECT_NE(text.find("\n3,"), std::string::npos) << "last row at t = 3 s";
}

TEST(Experiment, EdgeCellSitesFromTheSceneAreBuilt) {
  scenes::Scene s = scenes::parse_scene(
      "neural.edge_cells.segments = [10, 50]\n"
      "[[neural.edge_cells.connections]]\nto = \"MN\"\nweight = 0.5\ncaudal_extent = 2\n",
      "x.toml");
  scenes::Experiment e(s);
  const auto* lamprey = dynamic_cast<const scenes::LampreyController*>(&e.controller());
  ASSERT_NE(lamprey, nullptr) << "a scene's default controller is Ekeberg's lamprey CPG";
  EXPECT_EQ(lamprey->cpg().edge_cell_sites(), 2);
  EXPECT_EQ(e.controller().unit_count(), 804);
}

namespace {
// A controller with no network (the seam a prescribed driver uses): every trunk joint's left MN
// held at 0.5, the right at 0, from t = 0.
class HoldLeft final : public scenes::Controller {
 public:
  explicit HoldLeft(int joints) : joints_(joints) {}
  int mn_pairs() const override { return joints_; }
  void mn_outputs(std::span<double> out) const override {
    for (int j = 0; j < joints_; ++j) {
      out[2 * static_cast<size_t>(j)] = 0.5;
      out[2 * static_cast<size_t>(j) + 1] = 0.0;
    }
  }
  void sense(const engine::Mechanics&) override {}
  void step(double, double) override {}
  void motor_output(std::span<double> m_left, std::span<double> m_right) const override {
    std::fill(m_left.begin(), m_left.end(), 0.5);
    std::fill(m_right.begin(), m_right.end(), 0.0);
  }

 private:
  int joints_;
};
}  // namespace

// The Experiment runs whatever controller it is given: here one without a network bends the
// body to the left and holds it; once the body has come to rest each joint sits at the muscle
// model's balance α·M_L = β(M_L + γ)φ.
TEST(Experiment, RunsAControllerWithoutANetwork) {
  scenes::Scene s =
      scenes::load_scene(test::shipped_scene("lamprey_swim.toml"), {"simulation.duration_s=6", "analysis.settle_s=1"});
  scenes::Experiment e(s, [](const scenes::Scene&, const engine::Body* body) {
    return std::make_unique<HoldLeft>(body->trunk_joint_count);
  });
  EXPECT_EQ(e.controller().network(), nullptr);
  EXPECT_EQ(e.controller().unit_count(), 0);
  EXPECT_EQ(e.trace_columns().size(), 1u + 2u * 9u + 30u + 9u);
  const auto r = e.run();
  ASSERT_FALSE(r.diverged) << r.divergence_reason;
  EXPECT_FALSE(r.oscillation.oscillating);
  const engine::MuscleParams m = s.body.trunk_muscle;
  const double balance = m.alpha_nm * 0.5 / (m.beta_nm_per_rad * (0.5 + m.gamma));
  for (int j = 0; j < 9; ++j) EXPECT_NEAR(e.mechanics()->joint_angle(j), balance, 0.02 * balance) << "joint " << j;
}

TEST(TraceWriter, HeaderFollowsTheTraceFormat) {
  auto dir = test::scratch_dir("trace-header");
  scenes::TraceHeader h;
  h.sample_interval_s = 0.005;
  h.scene = "scenes/lamprey_swim.toml";
  h.backend = "ode";
  h.medium = "water";
  h.links = {{0, engine::LinkKind::Trunk, 0.03, 0.02}, {10, engine::LinkKind::Limb, 0.04, 0.01}};
  h.limbs = {{0, 10, engine::Side::Left, engine::Girdle::Fore}};
  {
    scenes::TraceWriter w(dir / "trace.csv", h, {"t_s", "mn_left_000", "link00_x_m"});
    std::vector<double> row{0.0, 0.25, -1.5e-7};
    w.write_row(row);
    row = {0.005, 1.0 / 3.0, 0.1};
    w.write_row(row);
    EXPECT_THROW(w.write_row(std::vector<double>{1.0}), std::invalid_argument);
    w.commit();
  }
  EXPECT_EQ(read(dir / "trace.csv"),
            "# animat trace v1\n"
            "# sample_interval_s=0.005\n"
            "# scene=scenes/lamprey_swim.toml\n"
            "# backend=ode\n"
            "# medium=water\n"
            "# link=0,trunk,0.03,0.02\n"
            "# link=10,limb,0.04,0.01\n"
            "# limb=0,10,left,fore\n"
            "t_s,mn_left_000,link00_x_m\n"
            "0,0.25,-1.5e-07\n"
            "0.005,0.333333333,0.1\n");
  EXPECT_TRUE(test::temporaries_in(dir).empty());
}

TEST(TraceWriter, WithoutCommitTheEarlierFileStays) {
  auto dir = test::scratch_dir("trace-nocommit");
  scenes::write_file_atomically(dir / "trace.csv", "old\n");
  {
    scenes::TraceWriter w(dir / "trace.csv", scenes::TraceHeader{}, {"t_s"});
    w.write_row(std::vector<double>{1.0});
    EXPECT_TRUE(fs::exists(w.output().temp_path()));
    EXPECT_EQ(test::temporaries_in(dir).size(), 1u);
  }  // e.g. an exception unwinds past the writer
  EXPECT_EQ(read(dir / "trace.csv"), "old\n");
  EXPECT_TRUE(test::temporaries_in(dir).empty());
  { scenes::PendingFile f(dir / "trace.csv", "new\n"); }
  EXPECT_EQ(read(dir / "trace.csv"), "old\n");
  EXPECT_THROW(scenes::TraceWriter(dir / "no" / "such" / "dir" / "trace.csv", scenes::TraceHeader{}, {"t_s"}),
               scenes::OutputError);
}
