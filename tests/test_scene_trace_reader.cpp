// The streaming trace reader: header, columns, rows, poses, and one clear error per bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "animat/scenes/trace.hpp"
#include "paths.hpp"
#include "synthetic_trace.hpp"

namespace {
using namespace animat::scenes;
using animat::engine::Girdle;
using animat::engine::LinkKind;
using animat::engine::Side;
namespace cols = animat::scenes::trace_columns;
using animat::test::SyntheticBody;
using animat::test::SyntheticTraceSpec;

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
// Appending, not operator+ chains: GCC 12 reports a false -Wrestrict on those.
std::string quoted(const std::string& s) { return std::string(1, '\'').append(s).append(1, '\''); }
void write_all(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

// Replaces the `field`-th comma-separated field of the (1-based) line `line` of a file.
void corrupt_field(const std::filesystem::path& p, int line, int field, const std::string& replacement) {
  std::stringstream in(read_all(p));
  std::string out, l;
  for (int n = 1; std::getline(in, l); ++n) {
    if (n == line) {
      std::vector<std::string> f;
      std::stringstream ls(l);
      std::string x;
      while (std::getline(ls, x, ',')) f.push_back(x);
      f.at(static_cast<std::size_t>(field)) = replacement;
      l.clear();
      for (std::size_t i = 0; i < f.size(); ++i) l += (i ? "," : "") + f[i];
    }
    out += l + "\n";
  }
  write_all(p, out);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const TraceError& e) {
    return e.what();
  }
  return "(no error)";
}

struct TraceReaderTest : ::testing::Test {
  std::filesystem::path dir = animat::test::scratch_dir("trace_reader");
};

TEST_F(TraceReaderTest, ReadsHeaderOfSalamanderTrace) {
  SyntheticTraceSpec spec;
  spec.body = SyntheticBody::salamander;
  spec.duration_s = 0.5;
  const auto path = dir / "walk.csv";
  animat::test::write_synthetic_trace(path, spec);
  TraceReader r(path);
  const TraceHeader& h = r.header();
  EXPECT_DOUBLE_EQ(h.sample_interval_s, 0.005);
  EXPECT_EQ(h.medium, "ground");
  EXPECT_EQ(h.backend, "ode");
  EXPECT_EQ(h.scene, "synthetic_walk.toml");
  ASSERT_EQ(h.links.size(), 14u);
  EXPECT_EQ(h.trunk_link_count(), 10);
  EXPECT_DOUBLE_EQ(h.links[0].width_m, 0.020);
  EXPECT_DOUBLE_EQ(h.links[9].width_m, 0.0017);
  EXPECT_EQ(h.links[12].kind, LinkKind::Limb);
  EXPECT_DOUBLE_EQ(h.links[12].length_m, 0.040);
  ASSERT_EQ(h.limbs.size(), 4u);
  EXPECT_EQ(h.limbs[1].link, 11);
  EXPECT_EQ(h.limbs[1].side, Side::Right);
  EXPECT_EQ(h.limbs[2].girdle, Girdle::Hind);
  EXPECT_EQ(r.columns().front(), cols::kTime);
  EXPECT_TRUE(r.find_column(cols::limb_stance(3)).has_value());
  EXPECT_FALSE(r.find_column("link99_x_m").has_value());
}

TEST_F(TraceReaderTest, StreamsRowsAndPosesMatchingTheWriter) {
  SyntheticTraceSpec spec;
  spec.body = SyntheticBody::salamander;
  spec.duration_s = 1.0;
  const auto path = dir / "walk.csv";
  animat::test::write_synthetic_trace(path, spec);
  TraceReader r(path);
  const PoseColumns poses(r);
  long rows = 0;
  double max_err = 0.0;
  int stance_mismatch = 0;
  while (r.next()) {
    const double t = 0.005 * static_cast<double>(rows);
    EXPECT_NEAR(r.time(), t, 1e-9);
    const BodyFrame f = poses.read(r);
    const auto expect = animat::test::synthetic_links(spec, t);
    ASSERT_EQ(f.links.size(), expect.size());
    for (std::size_t i = 0; i < expect.size(); ++i)
      max_err = std::max({max_err, std::fabs(f.links[i].x_m - expect[i].x), std::fabs(f.links[i].y_m - expect[i].y),
                          std::fabs(f.links[i].theta_rad - expect[i].theta)});
    for (int k = 0; k < 4; ++k)
      stance_mismatch += f.stance[static_cast<std::size_t>(k)] != animat::test::synthetic_stance(spec, k, t);
    ++rows;
  }
  EXPECT_EQ(rows, 201);
  EXPECT_LT(max_err, 1e-8);
  EXPECT_EQ(stance_mismatch, 0);
  const TraceTimeSpan span = scan_time_span(path);
  EXPECT_EQ(span.rows, 201);
  EXPECT_NEAR(span.first_s, 0.0, 1e-12);
  EXPECT_NEAR(span.last_s, 1.0, 1e-9);
}

TEST_F(TraceReaderTest, MissingFileNamesThePath) {
  const auto path = dir / "nope" / "trace.csv";
  const std::string e = error_of([&] { TraceReader r(path); });
  EXPECT_NE(e.find(path.string()), std::string::npos) << e;
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
}

TEST_F(TraceReaderTest, MalformedNumberNamesFileLineAndColumn) {
  SyntheticTraceSpec spec;
  spec.duration_s = 0.1;
  const auto path = dir / "bad.csv";
  animat::test::write_synthetic_trace(path, spec);
  // Line 1 magic, 2 interval, 3 scene, 4 backend, 5 medium, 6-15 links, 16 columns, 17 first row.
  TraceReader probe(path);
  const std::size_t col = probe.column(cols::link_y(3));
  corrupt_field(path, 19, static_cast<int>(col), "0.1x");
  TraceReader r(path);
  const std::string e = error_of([&] {
    while (r.next()) {
    }
  });
  EXPECT_NE(e.find(path.string() + ":19:"), std::string::npos) << e;
  EXPECT_NE(e.find(quoted(cols::link_y(3))), std::string::npos) << e;
  EXPECT_NE(e.find("0.1x"), std::string::npos) << e;
}

TEST_F(TraceReaderTest, WrongColumnCountIsReported) {
  SyntheticTraceSpec spec;
  spec.duration_s = 0.1;
  spec.segments = 2;
  const auto path = dir / "short.csv";
  animat::test::write_synthetic_trace(path, spec);
  std::string text = read_all(path);
  text += "0.2,1,2,3\n";
  write_all(path, text);
  TraceReader r(path);
  const std::size_t n = r.columns().size();
  const std::string e = error_of([&] {
    while (r.next()) {
    }
  });
  EXPECT_NE(e.find(path.string() + ":"), std::string::npos) << e;
  EXPECT_NE(e.find("expected " + std::to_string(n) + " columns, found 4"), std::string::npos) << e;
}

TEST_F(TraceReaderTest, MissingMagicAndBadHeaderLinesAreReported) {
  const auto path = dir / "nomagic.csv";
  write_all(path, "t_s,mn_left_000\n0,1\n");
  std::string e = error_of([&] { TraceReader r(path); });
  EXPECT_NE(e.find(std::string(cols::kMagic)), std::string::npos) << e;
  EXPECT_NE(e.find(":1:"), std::string::npos) << e;

  write_all(path, std::string(cols::kMagic) + "\n# link=0,trunk,abc,0.02\nt_s\n0\n");
  e = error_of([&] { TraceReader r(path); });
  EXPECT_NE(e.find(path.string() + ":2: malformed link line"), std::string::npos) << e;

  write_all(path, std::string(cols::kMagic) + "\n# medium=lava\nt_s\n0\n");
  e = error_of([&] { TraceReader r(path); });
  EXPECT_NE(e.find("medium must be 'water' or 'ground'"), std::string::npos) << e;

  write_all(path, std::string(cols::kMagic) + "\nmn_left_000\n0\n");
  e = error_of([&] { TraceReader r(path); });
  EXPECT_NE(e.find("no 't_s' column"), std::string::npos) << e;

  write_all(path, "");
  e = error_of([&] { TraceReader r(path); });
  EXPECT_NE(e.find("is empty"), std::string::npos) << e;
}

TEST_F(TraceReaderTest, NeuralOnlyTraceHasNoPoses) {
  SyntheticTraceSpec spec;
  spec.body = SyntheticBody::neural_only;
  spec.duration_s = 0.1;
  const auto path = dir / "neural.csv";
  animat::test::write_synthetic_trace(path, spec);
  TraceReader r(path);
  EXPECT_TRUE(r.header().links.empty());
  EXPECT_TRUE(r.find_column(cols::mn_left(99)).has_value());
  const std::string e = error_of([&] { PoseColumns p(r); });
  EXPECT_NE(e.find(path.string()), std::string::npos) << e;
  EXPECT_NE(e.find("no pose columns"), std::string::npos) << e;
  EXPECT_NE(e.find(cols::link_x(0)), std::string::npos) << e;
}

TEST_F(TraceReaderTest, TimeOnlyPassSkipsParsingOtherColumns) {
  SyntheticTraceSpec spec;
  spec.duration_s = 0.05;
  const auto path = dir / "fast.csv";
  animat::test::write_synthetic_trace(path, spec);
  // A corrupt pose field does not stop the duration pass, but does stop a full read.
  corrupt_field(path, 18, 230, "oops");
  EXPECT_EQ(scan_time_span(path).rows, 11);
  TraceReader r(path);
  EXPECT_NE(error_of([&] {
              while (r.next()) {
              }
            }).find(":18:"),
            std::string::npos);
}

}  // namespace

namespace {
TEST_F(TraceReaderTest, RunDirectoryMeansItsTraceCsv) {
  SyntheticTraceSpec spec;
  spec.duration_s = 0.05;
  std::filesystem::create_directories(dir / "run");
  animat::test::write_synthetic_trace(dir / "run" / "trace.csv", spec);
  TraceReader r(dir / "run");
  EXPECT_EQ(r.path(), dir / "run" / "trace.csv");
  std::filesystem::create_directories(dir / "empty");
  const std::string e = error_of([&] { TraceReader bad(dir / "empty"); });
  EXPECT_NE(e.find("is a directory without a trace.csv"), std::string::npos) << e;
}
}  // namespace
