// Off-screen strips: size, content, the world-to-pixel mapping, feet, determinism, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "animat/scenes/trace.hpp"
#include "animat/tools/render.hpp"
#include "paths.hpp"
#include "synthetic_trace.hpp"

namespace {
using namespace animat::tools;
using animat::test::SyntheticBody;
using animat::test::SyntheticTraceSpec;

bool near_colour(Image::Rgb p, Rgb8 c, int tol) {
  return std::abs(p.r - c.r) <= tol && std::abs(p.g - c.g) <= tol && std::abs(p.b - c.b) <= tol;
}
Image::Rgb pixel(const Image& img, StripPlan::Point p) {
  return img.at(static_cast<int>(std::floor(p.x)), static_cast<int>(std::floor(p.y)));
}
std::string bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
// Files in `dir` other than the ones we expect: temporary files must never be left behind.
std::vector<std::string> listing(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

struct RenderTest : ::testing::Test {
  std::filesystem::path dir = animat::test::scratch_dir("render");
  SyntheticTraceSpec straight() const {
    SyntheticTraceSpec s;
    s.head_amplitude_m = 0.0;
    s.tail_amplitude_m = 0.0;
    s.duration_s = 1.0;
    return s;
  }
  SyntheticTraceSpec walking() const {
    SyntheticTraceSpec s;
    s.body = SyntheticBody::salamander;
    s.speed_m_s = 0.05;
    s.frequency_hz = 1.0;
    s.head_amplitude_m = 0.003;
    s.tail_amplitude_m = 0.01;
    s.duration_s = 1.0;
    return s;
  }
  std::filesystem::path write(const std::string& name, const SyntheticTraceSpec& s) {
    auto p = dir / name;
    animat::test::write_synthetic_trace(p, s);
    return p;
  }
};

TEST_F(RenderTest, StripHasExpectedSizeHeadWhereItsWorldPositionMapsAndBackgroundElsewhere) {
  const auto spec = straight();
  const auto trace = write("swim.csv", spec);
  RenderOptions o;
  o.width_px = 900;
  o.height_px = 360;
  o.frames = 3;  // t = 0, 0.5, 1.0 s
  const RenderedStrip r = render_strip_image({trace}, o);
  ASSERT_EQ(r.image.width, 900);
  ASSERT_EQ(r.image.height, 360);
  ASSERT_EQ(r.plan.snapshots.size(), 3u);

  long body_pixels = 0, water_pixels = 0;
  for (int y = 0; y < r.image.height; ++y)
    for (int x = 0; x < r.image.width; ++x) {
      body_pixels += near_colour(r.image.at(x, y), strip_colours::body, 0);
      water_pixels += near_colour(r.image.at(x, y), strip_colours::water, 0);
    }
  // Not blank: three bodies of ~0.3 m x ~0.017 m (mean width) at the plan's scale.
  const double scale = r.plan.scale_px_per_m;
  const double expected_body = 3 * 0.3 * 0.0155 * scale * scale;
  EXPECT_GT(body_pixels, 0.7 * expected_body);
  EXPECT_LT(body_pixels, 1.3 * expected_body);
  EXPECT_GT(water_pixels, 0.3 * 900 * 360);

  for (std::size_t k = 0; k < 3; ++k) {
    const double t = 0.5 * static_cast<double>(k);
    EXPECT_NEAR(r.plan.snapshots[k].t_s, t, 1e-9);
    const auto links = animat::test::synthetic_links(spec, t);
    // The head link's centre is body-coloured; 25 mm to its left (outside the 10 mm half-width)
    // and 10 mm ahead of the snout is water.
    EXPECT_TRUE(near_colour(pixel(r.image, r.plan.to_pixel(k, links[0].x, links[0].y)), strip_colours::body, 2))
        << "snapshot " << k;
    const double tip_x = spec.x0_m + spec.speed_m_s * t;
    const auto ahead = r.plan.to_pixel(k, tip_x + 0.01, 0.0);
    const auto beside = r.plan.to_pixel(k, links[0].x, 0.014);
    EXPECT_TRUE(near_colour(pixel(r.image, beside), strip_colours::water, 0)) << "snapshot " << k;
    // Unless a grid dot happens to be there, ahead of the snout is water too.
    const auto p = pixel(r.image, ahead);
    EXPECT_TRUE(near_colour(p, strip_colours::water, 0) || near_colour(p, strip_colours::water_grid, 60))
        << "snapshot " << k;
  }
  // The mapping is the drawn one, independently of the plan: the head moves 75 mm between
  // snapshots, and the dotted grid lines, fixed in the world, are 100 mm apart.
  const auto h0 = r.plan.to_pixel(0, 0.0, 0.0), h2 = r.plan.to_pixel(2, 0.15, 0.0);
  EXPECT_NEAR(h2.x - h0.x, 0.15 * scale, 1e-9);
  const int row = static_cast<int>(r.plan.snapshots[0].clip_y_px + 2);
  std::vector<int> grid_columns;
  for (int x = 0; x < r.image.width; ++x)
    if (r.image.at(x, row).b < 200 && r.image.at(x, row).r < 190) grid_columns.push_back(x);
  std::vector<double> centres;  // a dot may cover two columns
  for (std::size_t i = 0; i < grid_columns.size(); ++i) {
    if (i > 0 && grid_columns[i] == grid_columns[i - 1] + 1) continue;
    centres.push_back(grid_columns[i]);
  }
  ASSERT_GE(centres.size(), 3u) << "row " << row;
  for (std::size_t i = 1; i < centres.size(); ++i) EXPECT_NEAR(centres[i] - centres[i - 1], 0.1 * scale, 1.5);
}

TEST_F(RenderTest, UndulatingBodyCoversEveryLinkCentreAndNotItsMirrorImage) {
  // A straight body cannot tell a flipped y axis from a right one; an undulating one can.
  SyntheticTraceSpec spec;
  spec.duration_s = 1.0;
  const auto trace = write("wave.csv", spec);
  RenderOptions o;
  o.width_px = 1000;
  o.every_s = 0.2;
  const RenderedStrip r = render_strip_image({trace}, o);
  ASSERT_EQ(r.plan.snapshots.size(), 6u);
  int covered = 0, mirrored_body = 0, checked_mirror = 0;
  for (std::size_t k = 0; k < r.plan.snapshots.size(); ++k) {
    const auto links = animat::test::synthetic_links(spec, r.plan.snapshots[k].t_s);
    for (std::size_t i = 0; i < 9; ++i) {  // the last link is 1.7 mm wide: a pixel or two
      covered += near_colour(pixel(r.image, r.plan.to_pixel(k, links[i].x, links[i].y)), strip_colours::body, 2);
      // Reflected about the band's centre line, a link well off the axis lands on water.
      const double yc = r.plan.snapshots[k].y0_m;
      if (std::fabs(links[i].y - yc) > 0.02) {
        ++checked_mirror;
        mirrored_body +=
            near_colour(pixel(r.image, r.plan.to_pixel(k, links[i].x, 2 * yc - links[i].y)), strip_colours::body, 2);
      }
    }
  }
  EXPECT_EQ(covered, 6 * 9);
  EXPECT_GT(checked_mirror, 5);
  EXPECT_EQ(mirrored_body, 0);
}

TEST_F(RenderTest, AutomaticHeightKeepsTheAspectAndHonoursFrames) {
  const auto trace = write("swim.csv", straight());
  RenderOptions o;
  o.width_px = 1000;
  o.every_s = 0.25;  // 0, .25, .5, .75, 1.0
  const RenderedStrip r = render_strip_image({trace}, o);
  EXPECT_EQ(r.image.width, 1000);
  EXPECT_EQ(r.plan.snapshots.size(), 5u);
  EXPECT_GT(r.image.height, 100);
  // Stack: snapshots top to bottom in time order, all sharing the world x axis.
  for (std::size_t k = 1; k < 5; ++k) {
    EXPECT_GT(r.plan.snapshots[k].origin_y_px, r.plan.snapshots[k - 1].origin_y_px);
    EXPECT_DOUBLE_EQ(r.plan.to_pixel(k, 0.1, 0.0).x, r.plan.to_pixel(0, 0.1, 0.0).x);
  }
  o.layout = StripLayout::row;
  const RenderedStrip row = render_strip_image({trace}, o);
  for (std::size_t k = 1; k < 5; ++k) EXPECT_GT(row.plan.snapshots[k].clip_x_px, row.plan.snapshots[k - 1].clip_x_px);
}

TEST_F(RenderTest, StanceFootIsFilledAndSwingFootIsOpen) {
  const auto spec = walking();
  const auto trace = write("walk.csv", spec);
  RenderOptions o;
  o.width_px = 800;
  o.frames = 1;  // t = 0: left fore and right hind in stance, the other two in swing
  const RenderedStrip r = render_strip_image({trace}, o);
  const auto links = animat::test::synthetic_links(spec, 0.0);
  const double scale = r.plan.scale_px_per_m;
  int checked_stance = 0, checked_swing = 0;
  for (int k = 0; k < 4; ++k) {
    const auto& l = links[static_cast<std::size_t>(10 + k)];
    const double fx = l.x + 0.5 * animat::test::kLimbLength_m * std::cos(l.theta);
    const double fy = l.y + 0.5 * animat::test::kLimbLength_m * std::sin(l.theta);
    const auto c = r.plan.to_pixel(0, fx, fy);
    const bool stance = animat::test::synthetic_stance(spec, k, 0.0);
    int red_near = 0;
    const double radius = std::max(3.0, 0.005 * scale);
    for (int i = 0; i < 32; ++i) {
      const double a = 2 * 3.14159265358979 * i / 32;
      red_near += near_colour(pixel(r.image, {c.x + (radius - 0.7) * std::cos(a), c.y + (radius - 0.7) * std::sin(a)}),
                              strip_colours::foot, 40);
    }
    EXPECT_GE(red_near, 24) << "limb " << k << ": the circle is drawn";
    const auto centre = pixel(r.image, c);
    if (stance) {
      EXPECT_TRUE(near_colour(centre, strip_colours::foot, 2)) << "limb " << k;
      ++checked_stance;
    } else {
      EXPECT_TRUE(near_colour(centre, strip_colours::ground, 2)) << "limb " << k;
      ++checked_swing;
    }
  }
  EXPECT_EQ(checked_stance, 2);
  EXPECT_EQ(checked_swing, 2);
}

TEST_F(RenderTest, SameTraceRendersToTheSameBytes) {
  const auto trace = write("walk.csv", walking());
  const auto a = dir / "a.png", b = dir / "b.png";
  RenderOptions o;
  o.width_px = 900;
  o.frames = 4;
  render_strip(trace, a, o);
  render_strip(trace, b, o);
  const std::string x = bytes_of(a), y = bytes_of(b);
  ASSERT_GT(x.size(), 1000u);
  EXPECT_EQ(x, y);
  const Image img = read_png(a);
  EXPECT_EQ(img.width, 900);
  // Concurrent callers are serialised, not interleaved: same pixels from two threads.
  o.width_px = 600;
  RenderedStrip r1, r2;
  std::thread t1([&] { r1 = render_strip_image({trace}, o); });
  std::thread t2([&] { r2 = render_strip_image({trace}, o); });
  t1.join();
  t2.join();
  EXPECT_EQ(r1.image.rgb, r2.image.rgb);
}

TEST_F(RenderTest, CombinedFigurePutsTheFirstTraceOnTop) {
  const auto walk = write("walk.csv", walking());
  const auto swim = write("swim.csv", straight());
  RenderOptions o;
  o.width_px = 800;
  o.frames = 3;
  const RenderedStrip both = render_strip_image({walk, swim}, o);
  const RenderedStrip top = render_strip_image({walk}, o);
  ASSERT_EQ(both.plan.snapshots.size(), 6u);
  EXPECT_GT(both.image.height, top.image.height);
  const auto& v_top = both.plan.snapshots[0];
  const auto& v_bottom = both.plan.snapshots[5];
  EXPECT_LT(v_top.origin_y_px, v_bottom.origin_y_px);
  EXPECT_TRUE(near_colour(both.image.at(static_cast<int>(v_top.clip_x_px + 3), static_cast<int>(v_top.clip_y_px + 1)),
                          strip_colours::ground, 0));
  EXPECT_TRUE(near_colour(both.image.at(static_cast<int>(v_bottom.clip_x_px + 3),
                                        static_cast<int>(v_bottom.clip_y_px + v_bottom.clip_h_px - 2)),
                          strip_colours::water, 0));
}

TEST_F(RenderTest, BadInputGivesOneClearErrorAndLeavesNoPartialFile) {
  const auto out = dir / "out.png";
  auto expect_error = [&](const std::function<void()>& f, const std::string& needle) {
    std::string message = "(no error)";
    try {
      f();
    } catch (const std::exception& e) {
      message = e.what();
    }
    EXPECT_NE(message.find(needle), std::string::npos) << message;
  };
  // Missing trace.
  expect_error([&] { render_strip(dir / "missing.csv", out); }, (dir / "missing.csv").string() + "' does not exist");
  // Malformed trace: a bad number deep in the file, after rendering could have started.
  auto spec = straight();
  const auto bad = write("bad.csv", spec);
  {
    std::ifstream in(bad);
    std::stringstream s;
    s << in.rdbuf();
    std::string text = s.str();
    const auto pos = text.find("\n0.500000,");
    ASSERT_NE(pos, std::string::npos);
    text.replace(pos + 1, 8, "0.5zz000");
    std::ofstream(bad) << text;
  }
  expect_error([&] { render_strip(bad, out); }, "malformed number '0.5zz000'");
  // A trace without poses (neural-only scene).
  spec.body = SyntheticBody::neural_only;
  spec.duration_s = 0.1;
  const auto neural = write("neural.csv", spec);
  expect_error([&] { render_strip(neural, out); }, "no pose columns");
  // Unwritable outputs.
  const auto good = write("good.csv", straight());
  expect_error([&] { render_strip(good, dir / "no_such_dir" / "x.png"); }, "does not exist");
  expect_error([&] { render_strip(good, dir); }, "is a directory");
  // Bad options.
  RenderOptions o;
  o.every_s = -1.0;
  expect_error([&] { render_strip(good, out, o); }, "--every must be > 0 s");
  EXPECT_FALSE(std::filesystem::exists(out));
  // An existing output survives a failed render untouched.
  std::ofstream(out) << "previous figure";
  expect_error([&] { render_strip(bad, out); }, "malformed number");
  EXPECT_EQ(bytes_of(out), "previous figure");
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"bad.csv", "good.csv", "neural.csv", "out.png"}));
}

