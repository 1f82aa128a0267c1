#pragma once
/// @file layered_ground_stiffness.hpp
/// @brief The surface stiffness of a layer resting on what lies below it, condensed in the
/// layer's own wave coefficients.
///
/// With the four solutions of layer_solutions() and coefficients c, the layer's bottom face
/// carries u_b = D_b c and the external force F_b c; what lies below (stiffness K_below)
/// pushes back with -K_below u_b, so E c = 0 with E = F_b + K_below D_b (E = D_b on a rigid
/// base). Two of the coefficients follow from the other two through the best-conditioned
/// 2x2 block of E (column pivoting over the six pairs), leaving a 4x2 basis N of the
/// admissible motions; then u_top = D_t N a, F_top = F_t N a and
/// K_top = (F_t N)(D_t N)^{-1}. Only 2x2 solves: about half the work of forming the 4x4
/// layer stiffness and its Schur complement, and no worse conditioned (in the travelling
/// basis the pivot pair is, as it should be, the up-going waves, which carry the
/// reflection from below).

#include <array>

#include "railvib/detail/small_linear_solve.hpp"
#include "railvib/ground/layer_stiffness_matrix.hpp"
#include "railvib/types.hpp"

namespace railvib::ground {

/// @brief 2x2 stiffness (dofs U = u_x/i, W) at the top of a layer resting on a substructure
/// of surface stiffness `below`, or on a rigid base when `below` is null.
/// @param thickness of the layer [m]; @param waves its wavenumbers at (kappa, omega), not
/// both zero (see LayeredGround).
inline Matrix2c stiffness_through_layer(Real thickness, const WaveNumbers& waves, const Matrix2c* below) {
  const auto basis = layer_solutions(thickness, waves);
  Eigen::Matrix<Complex, 2, 4> E, top_displacement, top_force;
  for (int j = 0; j < 4; ++j) {
    const Vector4c& b = basis[j].bottom;
    const Vector4c& t = basis[j].top;
    const Eigen::Matrix<Complex, 2, 1> bottom_displacement(b(0), b(1)), bottom_force(b(2), b(3));
    E.col(j) = below ? Eigen::Matrix<Complex, 2, 1>(bottom_force + (*below) * bottom_displacement)
                     : bottom_displacement;
    top_displacement.col(j) << t(0), t(1);
    top_force.col(j) << -t(2), -t(3);
  }
  static constexpr int pairs[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                      {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
  int best = 0;
  Real largest = -1.0;
  for (int p = 0; p < 6; ++p) {
    const int i = pairs[p][0], j = pairs[p][1];
    const Real size = railvib::detail::magnitude_l1(E(0, i) * E(1, j) - E(0, j) * E(1, i));
    if (size > largest) {
      largest = size;
      best = p;
    }
  }
  const int i = pairs[best][0], j = pairs[best][1], k = pairs[best][2], l = pairs[best][3];
  Matrix2c pivot, rest;
  pivot << E(0, i), E(0, j), E(1, i), E(1, j);
  rest << E(0, k), E(0, l), E(1, k), E(1, l);
  // coefficients (c_i, c_j) = -X (c_k, c_l)
  const Matrix2c X = railvib::detail::solve(pivot, rest);
  const auto admissible = [&](const Eigen::Matrix<Complex, 2, 4>& face) {
    Matrix2c out;
    out.col(0) = face.col(k) - face.col(i) * X(0, 0) - face.col(j) * X(1, 0);
    out.col(1) = face.col(l) - face.col(i) * X(0, 1) - face.col(j) * X(1, 1);
    return out;
  };
  const Matrix2c D = admissible(top_displacement), F = admissible(top_force);
  // K D = F  <=>  D^T K^T = F^T
  return railvib::detail::solve(Matrix2c(D.transpose()), Matrix2c(F.transpose())).transpose();
}

}  // namespace railvib::ground
