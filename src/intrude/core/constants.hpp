// Physical constants and the defaults that the World and the run config share, each written
// once here (SI units).
#pragma once

namespace intrude {

// Gravitational acceleration, m/s^2: the 9.81 of Pravin et al. 2021 and their LIGGGHTS inputs
// (not the 9.80665 of the SI standard; results depend on the value).
inline constexpr double kGravity = 9.81;

// Time step of Pravin et al. 2021 (Sec. II.A), s: the default of a World and of `intrude run`.
inline constexpr double kPaperTimestep = 5e-6;

}  // namespace intrude
