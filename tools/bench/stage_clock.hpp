#pragma once
// A StageObserver that reads the clock after each loop stage (scenes/loop.hpp) and adds the time
// since the previous read to that stage: the per-stage split of the loop benchmarks. Given to the
// mechanics as its StepObserver too, it splits the mechanics stage into the parts of an ODE step
// (engine::StepPart) and keeps the solve's time per number of pinned feet, from which the pins'
// share of the solve is estimated (docs/performance.md, "The walking stage").
#include <array>
#include <chrono>
#include <cstddef>
#include <ctime>

#include "animat/engine/mechanics.hpp"
#include "animat/scenes/loop.hpp"

namespace animat::bench {

// This thread's CPU time: unlike the wall clock, it does not count the time other jobs hold the core.
inline double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

class StageClock final : public scenes::StageObserver, public engine::StepObserver {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr std::size_t kMaxFeet = 4;
  void restart() { t_ = part_t_ = Clock::now(); }
  void after(scenes::Stage s) override {
    const Clock::time_point now = Clock::now();
    stage_s[static_cast<std::size_t>(s)] += std::chrono::duration<double>(now - t_).count();
    t_ = part_t_ = now;
  }
  void after(engine::StepPart p, int pinned_feet) override {
    const Clock::time_point now = Clock::now();
    const double d = std::chrono::duration<double>(now - part_t_).count();
    part_s[static_cast<std::size_t>(p)] += d;
    part_t_ = now;
    if (p == engine::StepPart::Solve && pinned_feet >= 0 && static_cast<std::size_t>(pinned_feet) <= kMaxFeet) {
      solve_s_by_feet[static_cast<std::size_t>(pinned_feet)] += d;
      steps_by_feet[static_cast<std::size_t>(pinned_feet)] += 1;
    }
  }
  std::array<double, scenes::kStageCount> stage_s{};    // s per stage, summed
  std::array<double, engine::kStepPartCount> part_s{};  // s per part of the mechanics step, summed
  std::array<double, kMaxFeet + 1> solve_s_by_feet{};   // solve time summed over steps with k feet pinned
  std::array<long long, kMaxFeet + 1> steps_by_feet{};

 private:
  Clock::time_point t_, part_t_;
};

}  // namespace animat::bench
