#pragma once
/// @file halfspace_stiffness_matrix.hpp
/// @brief Exact P-SV dynamic stiffness of a visco-elastic half-space at its surface.
///
/// Only the down-going (decaying) P and S waves exist. With the conventions of
/// layer_stiffness_matrix.hpp, the surface state of the solutions P and (P - S)/k_S^2 is
///   P:            (kappa, -alpha, -2 mu kappa alpha, mu zeta)
///   (P - S)/k_S^2: (1/(kappa+nu), q/(kappa+alpha), mu (2 kappa q/(kappa+alpha) - 1),
///                   mu k_S^2/(kappa+nu)^2)
/// (the second written without subtraction: kappa - nu = k_S^2/(kappa + nu), etc.), so
/// the matrix keeps full precision in the static limit and at large kappa, where the
/// textbook P, S pair is degenerate. K = -T D^{-1} with D the displacements and T the
/// tractions of the two solutions.

#include "railvib/detail/small_linear_solve.hpp"

#include "railvib/ground/soil_layer.hpp"
#include "railvib/ground/vertical_wavenumbers.hpp"
#include "railvib/types.hpp"

namespace railvib::ground {

/// @brief Surface stiffness of a half-space, dofs (U, W) as in layer_stiffness().
/// @param kappa horizontal wavenumber [rad/m] >= 0; @param omega [rad/s]
/// Not defined at kappa = omega = 0 (a half-space has no static stiffness to a uniform
/// load); callers handle that point.
inline Matrix2c halfspace_stiffness(const WaveNumbers& w) {
  const Real kappa = w.kappa;
  const Complex a = w.alpha, b = w.nu, mu = w.mu, q = w.q;
  const Real k = kappa;
  Matrix2c displacement, traction;
  displacement << k, 1.0 / (k + b), -a, q / (k + a);
  traction << -2.0 * mu * k * a, mu * (2.0 * k * q / (k + a) - 1.0), mu * w.zeta, mu * w.ks2 / ((k + b) * (k + b));
  // K D = -T  <=>  D^T K^T = -T^T
  return -railvib::detail::solve(displacement.transpose(), traction.transpose()).transpose();
}

/// @brief halfspace_stiffness() from the material and (kappa [rad/m], omega [rad/s]).
inline Matrix2c halfspace_stiffness(const Material& material, Real kappa, Real omega) {
  return halfspace_stiffness(WaveNumbers(material, kappa, omega));
}

}  // namespace railvib::ground
