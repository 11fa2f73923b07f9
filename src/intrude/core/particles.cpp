// Particle arrays: creation and reordering.
#include "intrude/core/particles.hpp"

#include <numbers>

namespace intrude {

void Particles::add(const Vec3& x, const Vec3& v, const Vec3& w, double r, double density,
                    std::uint32_t mat) {
  const double m = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  position.push_back(x);
  velocity.push_back(v);
  angular_velocity.push_back(w);
  force.push_back({});
  torque.push_back({});
  radius.push_back(r);
  mass.push_back(m);
  inv_mass.push_back(1.0 / m);
  inv_inertia.push_back(1.0 / (kSphereInertiaFactor * m * r * r));
  material.push_back(mat);
  id.push_back(static_cast<std::uint32_t>(id.size()));
}

namespace {
template <class T>
void apply_order(std::vector<T>& a, const std::vector<std::uint32_t>& order) {
  std::vector<T> out(a.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
  a.swap(out);
}
}  // namespace

void Particles::permute(const std::vector<std::uint32_t>& order) {
  apply_order(position, order);
  apply_order(velocity, order);
  apply_order(angular_velocity, order);
  apply_order(force, order);
  apply_order(torque, order);
  apply_order(radius, order);
  apply_order(mass, order);
  apply_order(inv_mass, order);
  apply_order(inv_inertia, order);
  apply_order(material, order);
  apply_order(id, order);
}

}  // namespace intrude
