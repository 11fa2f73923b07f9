// How many OpenMP threads each step runs on, chosen from measured speed. The threads of a
// step meet at several barriers per step (one per stage); when another process shares the cores,
// a thread that is descheduled holds up its partner at every barrier, and a 2-thread run
// beside one busy process of equal priority runs several times slower than a 1-thread run
// beside it (bench/results/2026-12-18-busy-machine.md). The governor measures the steps' wall
// time in windows, tries the neighbouring team size (half or double, between 1 and the
// configured count) for one window now and then, and keeps whichever ran faster.
//
// Results do not depend on the team size (block_schedule.hpp), so switching between steps
// changes nothing but the speed. On a quiet machine a probe costs one window at the slower
// size; the probes become rarer (up to kMaxInterval windows apart) while they keep losing.
#pragma once

#include <array>
#include <cstdint>

namespace intrude {

class ThreadGovernor {
 public:
  // A measurement window lasts at least this long and this many steps.
  static constexpr double kWindowSeconds = 0.05;
  static constexpr std::uint32_t kWindowSteps = 2;
  // Windows between probes: the first probe comes after the first window, the next after
  // kFirstInterval windows; each probe that loses doubles the interval up to kMaxInterval
  // (12.8 s of windows of 0.05 s: a probe then costs 0.2 % on a quiet 2-core machine), a probe
  // that wins resets it. Below the configured size the interval stays under kMaxIntervalBelow:
  // when the other processes end, the remaining threads do not get faster, so only a probe
  // finds out.
  static constexpr std::uint32_t kFirstInterval = 16;
  static constexpr std::uint32_t kMaxInterval = 256;
  static constexpr std::uint32_t kMaxIntervalBelow = 128;
  // A probe must beat the current size by this factor to replace it.
  static constexpr double kSwitchGain = 1.05;
  // A window this much slower than the recent ones on the configured size (the machine got
  // busier), or faster on a smaller size (it got quieter), brings the next probe forward, but
  // not closer than kMinSpacing windows.
  static constexpr double kChangeRatio = 1.3;
  static constexpr std::uint32_t kMinSpacing = 4;
  // A probe running at under this fraction of the recent rate after kAbortSteps steps ends at
  // once, lost: beside a busy process a 2-thread step can take 30 times as long as a 1-thread
  // one, and a whole window of them would cost more than the probes are meant to save.
  static constexpr double kAbortFraction = 0.5;
  static constexpr std::uint32_t kAbortSteps = 1;

  // The team size for the next step, at most `configured` (omp_get_max_threads()). Without
  // `adapt` (or with one thread configured) it is `configured`.
  int begin_step(int configured, bool adapt);
  // The wall time of the step begin_step was called for.
  void end_step(double seconds);

  // Steps run so far at team size t (1 to 8; larger sizes are counted under 8), and the
  // number of times the governor changed the size.
  std::uint64_t steps_at(int t) const { return steps_at_[static_cast<std::size_t>(slot(t))]; }
  std::uint64_t steps_total() const;
  std::uint64_t switches() const { return switches_; }
  int team() const { return team_; }

 private:
  static int slot(int t) { return t < 1 ? 0 : (t > 8 ? 7 : t - 1); }
  int neighbour() const;  // the size to probe next
  void finish_window(double rate);

  int configured_ = 0;
  int team_ = 0;            // the size steady windows run at
  int probe_team_ = 0;      // the size of the current probe (0: no probe)
  int running_ = 0;         // the size of the step in progress
  bool adapting_ = false;   // the step in progress is measured
  bool probe_down_ = true;  // between 1 and the configured size: probe down next (else up)
  double window_time_ = 0.0;
  std::uint32_t window_steps_ = 0;
  double recent_rate_ = 0.0;  // steps/s, moving mean over the steady windows (0: none yet)
  std::uint32_t since_probe_ = 0;
  std::uint32_t interval_ = 1;
  std::uint64_t switches_ = 0;
  std::array<std::uint64_t, 8> steps_at_{};
};

}  // namespace intrude
