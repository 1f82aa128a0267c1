#pragma once
/// @file undamped_stiffness.hpp
/// @brief The P-SV stiffness matrices of an undamped layer and half-space in real arithmetic,
/// for the modal (dispersion) analysis.
///
/// Without damping and for real kappa, omega the layer stiffness of
/// layer_stiffness_matrix.hpp is real (it is an even function of both vertical wavenumbers,
/// i.e. a function of a^2 = kappa^2 - k_P^2 and b^2 = kappa^2 - k_S^2, which are real and of
/// either sign). These functions evaluate the same basis of solutions as layer_solutions()
/// (see that file for the three failure modes it avoids) with real numbers only:
///  - centred solutions use C(x) = cosh(sqrt(x) s) and N(x) = sinh(sqrt(x) s)/sqrt(x) of the
///    signed x = a^2, i.e. cos(|a| s) and sin(|a| s)/|a| for a propagating wave (x < 0);
///  - travelling (exponential) solutions are only used for an evanescent wave (a > 0 real);
///  - since k_S > k_P, b^2 < a^2: the S wave is never the more evanescent one, so the mixed
///    basis is always "travelling P, centred S".
/// Real arithmetic is about five times faster than the complex kernel, which matters in the
/// root searches of dispersion.hpp. The half-space version needs kappa >= k_S (a trapped
/// wave: both vertical wavenumbers real), where the half-space stiffness is real as well.

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <Eigen/Core>

#include "railvib/detail/special_functions.hpp"
#include "railvib/ground/layer_stiffness_matrix.hpp"
#include "railvib/ground/soil_layer.hpp"
#include "railvib/types.hpp"