TEST_F(RenderTest, VideoPipesRawFramesToFfmpegOrSaysItIsMissing) {
  const auto trace = write("swim.csv", straight());
  VideoOptions v;
  v.width_px = 320;
  v.height_px = 180;
  v.fps = 10.0;  // 1 s of trace at 10 fps: t = 0, 0.1, ..., 1.0
  v.ffmpeg = "animat-no-such-ffmpeg";
  std::string message;
  try {
    render_video(trace, dir / "v.mp4", v);
  } catch (const RenderError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("not on PATH"), std::string::npos) << message;
  EXPECT_FALSE(std::filesystem::exists(dir / "v.mp4"));
  // A stand-in ffmpeg that stores its input shows exactly what is piped: 11 raw RGB frames.
  const auto fake = dir / "fake-ffmpeg";
  std::ofstream(fake) << "#!/bin/sh\nfor a; do out=$a; done\ncat > \"$out\"\n";
  std::filesystem::permissions(fake, std::filesystem::perms::owner_all);
  v.ffmpeg = fake.string();
  render_video(trace, dir / "v.mp4", v);
  EXPECT_EQ(std::filesystem::file_size(dir / "v.mp4"), 11u * 320u * 180u * 3u);
  if (!find_executable("ffmpeg").empty()) {
    v.ffmpeg = "ffmpeg";
    render_video(trace, dir / "real.mp4", v);
    EXPECT_GT(std::filesystem::file_size(dir / "real.mp4"), 1000u);
  }
}

}  // namespace
