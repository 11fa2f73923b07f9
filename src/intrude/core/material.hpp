// Materials and the per-pair contact parameters derived from them (LIGGGHTS hertz mixing,
// Pravin et al. 2021 Appendix A, Eqs. A7-A9). Walls and intruders carry a material too.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace intrude {

struct Material {
  std::string name;
  double density = 1100.0;      // kg/m^3 (unused for walls and intruders)
  double youngs_modulus = 5e6;  // Pa
  double poisson_ratio = 0.3;
};

// What the Hertz-Mindlin kernel needs of a pair of materials; radius and mass enter per contact.
struct PairParams {
  double effective_youngs = 0.0;  // Y*, Eq. A8
  double effective_shear = 0.0;   // G*, Eq. A9
  double beta = 0.0;              // Eq. A7, negative for e < 1, zero for e = 1
  double friction = 0.0;          // Coulomb coefficient mu
  double restitution = 1.0;
};

// Eq. A7: beta = ln e / sqrt(ln^2 e + pi^2).
double damping_beta(double restitution);

PairParams make_pair_params(const Material& a, const Material& b, double restitution,
                            double friction);

// Symmetric table of pair parameters over all materials of a simulation.
class MaterialTable {
 public:
  std::uint32_t add(const Material& m);               // returns the material index
  std::uint32_t find(const std::string& name) const;  // throws if unknown
  bool contains(const std::string& name) const;
  // Sets restitution and friction for a pair (both orders).
  void set_interaction(std::uint32_t a, std::uint32_t b, double restitution, double friction);
  bool has_interaction(std::uint32_t a, std::uint32_t b) const;
  const PairParams& pair(std::uint32_t a, std::uint32_t b) const { return pairs_[a * n_ + b]; }
  const Material& material(std::uint32_t a) const { return materials_[a]; }
  std::uint32_t size() const { return n_; }

 private:
  void resize();
  std::vector<Material> materials_;
  std::vector<PairParams> pairs_;
  std::vector<char> defined_;
  std::uint32_t n_ = 0;
};

}  // namespace intrude