namespace railvib::ground {

using Matrix2r = Eigen::Matrix<Real, 2, 2>;
using Matrix4r = Eigen::Matrix<Real, 4, 4>;
using Vector4r = Eigen::Matrix<Real, 4, 1>;

namespace detail {

/// sqrt(kappa^2 - k^2) as (kappa - k)(kappa + k): relative accuracy near kappa = k.
inline Real signed_square(Real kappa, Real k) { return (kappa - k) * (kappa + k); }

/// C = cosh(a s) and N = sinh(a s)/a for a^2 = x of either sign (a = i|a| for x < 0 gives
/// cos(|a| s) and sin(|a| s)/|a|); both entire in x, so continuous through x = 0.
inline void centred_functions(Real x, Real s, Real& C, Real& N) {
  const Real g2 = x * s * s;  // (a s)^2, signed
  if (std::abs(g2) < 0.0625) {  // |a s| < 0.25: Taylor series in (a s)^2 (next term < 1e-17)
    N = s * (1.0 + g2 / 6.0 * (1.0 + g2 / 20.0 * (1.0 + g2 / 42.0 * (1.0 + g2 / 72.0 * (1.0 + g2 / 110.0)))));
    C = 1.0 + g2 / 2.0 * (1.0 + g2 / 12.0 * (1.0 + g2 / 30.0 * (1.0 + g2 / 56.0 * (1.0 + g2 / 90.0))));
  } else if (x > 0.0) {
    const Real a = std::sqrt(x);
    C = std::cosh(a * s);
    N = std::sinh(a * s) / a;
  } else {
    const Real a = std::sqrt(-x);
    C = std::cos(a * s);
    N = std::sin(a * s) / a;
  }
}

inline Vector4r mirror_real(const Vector4r& v) { return Vector4r(v(0), -v(1), -v(2), v(3)); }

}  // namespace detail

/// @brief Real 4x4 P-SV stiffness of an undamped layer: layer_stiffness() with loss factor
/// 0, dofs (U_top, W_top, U_bottom, W_bottom), U = u_x / i. The material's loss factor is
/// ignored; @param thickness [m] > 0; @param kappa [rad/m] >= 0; @param omega [rad/s].
///
/// The layer is symmetric under the mirror z -> h - z, which maps a solution's state
/// (U, W, T_x, T_z) at depth z to (U, -W, -T_x, T_z) at h - z; with R = diag(1, -1) on
/// (U, W), face displacements and face forces both transform as (top, bottom) ->
/// (R bottom, R top), so K11 = R K22 R and K21 = R K12 R. On mirror-even motions
/// (u_top = v, u_bottom = R v) the top force is K_e v with K_e = K11 + K12 R, on
/// mirror-odd ones (u_bottom = -R v) it is K_o v with K_o = K11 - K12 R. Each follows from
/// two solutions of that parity by a 2x2 solve, K_e = F_e D_e^{-1} (top-face forces and
/// displacements), and then K11 = (K_e + K_o)/2, K12 = (K_e - K_o) R / 2. The parity pairs:
/// centred basis, even {P_even, S_odd} (U even in s = z - h/2), odd {P_odd, S_even} (or the
/// static combinations (P_even - kappa S_odd)/k_S^2, even, and (S_even - kappa P_odd)/k_S^2,
/// odd); travelling basis, each wave plus / minus its mirror image. Changing a basis by
/// these sums and differences is orthogonal up to a factor 2, so the conditioning of the
/// basis of layer_stiffness_matrix.hpp is kept.
inline Matrix4r undamped_layer_stiffness(const Material& material, Real thickness, Real kappa, Real omega) {
  const Real h = thickness;
  const Real mu = material.shear_modulus(), q = material.shear_to_p_modulus_ratio();
  if (kappa == 0.0 && omega == 0.0) return static_column_stiffness<Real>(material, h);
  const Real k = kappa;
  const Real ks2 = material.density * omega * omega / mu;
  const Real ks = std::sqrt(ks2), kp = std::sqrt(q) * ks;
  const Real a2 = detail::signed_square(k, kp), b2 = detail::signed_square(k, ks);  // a^2, b^2
  const Real a = a2 > 0.0 ? std::sqrt(a2) : 0.0, b = b2 > 0.0 ? std::sqrt(b2) : 0.0;  // Re a, Re b
  const Real zeta = 2.0 * k * k - ks2;
  const Real reach_p = a * h, reach_s = b * h;
  const bool both_centred = reach_p <= 2.0 && reach_s <= 2.0;
  const bool both_travelling = !both_centred && reach_p >= 0.5 && reach_s >= 0.5;

  // Top-face states (U, W, T_x, T_z) of two mirror-even and two mirror-odd solutions.
  Vector4r even1, even2, odd1, odd2;
  const Real s = 0.5 * h;  // the top face is at s = -h/2, where N (odd in s) is -N(h/2)
  Real Ca = 0, Na = 0, Cb = 0, Nb = 0;
  const auto P_even = [&](Real C, Real N) { return Vector4r(k * C, a2 * N, 2.0 * mu * k * a2 * N, mu * zeta * C); };
  const auto P_odd = [&](Real C, Real N) { return Vector4r(k * N, C, 2.0 * mu * k * C, mu * zeta * N); };
  const auto S_even = [&](Real C, Real N) { return Vector4r(b2 * N, k * C, mu * zeta * C, 2.0 * mu * k * b2 * N); };
  const auto S_odd = [&](Real C, Real N) { return Vector4r(C, k * N, mu * zeta * N, 2.0 * mu * k * C); };
  // A travelling P wave normalised at the top and its mirror image (normalised at the bottom).
  const auto travelling_p = [&](Vector4r& plus, Vector4r& minus) {
    const Vector4r vP(k, -a, -2.0 * mu * k * a, mu * zeta);
    const Vector4r image = detail::mirror_real(vP) * std::exp(-a * h);
    plus = vP + image;
    minus = vP - image;
  };

  if (both_centred) {
    detail::centred_functions(a2, s, Ca, Na);
    detail::centred_functions(b2, s, Cb, Nb);
    even1 = P_even(Ca, -Na);
    odd1 = P_odd(Ca, -Na);
    if (ks2 < k * k) {
      // Static combinations (layer_stiffness_matrix.hpp), at the top (odd parts negated).
      const Real dC = railvib::detail::cosh_divided_difference(a, b, s);
      const Real dN = -railvib::detail::sinh_over_divided_difference(a, b, s);
      const Real r = 1.0 - q;
      const Real X = a2 * r * dN + q * Nb, Y = -b2 * r * dN + Na;
      even2 = Vector4r(k * r * dC, X, mu * k * (2.0 * X - Nb), mu * (2.0 * k * k * r * dC - Ca));
      odd2 = Vector4r(Y, -k * r * dC, mu * (-2.0 * k * k * r * dC - Cb), mu * k * (2.0 * Y - Na));
    } else {
      even2 = S_odd(Cb, -Nb);
      odd2 = S_even(Cb, -Nb);
    }
  } else if (both_travelling) {
    travelling_p(even1, odd1);
    const Real Ea = std::exp(-a * h);
    const Vector4r vS(b, -k, -mu * zeta, 2.0 * mu * k * b);
    // (P - S)/k_S^2 normalised at the top, its state at the bottom, and its mirror image.
    const Vector4r dPS(1.0 / (k + b), q / (k + a), mu * (2.0 * k * q / (k + a) - 1.0), mu * ks2 / ((k + b) * (k + b)));
    const Vector4r Q_bottom = dPS * Ea + vS * ((1.0 - q) / (a + b) * railvib::detail::exp_divided_difference(a, b, h));
    even2 = dPS + detail::mirror_real(Q_bottom);
    odd2 = dPS - detail::mirror_real(Q_bottom);
  } else {  // travelling P (reach_p > 2), centred S (reach_s < 1/2): b^2 < a^2 always
    travelling_p(even1, odd1);
    detail::centred_functions(b2, s, Cb, Nb);
    even2 = S_odd(Cb, -Nb);
    odd2 = S_even(Cb, -Nb);
  }

  // K_e = F D^{-1} with D = [U; W] and F = -[T_x; T_z] of the two solutions (columns).
  const auto parity_stiffness = [](const Vector4r& u, const Vector4r& v) {
    const Real inverse_det = 1.0 / (u(0) * v(1) - v(0) * u(1));
    // D^{-1} = [v1 -v0; -u1 u0] / det
    Matrix2r K;
    K(0, 0) = -(u(2) * v(1) - v(2) * u(1)) * inverse_det;
    K(0, 1) = -(-u(2) * v(0) + v(2) * u(0)) * inverse_det;
    K(1, 0) = -(u(3) * v(1) - v(3) * u(1)) * inverse_det;
    K(1, 1) = -(-u(3) * v(0) + v(3) * u(0)) * inverse_det;
    return K;
  };
  const Matrix2r Ke = parity_stiffness(even1, even2), Ko = parity_stiffness(odd1, odd2);
  Matrix2r K11 = 0.5 * (Ke + Ko), K12 = 0.5 * (Ke - Ko);
  K12.col(1) *= -1.0;  // (K_e - K_o) R / 2
  Matrix4r K;
  K.topLeftCorner<2, 2>() = K11;
  K.topRightCorner<2, 2>() = K12;
  // K21 = R K12 R, K22 = R K11 R (R = diag(1, -1) flips the off-diagonal signs)
  K.bottomLeftCorner<2, 2>() << K12(0, 0), -K12(0, 1), -K12(1, 0), K12(1, 1);
  K.bottomRightCorner<2, 2>() << K11(0, 0), -K11(0, 1), -K11(1, 0), K11(1, 1);
  return K;
}

/// @brief Real 2x2 surface stiffness of an undamped half-space for a trapped wave,
/// kappa >= k_S = omega / c_S (halfspace_stiffness() with loss factor 0).
/// @throws std::invalid_argument below k_S (the half-space radiates; K is complex there).
inline Matrix2r undamped_halfspace_stiffness(const Material& material, Real kappa, Real omega) {
  const Real mu = material.shear_modulus(), q = material.shear_to_p_modulus_ratio();
  const Real k = kappa;
  const Real ks2 = material.density * omega * omega / mu;
  const Real ks = std::sqrt(ks2), kp = std::sqrt(q) * ks;
  // A relative shortfall of a few ulps (kappa = omega / c_S rounded) counts as kappa = k_S.
  if (!(k > 0.0) || k < ks * (1.0 - 1e-12))
    throw std::invalid_argument("undamped_halfspace_stiffness needs kappa >= omega / c_S > 0");
  const Real a = std::sqrt(detail::signed_square(k, kp));
  const Real b = std::sqrt(std::max(detail::signed_square(k, ks), 0.0));
  const Real zeta = 2.0 * k * k - ks2;
  // Solutions P and (P - S)/k_S^2 (halfspace_stiffness_matrix.hpp); K D = -T.
  const Real d00 = k, d01 = 1.0 / (k + b), d10 = -a, d11 = q / (k + a);
  const Real t00 = -2.0 * mu * k * a, t01 = mu * (2.0 * k * q / (k + a) - 1.0), t10 = mu * zeta,
             t11 = mu * ks2 / ((k + b) * (k + b));
  // K = -T D^{-1}, D^{-1} = [d11 -d01; -d10 d00] / det D
  const Real inverse_det = 1.0 / (d00 * d11 - d01 * d10);
  Matrix2r K;
  K(0, 0) = -(t00 * d11 - t01 * d10) * inverse_det;
  K(0, 1) = -(-t00 * d01 + t01 * d00) * inverse_det;
  K(1, 0) = -(t10 * d11 - t11 * d10) * inverse_det;
  K(1, 1) = -(-t10 * d01 + t11 * d00) * inverse_det;
  return K;
}

}  // namespace railvib::ground
