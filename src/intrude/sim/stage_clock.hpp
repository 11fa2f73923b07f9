// Wall-clock timing of the step's stages (StageTimes).
#pragma once

#include <chrono>

namespace intrude {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace intrude
