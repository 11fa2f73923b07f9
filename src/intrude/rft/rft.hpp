// Resistive force theory (RFT): the force of a granular medium on a body moving slowly through
// it as a sum over the body's surface elements, each feeling a stress alpha |z| that depends
// only on its orientation and direction of motion and grows linearly with its depth |z| below
// the free surface (docs/rft.md). Two models:
//  - 2D RFT with the generic coefficients of Li, Zhang & Goldman, Science 339, 1408 (2013):
//    the discrete Fourier fit of alpha_z(beta, gamma) and alpha_x(beta, gamma), scaled by the
//    medium's zeta = alpha_z(0, pi/2) (a horizontal plate pushed straight down);
//  - 3D-RFT of Agarwal, Goldman & Kamrin, PNAS 120, e2214017120 (2023): the 20-term cubic fits
//    f1, f2, f3 of the generic response, scaled by xi_n, with the tangential stress capped by
//    the surface friction.
// Only leading elements (outward normal facing the element's velocity) below the free surface
// feel a stress; elements are the body's surface triangles, cut at the free surface and split
// until no edge is longer than a given size, so that the depth, linear over each piece, is
// integrated exactly by the piece's centroid.
#pragma once

#include <string_view>
#include <vector>

#include "intrude/boundary/body.hpp"
#include "intrude/boundary/tessellate.hpp"

namespace intrude::rft {

// Li et al. 2013, generic medium: dimensionless, alpha_z(0, pi/2) = 1. beta: the tilt of the
// plate (its downward-facing normal turned by beta towards the horizontal direction of motion),
// gamma: the direction of motion below the horizontal (pi/2: straight down), both in
// [-pi/2, pi/2]. alpha_z: the vertical stress on the plate, up positive; alpha_x: the horizontal
// one, positive against the horizontal direction of motion.
struct Alpha2 {
  double x = 0.0, z = 0.0;
};
Alpha2 li2013_generic(double beta, double gamma);

// The nine coefficients of Li et al. 2013 (Fig. 2 and its supplement), generic medium.
struct Li2013Coefficients {
  double a00 = 0.206, a10 = 0.169, b11 = 0.212, b01 = 0.358, b_11 = 0.055;
  double c11 = -0.124, c01 = 0.253, c_11 = 0.007, d10 = 0.088;
};

// Agarwal et al. 2023: the generic response f1, f2, f3 (each a cubic in x1 = sin gamma,
// x2 = cos beta, x3 = cos psi cos gamma sin beta + sin gamma cos beta, 20 terms) and
// alpha = f1 n + f2 v - f3 z (n the element's downward-facing unit normal, v the unit direction
// of motion, z up): dimensionless, before the friction cap.
struct Fits3 {
  double f1 = 0.0, f2 = 0.0, f3 = 0.0;
};
Fits3 agarwal2023_fits(double x1, double x2, double x3);
Vec3 agarwal2023_generic(const Vec3& n_down, const Vec3& v_hat);
// The coefficient table c_i^k (k = 1..20 in the order 1, x1, x2, x3, x1^2, x2^2, x3^2, x1 x2,
// x2 x3, x3 x1, x1^3, x2^3, x3^3, x1 x2^2, x2 x1^2, x2 x3^2, x3 x2^2, x3 x1^2, x1 x3^2,
// x1 x2 x3), as used (docs/rft.md says where each entry comes from).
extern const double kAgarwal2023Fit[3][20];

// xi_n of Agarwal et al. 2023 from the medium's internal friction coefficient mu_int and its
// critical-state density rho_c (kg/m^3): xi_n = rho_c g (894 mu^3 - 386 mu^2 + 89 mu), N/m^3.
double agarwal2023_xi_n(double internal_friction, double critical_density, double gravity);

enum class Model { kLi2013, kAgarwal2023 };
std::string_view model_name(Model m);

struct Medium {
  Model model = Model::kLi2013;
  double scale = 0.0;             // zeta (2D) or xi_n (3D), N/m^3
  double surface_friction = 0.5;  // 3D: the tangential stress is at most this times the normal
  double surface_height = 0.0;    // z of the free surface, m
};

// The stress per unit depth (N/m^3) of the medium on a leading element with outward unit
// normal n moving with velocity v (zero for a trailing element, n.v <= 0). 2D RFT on an
// element whose normal is not in the vertical plane of its motion: the tilt is that of the
// normal projected onto the plane, and the stress is scaled by the projection's length (the
// element's area seen in that plane).
Vec3 element_stress(const Medium& m, const Vec3& n, const Vec3& v);

// A piece of a body's surface: centroid, outward unit normal, area.
struct Element {
  Vec3 centre, normal;
  double area = 0.0;
};
// The parts of triangle (a, b, c) (counter-clockwise seen from outside) below z = top, split
// until no edge is longer than max_edge (> 0), appended to out.
void submerged_elements(const Vec3& a, const Vec3& b, const Vec3& c, double top, double max_edge,
                        std::vector<Element>& out);

struct Wrench {
  Vec3 force, torque;  // of the medium on the body; torque about the body's reference point
};
// RFT force and torque on body b at its pose and velocities. Curved primitives are cut into
// `sides` facets around their axis; elements are split to at most max_edge.
// The buffers of body_wrench, kept between calls by a caller that makes many.
struct RftScratch {
  SurfaceTriangles surface;
  std::vector<Element> elements;
};
// `elements`, if given, gets the number of submerged elements.
Wrench body_wrench(const Medium& m, const Body& b, double max_edge, int sides = 64,
                   std::size_t* elements = nullptr, RftScratch* scratch = nullptr);

}  // namespace intrude::rft
