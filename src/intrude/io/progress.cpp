// Progress reporting to stderr (rewritten in place on a terminal, one line per report otherwise).
#include "intrude/io/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>

namespace intrude {

void ProgressPrinter::operator()(const Progress& p) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (printed_ && p.fraction < 1.0 &&
      std::chrono::duration<double>(now - last_).count() < min_interval_)
    return;
  last_ = now;
  const double eta = p.fraction > 0.0 ? p.elapsed_seconds * (1.0 - p.fraction) / p.fraction : 0.0;
  std::string where = p.depth != 0.0 ? fmt::format("depth {:7.2f} mm", p.depth * 1e3)
                                     : fmt::format("t {:8.4f} s", p.simulated_time);
  if (p.energy_ratio > 0.0) where += fmt::format("  KE/(N m g d) {:.2e}", p.energy_ratio);
  const bool tty = isatty(fileno(stderr));
  fmt::print(stderr, "{}{:8s} {}  {:5.1f} %  ETA {:6.0f} s  {:.3g} particle-steps/s{}",
             tty ? "\r" : "", p.phase, where, 100.0 * p.fraction, eta, p.particle_steps_per_second,
             tty ? "   " : "\n");
  std::fflush(stderr);
  printed_ = true;
}

void ProgressPrinter::finish() {
  if (enabled_ && printed_ && isatty(fileno(stderr))) fmt::print(stderr, "\n");
  printed_ = false;
}

}  // namespace intrude
