// Material mixing rules (LIGGGHTS 3.8 hertz; Pravin et al. 2021 Appendix A).
#include "intrude/core/material.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace intrude {

double damping_beta(double restitution) {
  const double log_e = std::log(restitution);
  return log_e / std::sqrt(log_e * log_e + std::numbers::pi * std::numbers::pi);
}

PairParams make_pair_params(const Material& a, const Material& b, double restitution,
                            double friction) {
  PairParams p;
  // Eq. A8: 1/Y* = (1 - nu1^2)/Y1 + (1 - nu2^2)/Y2
  p.effective_youngs = 1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                              (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
  // Eq. A9: 1/G* = 2(2 - nu1)(1 + nu1)/Y1 + 2(2 - nu2)(1 + nu2)/Y2
  p.effective_shear =
      1.0 / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus +
             2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus);
  p.beta = damping_beta(restitution);
  p.friction = friction;
  p.restitution = restitution;
  return p;
}

std::uint32_t MaterialTable::add(const Material& m) {
  materials_.push_back(m);
  resize();
  return n_ - 1;
}

bool MaterialTable::contains(const std::string& name) const {
  for (const auto& m : materials_)
    if (m.name == name) return true;
  return false;
}

std::uint32_t MaterialTable::find(const std::string& name) const {
  for (std::uint32_t i = 0; i < n_; ++i)
    if (materials_[i].name == name) return i;
  throw std::invalid_argument("unknown material '" + name + "'");
}

void MaterialTable::resize() {
  const std::uint32_t old_n = n_;
  n_ = static_cast<std::uint32_t>(materials_.size());
  std::vector<PairParams> pairs(n_ * n_);
  std::vector<char> defined(n_ * n_, 0);
  for (std::uint32_t i = 0; i < old_n; ++i)
    for (std::uint32_t j = 0; j < old_n; ++j) {
      pairs[i * n_ + j] = pairs_[i * old_n + j];
      defined[i * n_ + j] = defined_[i * old_n + j];
    }
  pairs_.swap(pairs);
  defined_.swap(defined);
}

void MaterialTable::set_interaction(std::uint32_t a, std::uint32_t b, double restitution,
                                    double friction) {
  const PairParams p = make_pair_params(materials_[a], materials_[b], restitution, friction);
  pairs_[a * n_ + b] = p;
  pairs_[b * n_ + a] = p;
  defined_[a * n_ + b] = defined_[b * n_ + a] = 1;
}

bool MaterialTable::has_interaction(std::uint32_t a, std::uint32_t b) const {
  return defined_[a * n_ + b] != 0;
}

}  // namespace intrude
