// ThreadGovernor: the team size follows the measured speed of the steps. Step times come from
// a model of the machine (seconds per step at each team size, with noise), not from a clock.
#include "intrude/sim/thread_governor.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <random>

namespace intrude {
namespace {

// Runs `steps` steps with configured = 2; step_time(team, step) gives each step's wall time.
void drive(ThreadGovernor& g, int steps, const std::function<double(int, int)>& step_time,
           bool adapt = true, int configured = 2) {
  for (int s = 0; s < steps; ++s) {
    const int team = g.begin_step(configured, adapt);
    ASSERT_GE(team, 1);
    ASSERT_LE(team, configured);
    g.end_step(step_time(team, s));
  }
}

// Quiet machine: 2 threads take 1 ms a step, 1 thread 1.8 ms (with +-20 % noise per step).
// The governor stays on 2 threads; the probes on 1 thread are under 1 % of the steps.
TEST(ThreadGovernor, QuietMachineKeepsAllThreads) {
  ThreadGovernor g;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(0.8, 1.2);
  drive(g, 200000, [&](int team, int) { return (team == 2 ? 1.0e-3 : 1.8e-3) * noise(rng); });
  EXPECT_EQ(g.team(), 2);
  EXPECT_EQ(g.switches(), 0u);
  EXPECT_EQ(g.steps_total(), 200000u);
  EXPECT_GT(g.steps_at(1), 0u);  // it did probe
  EXPECT_LT(static_cast<double>(g.steps_at(1)), 0.01 * 200000);
}

// Busy machine (one competitor on the two cores): 2 threads stall at the barriers, 6 ms a
// step; 1 thread 2 ms. The governor moves to 1 thread at its first probe and stays there; its
// later probes on 2 threads take under 2 % of the time.
TEST(ThreadGovernor, BusyMachineDropsToOneThread) {
  ThreadGovernor g;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> noise(0.5, 1.5);
  int first_switch = -1;
  drive(g, 50000, [&](int team, int s) {
    if (g.team() == 1 && first_switch < 0) first_switch = s;
    return (team == 2 ? 6.0e-3 : 2.0e-3) * noise(rng);
  });
  EXPECT_EQ(g.team(), 1);
  // The first probe follows the first window (about 0.05 s on 2 threads) and takes one
  // window on 1 thread; the later probes on 2 threads end after kAbortSteps steps.
  EXPECT_GE(first_switch, 0);
  EXPECT_LT(first_switch, 2 * (0.05 / 6.0e-3 + 1) + 0.05 / 2.0e-3 + 5);
  const double time2 = 6.0e-3 * static_cast<double>(g.steps_at(2));
  const double time1 = 2.0e-3 * static_cast<double>(g.steps_at(1));
  EXPECT_LT(time2, 0.02 * (time1 + time2));
}

// The machine gets busy half way and quiet again later: the team size follows both changes
// within a few windows of the change.
TEST(ThreadGovernor, FollowsTheMachineBothWays) {
  ThreadGovernor g;
  const auto time_of = [](bool busy, int team) {
    return busy ? (team == 2 ? 6.0e-3 : 2.0e-3) : (team == 2 ? 1.0e-3 : 1.8e-3);
  };
  drive(g, 20000, [&](int team, int) { return time_of(false, team); });
  EXPECT_EQ(g.team(), 2);
  // Busy: within 2000 steps (6 s at 2 threads, at most 12 s at 1) the team is down to 1.
  int busy_switch = -1;
  drive(g, 5000, [&](int team, int s) {
    if (team == 1 && busy_switch < 0) busy_switch = s;
    return time_of(true, team);
  });
  EXPECT_GE(busy_switch, 0);
  EXPECT_LT(busy_switch, 2000);
  EXPECT_EQ(g.team(), 1);
  // Quiet again: one thread is hardly faster than before, only a probe finds out; below the
  // configured size they come at most kMaxIntervalBelow windows apart.
  int quiet_switch = -1;
  drive(g, 20000, [&](int team, int s) {
    if (team == 2 && g.team() == 2 && quiet_switch < 0) quiet_switch = s;
    return time_of(false, team);
  });
  EXPECT_EQ(g.team(), 2);
  EXPECT_GE(quiet_switch, 0);
  EXPECT_LT(quiet_switch, (ThreadGovernor::kMaxIntervalBelow + 2) * 0.05 / 1.8e-3);
}

// Not adapting, or one thread configured: always the configured count, never a probe.
TEST(ThreadGovernor, HoldsTheConfiguredCountWhenNotAdapting) {
  ThreadGovernor g;
  drive(
      g, 20000, [](int team, int) { return team == 2 ? 6.0e-3 : 2.0e-3; }, false);
  EXPECT_EQ(g.steps_at(2), 20000u);
  EXPECT_EQ(g.steps_at(1), 0u);
  ThreadGovernor one;
  drive(
      one, 20000, [](int, int) { return 1.0e-3; }, true, 1);
  EXPECT_EQ(one.steps_at(1), 20000u);
  EXPECT_EQ(one.switches(), 0u);
}

// A new configured count (the user's omp_set_num_threads) starts over at that count.
TEST(ThreadGovernor, StartsOverWhenTheConfiguredCountChanges) {
  ThreadGovernor g;
  drive(g, 20000, [](int team, int) { return team == 2 ? 6.0e-3 : 2.0e-3; });
  ASSERT_EQ(g.team(), 1);
  EXPECT_EQ(g.begin_step(4, true), 4);
  g.end_step(1.0e-3);
  EXPECT_EQ(g.team(), 4);
  EXPECT_EQ(g.steps_total(), 20001u);  // the counts are kept
}

}  // namespace
}  // namespace intrude
