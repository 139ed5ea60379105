#include "animat/scenes/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "animat/ga/number_text.hpp"
#include "animat/ga/parallel.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/schema.hpp"
#include "animat/scenes/text.hpp"
#include "animat/scenes/summary.hpp"

namespace animat::scenes {
namespace {

constexpr const char* kOrigin = "--vary";
constexpr std::size_t kMaxPoints = 100000;  // a typo like 0:1:1e-9 should fail, not hang

[[noreturn]] void fail(const std::string& spec, const std::string& why) {
  throw SceneError(std::string(kOrigin) + " " + spec + ": " + why);
}

std::string opt_text(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? ga::exact_text(*v) : std::string();
}

SweepPoint sweep_point(const std::vector<std::string>& values, const Experiment& exp, const ExperimentResult& r) {
  SweepPoint p;
  static_cast<Summary&>(p) = summarise(exp.scene(), r);
  p.values = values;
  return p;
}

}  // namespace

SweepAxis parse_sweep_axis(const std::string& spec, const Scene& base) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos) fail(spec, "expected KEY=START:STOP:STEP or KEY=V1,V2,...");
  SweepAxis axis;
  axis.key = std::string(text::trim(std::string_view(spec).substr(0, eq)));
  const std::string rhs(text::trim(std::string_view(spec).substr(eq + 1)));
  if (axis.key.empty()) fail(spec, "no key before '='");

  const auto keys = scene_keys(base);
  const auto it = std::find_if(keys.begin(), keys.end(), [&](const KeyDoc& k) { return k.key == axis.key; });
  if (it == keys.end()) fail(spec, axis.key + ": unknown key (animat simulate --list-keys lists them)");
  if (it->type != "number" && it->type != "integer")
    fail(spec, axis.key + " is a " + it->type + " key; --vary takes number or integer keys");

  try {
    for (auto& p : text::parse_grid(rhs, kMaxPoints)) axis.values.push_back(std::move(p.text));
  } catch (const text::GridError& e) {
    fail(spec, axis.key + ": " + e.what());
  }
  if (axis.values.empty()) fail(spec, axis.key + ": no values");
  // Each value once against the key's own range and the scene's cross-checks, so a bad value is
  // reported before any point runs.
  for (const auto& v : axis.values) {
    Scene probe = base;
    apply_override(probe, axis.key + "=" + v, kOrigin);
  }
  return axis;
}

void check_sweep_size(const std::vector<SweepAxis>& axes, double max_points, const std::string& flag) {
  double total = 1.0;
  std::string keys;
  for (const auto& a : axes) {
    total *= static_cast<double>(a.values.size());
    keys += (keys.empty() ? "" : " x ") + a.key + " (" + std::to_string(a.values.size()) + ")";
  }
  const auto count = [](double v) { return ga::exact_text(v); };
  if (total > max_points)
    throw SceneError(std::string(kOrigin) + " " + keys + ": " + count(total) + " points, more than the " +
                     count(max_points) + " allowed per sweep" +
                     (flag.empty() ? std::string() : " (" + flag + " N raises the bound)"));
}

std::vector<Scene> sweep_scenes(const Scene& base, const std::vector<SweepAxis>& axes) {
  // Every point's scene is held at once: bounded whatever the caller checked.
  check_sweep_size(axes, static_cast<double>(kMaxPoints), "");
  if (axes.empty() || axes.size() > 2) throw SceneError(std::string(kOrigin) + ": give one or two keys to vary");
  if (axes.size() == 2 && axes[0].key == axes[1].key)
    throw SceneError(std::string(kOrigin) + ": " + axes[0].key + " is varied twice");
  std::vector<Scene> scenes;
  const std::size_t inner = axes.size() == 2 ? axes[1].values.size() : 1;
  for (std::size_t i = 0; i < axes[0].values.size(); ++i) {
    for (std::size_t j = 0; j < inner; ++j) {
      Scene s = base;
      std::vector<std::string> point{axes[0].key + "=" + axes[0].values[i]};
      if (axes.size() == 2) point.push_back(axes[1].key + "=" + axes[1].values[j]);
      apply_overrides(s, point, kOrigin);
      scenes.push_back(std::move(s));
    }
  }
  return scenes;
}

std::vector<SweepPoint> run_sweep(const Scene& base, const std::vector<SweepAxis>& axes, int threads,
                                  const std::function<void(std::size_t, std::size_t)>& on_point) {
  std::vector<Scene> scenes = sweep_scenes(base, axes);
  const std::size_t n = scenes.size();
  if (n == 0) return {};  // an axis built by hand with no values
  const std::size_t inner = axes.size() == 2 ? axes[1].values.size() : 1;
  std::vector<SweepPoint> points(n);
  // The shared work loop of every batch of independent runs (evolve uses it too): a failing point
  // ends the sweep with the error of the lowest failing index, whatever the thread count.
  std::atomic<std::size_t> done{0};
  ga::parallel_for(n, static_cast<std::size_t>(std::max(threads, 1)), [&](std::size_t i) {
    std::vector<std::string> values{axes[0].values[i / inner]};
    if (axes.size() == 2) values.push_back(axes[1].values[i % inner]);
    Experiment exp(std::move(scenes[i]));
    const ExperimentResult r = exp.run();
    points[i] = sweep_point(values, exp, r);
    if (on_point) on_point(++done, n);
  });
  return points;
}

std::string sweep_csv(const std::vector<SweepAxis>& axes, const std::vector<SweepPoint>& points) {
  std::ostringstream os;
  for (const auto& a : axes) os << a.key << ',';
  os << "oscillating,frequency_hz,lr_phase,phase_lag_per_segment,wavelength_body_lengths,speed_m_s,"
        "heading_change_rad,diverged\n";
  for (const auto& p : points) {
    for (const auto& v : p.values) os << v << ',';
    os << (p.oscillating ? 1 : 0) << ',' << ga::exact_text(p.frequency_hz) << ',' << ga::exact_text(p.lr_phase) << ','
       << ga::exact_text(p.phase_lag_per_segment) << ',' << opt_text(p.wavelength_body_lengths) << ','
       << opt_text(p.speed_m_s) << ',' << opt_text(p.heading_change_rad) << ',' << (p.diverged ? 1 : 0) << '\n';
  }
  return os.str();
}

std::string speed_table_csv(const std::vector<SweepAxis>& axes, const std::vector<SweepPoint>& points) {
  std::ostringstream os;
  os << "# speed of the centre of mass (m/s) against " << axes.at(0).key;
  if (axes.size() == 2) os << ", one series per value of " << axes[1].key;
  os << "\ndrive,speed_m_s,series\n";
  std::size_t skipped = 0;
  for (const auto& p : points) {
    if (!p.speed_m_s || !std::isfinite(*p.speed_m_s) || p.diverged) {
      ++skipped;
      continue;
    }
    const std::string series = axes.size() == 2 ? axes[1].key + "=" + p.values[1] : axes[0].key;
    os << p.values[0] << ',' << ga::exact_text(*p.speed_m_s) << ',' << series << '\n';
  }
  if (skipped > 0) os << "# " << skipped << " point(s) without a speed (no body, or diverged) left out\n";
  return os.str();
}

}  // namespace animat::scenes
