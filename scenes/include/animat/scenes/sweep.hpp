#pragma once
// A parameter sweep: one scene evaluated over a grid of values of one or two numeric keys, the
// points spread over worker threads. Each point is its own Scene and Experiment (models and state
// are per evaluation), and results are stored by grid index, so the table is the same whatever
// the thread count. No traces: a sweep keeps only each point's summary (a few doubles).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "animat/scenes/scene.hpp"
#include "animat/scenes/summary.hpp"

namespace animat::scenes {

// One varied key and its values, kept as the text that is applied with apply_override, so the
// value written to the table is exactly the value that ran.
struct SweepAxis {
  std::string key;                  // dotted scene key, e.g. "drive.global"
  std::vector<std::string> values;  // in sweep order
};

// Parses "KEY=START:STOP:STEP" (STOP included when it lies on the grid, to 1e-9 of a step) or
// "KEY=V1,V2,...". The key must be a number or integer key of `base`, and every value must be
// accepted by it (apply_override on a copy of `base`). Throws SceneError naming the key.
SweepAxis parse_sweep_axis(const std::string& spec, const Scene& base);

// The summary of one grid point. Optional fields are absent when the run does not have them
// (no oscillation, no body, diverged before settling).
// One grid point: the values of its axes and the run's Summary.
struct SweepPoint : Summary {
  std::vector<std::string> values;  // one per axis, as in SweepAxis::values
};

// Every point of the grid (first axis outermost), each `base` plus "--vary" overrides, validated
// before anything runs. Throws SceneError for a combination the scene rejects.
std::vector<Scene> sweep_scenes(const Scene& base, const std::vector<SweepAxis>& axes);

// The default bound on a grid's points (the product over the axes), which the command can raise.
inline constexpr double kDefaultMaxSweepPoints = 10000;
// Throws SceneError naming the --vary keys and the point count when the grid has more than
// `max_points` points; `flag` is how the user raises the bound, for the message.
void check_sweep_size(const std::vector<SweepAxis>& axes, double max_points, const std::string& flag);

// Runs the grid on `threads` worker threads (≥ 1; more than the point count is clamped).
// The returned points are in grid order. An exception thrown by a point (e.g. a model that cannot
// be built) is rethrown after all workers have stopped: the lowest failing index wins, so the
// error is the same whatever the thread count. `on_point(done, total)`, if given, is called
// after each point, from the worker threads (it must be thread-safe).
std::vector<SweepPoint> run_sweep(const Scene& base, const std::vector<SweepAxis>& axes, int threads,
                                  const std::function<void(std::size_t, std::size_t)>& on_point = {});

// sweep.csv: a header naming the axes' keys, then oscillating, frequency_hz, lr_phase,
// phase_lag_per_segment, wavelength_body_lengths, speed_m_s, heading_change_rad, diverged; one
// row per point. Numbers as the shortest text that reads back exactly (ga::exact_text); absent
// quantities are empty fields; booleans are 0/1.
std::string sweep_csv(const std::vector<SweepAxis>& axes, const std::vector<SweepPoint>& points);

// The table `animat plot --speed-vs-drive` reads: drive,speed_m_s,series with drive = the first
// axis's value and series = "KEY=VALUE" of the second axis (or the first axis's key alone).
// Points without a speed (no body, diverged) are left out, with a '#' comment saying so.
std::string speed_table_csv(const std::vector<SweepAxis>& axes, const std::vector<SweepPoint>& points);

}  // namespace animat::scenes
