#pragma once
// A StageObserver that reads the clock after each loop stage (scenes/loop.hpp) and adds the time
// since the previous read to that stage: the per-stage split of the loop benchmarks.
#include <array>
#include <chrono>
#include <cstddef>

#include "animat/scenes/loop.hpp"

namespace animat::bench {

class StageClock final : public scenes::StageObserver {
 public:
  using Clock = std::chrono::steady_clock;
  void restart() { t_ = Clock::now(); }
  void after(scenes::Stage s) override {
    const Clock::time_point now = Clock::now();
    stage_s[static_cast<std::size_t>(s)] += std::chrono::duration<double>(now - t_).count();
    t_ = now;
  }
  std::array<double, scenes::kStageCount> stage_s{};  // s per stage, summed

 private:
  Clock::time_point t_;
};

}  // namespace animat::bench
