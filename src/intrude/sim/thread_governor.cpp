#include "intrude/sim/thread_governor.hpp"

#include <algorithm>

namespace intrude {

int ThreadGovernor::begin_step(int configured, bool adapt) {
  configured = std::max(configured, 1);
  if (configured != configured_) {  // first step, or the user changed the count: start over
    const auto counts = steps_at_;
    const auto switches = switches_;
    *this = ThreadGovernor{};
    configured_ = team_ = configured;
    steps_at_ = counts;
    switches_ = switches;
  }
  adapting_ = adapt && configured_ > 1;
  running_ = !adapting_ ? configured_ : (probe_team_ ? probe_team_ : team_);
  return running_;
}

void ThreadGovernor::end_step(double seconds) {
  ++steps_at_[static_cast<std::size_t>(slot(running_))];
  if (!adapting_) return;
  window_time_ += seconds;
  ++window_steps_;
  const double rate = static_cast<double>(window_steps_) / window_time_;
  const bool hopeless =
      probe_team_ && window_steps_ >= kAbortSteps && rate < kAbortFraction * recent_rate_;
  if (!hopeless && (window_steps_ < kWindowSteps || window_time_ < kWindowSeconds)) return;
  window_time_ = 0.0;
  window_steps_ = 0;
  finish_window(rate);
}

void ThreadGovernor::finish_window(double rate) {
  if (probe_team_) {
    // The probe against the recent steady windows (moving mean: one window is noisy).
    if (rate > kSwitchGain * recent_rate_) {
      team_ = probe_team_;
      ++switches_;
      interval_ = kFirstInterval;
      recent_rate_ = rate;
    } else {
      const std::uint32_t most = team_ < configured_ ? kMaxIntervalBelow : kMaxInterval;
      interval_ = std::clamp(2 * interval_, kFirstInterval, most);
    }
    probe_team_ = 0;
    since_probe_ = 0;
    return;
  }
  ++since_probe_;
  const bool changed = recent_rate_ > 0.0 && since_probe_ >= kMinSpacing &&
                       (team_ < configured_ ? rate > kChangeRatio * recent_rate_
                                            : kChangeRatio * rate < recent_rate_);
  recent_rate_ = recent_rate_ > 0.0 ? 0.5 * (recent_rate_ + rate) : rate;
  if (changed) interval_ = kFirstInterval;
  if (since_probe_ >= interval_ || changed) {
    const int n = neighbour();
    if (n != team_) probe_team_ = n;
    probe_down_ = !probe_down_;
    since_probe_ = 0;
  }
}

int ThreadGovernor::neighbour() const {
  const int down = std::max(1, team_ / 2), up = std::min(configured_, 2 * team_);
  if (team_ >= configured_) return down;
  if (team_ <= 1) return up;
  return probe_down_ ? down : up;
}

std::uint64_t ThreadGovernor::steps_total() const {
  std::uint64_t s = 0;
  for (std::uint64_t v : steps_at_) s += v;
  return s;
}

}  // namespace intrude
