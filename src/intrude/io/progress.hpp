// The progress line on stderr: phase, simulated time or depth, % done, ETA, particle-steps/s.
#pragma once

#include <chrono>

#include "intrude/scene/bed.hpp"

namespace intrude {

class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool enabled, double min_interval_s = 2.0)
      : enabled_(enabled), min_interval_(min_interval_s) {}
  void operator()(const Progress& p);
  void finish();  // ends the line

 private:
  bool enabled_;
  double min_interval_;
  bool printed_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace intrude
