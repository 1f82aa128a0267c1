#pragma once
/// @file layer_stiffness_matrix.hpp
/// @brief Exact P-SV dynamic stiffness matrix of a visco-elastic layer (Kausel & Roesset
/// 1981, BSSA 71), built on a basis of solutions that stays well conditioned everywhere.
///
/// Fields vary as exp(i omega t + i kappa x). With u_x = i U, sigma_xz = i T_x the P-SV
/// equations are real for real kappa, omega and no damping, and the stiffness matrix is
/// symmetric. The state at depth z is (U, W, T_x, T_z) with W = u_z, T_z = sigma_zz.
/// Potentials phi (P) and u = grad phi + curl(0, i chi, 0) (S) give the solutions
///   P:  phi = f(z):  U = kappa f,  W = f',  T_x = mu (U' + kappa W),  T_z = mu zeta f
///   S:  chi = g(z):  U = -g',  W = -kappa g,  T_x = -mu zeta g, T_z = -2 mu kappa g'
/// with f'' = alpha^2 f, g'' = nu^2 g, zeta = 2 kappa^2 - k_S^2.
///
/// Three failure modes of the textbook basis are removed:
/// 1. Static degeneracy. When k_S << kappa (omega -> 0, or large kappa at any frequency)
///    alpha -> nu -> kappa and the P and S solutions coincide: the textbook matrix loses
///    (kappa/k_S)^2 in conditioning (10 digits at kappa = 1e4 rad/m, 1 Hz). The basis here
///    replaces one P-S pair by (P - S)/k_S^2, formed analytically with divided differences
///    (detail/special_functions.hpp), which tends to the static z exp(-kappa z) solution.
/// 2. Overflow. Where Re(alpha h) or Re(nu h) is large the solutions are the down-going
///    exp(-a z) and up-going exp(-a (h - z)) waves, each normalised where it is largest.
/// 3. Up/down degeneracy. Where |a h| is small those two waves coincide; there the
///    centred solutions cosh(a s), sinh(a s)/a of s = z - h/2 are used instead, which are
///    entire in a^2 and bounded while Re(a h) <= 2.
/// The basis is centred for both waves when Re(alpha h), Re(nu h) <= 2, travelling for
/// both when both are >= 1/2 (then the conditioning of an up/down pair is at worst
/// 1/(1 - e^{-1}) ~ 1.6), and mixed otherwise; in the mixed case alpha and nu differ by at
/// least 3/(2h) in real part, so the static combination is not needed there.

#include <array>

#include "railvib/detail/small_linear_solve.hpp"
#include "railvib/detail/special_functions.hpp"
#include "railvib/ground/soil_layer.hpp"
#include "railvib/ground/vertical_wavenumbers.hpp"
#include "railvib/types.hpp"

namespace railvib::ground {

namespace detail {

/// The mirror z -> h - z flips W and T_x.
inline Vector4c mirror(const Vector4c& v) { return Vector4c(v(0), -v(1), -v(2), v(3)); }

/// One solution of the layer: its state (U, W, T_x, T_z) at the top and at the bottom.
struct Solution {
  Vector4c top, bottom;
};

/// The centred solutions at s = z - h/2 = -h/2 (top) and +h/2 (bottom). C = cosh(a s) is
/// even in s, N = sinh(a s)/a odd; so are the divided differences dC, dN.
struct CentredValues {
  Complex Ca, Na, Cb, Nb, dC, dN;  // at s = +h/2
  CentredValues(Complex a, Complex b, Real h, bool need_differences) {
    const Real s = 0.5 * h;
    hyperbolic(a * s, s, Ca, Na);
    hyperbolic(b * s, s, Cb, Nb);
    if (need_differences) {
      dC = railvib::detail::cosh_divided_difference(a, b, s);
      dN = railvib::detail::sinh_over_divided_difference(a, b, s);
    }
  }
  /// cosh(x) and s sinh(x)/x from one complex exponential (|Re x| <= 1 here, so
  /// exp(-x) = 1/exp(x) is safe); sinh(x)/x by its series where the difference cancels.
  static void hyperbolic(Complex x, Real s, Complex& cosh_x, Complex& sinh_x_over) {
    const Complex e = std::exp(x), inverse = 1.0 / e;
    cosh_x = 0.5 * (e + inverse);
    sinh_x_over = railvib::detail::magnitude_l1(x) < 0.25 ? s * railvib::detail::sinhc(x)
                                                                 : s * (0.5 * (e - inverse) / x);
  }
};

/// Evaluates a centred column at top (odd parts negated) and bottom.
template <class Column>
Solution centred(const CentredValues& v, Column column) {
  return {column(v.Ca, -v.Na, v.Cb, -v.Nb, v.dC, -v.dN), column(v.Ca, v.Na, v.Cb, v.Nb, v.dC, v.dN)};
}

}  // namespace detail

/// @brief Four independent P-SV solutions in the layer (the basis described in the file
/// comment): their states (U, W, T_x, T_z) at the top and bottom faces.
/// @param kappa horizontal wavenumber [rad/m] >= 0, not with omega = 0 at kappa = 0
/// @param omega angular frequency [rad/s]
inline std::array<detail::Solution, 4> layer_solutions(Real h, const WaveNumbers& w) {
  const Real kappa = w.kappa;
  const Complex a = w.alpha, b = w.nu, mu = w.mu, q = w.q, zeta = w.zeta;
  const Real k = kappa;
  const Real reach_p = a.real() * h, reach_s = b.real() * h;

  std::array<detail::Solution, 4> basis;
  const bool both_centred = reach_p <= 2.0 && reach_s <= 2.0;
  const bool both_travelling = !both_centred && reach_p >= 0.5 && reach_s >= 0.5;

  // Textbook travelling waves, normalised at z = 0.
  const Vector4c vP(k, -a, -2.0 * mu * k * a, mu * zeta);
  const Vector4c vS(b, -k, -mu * zeta, 2.0 * mu * k * b);

  // Centred solutions of each wave (see the file comment).
  const auto P_even = [&](Complex Ca, Complex Na, Complex, Complex, Complex, Complex) {
    return Vector4c(k * Ca, a * a * Na, 2.0 * mu * k * a * a * Na, mu * zeta * Ca);
  };
  const auto P_odd = [&](Complex Ca, Complex Na, Complex, Complex, Complex, Complex) {
    return Vector4c(k * Na, Ca, 2.0 * mu * k * Ca, mu * zeta * Na);
  };
  const auto S_even = [&](Complex, Complex, Complex Cb, Complex Nb, Complex, Complex) {
    return Vector4c(b * b * Nb, k * Cb, mu * zeta * Cb, 2.0 * mu * k * b * b * Nb);
  };
  const auto S_odd = [&](Complex, Complex, Complex Cb, Complex Nb, Complex, Complex) {
    return Vector4c(Cb, k * Nb, mu * zeta * Nb, 2.0 * mu * k * Cb);
  };

  if (both_centred) {
    // The static degeneracy P_even -> kappa S_odd, S_even -> kappa P_odd only matters
    // when k_S < kappa; for k_S > kappa the combinations below would instead collapse
    // onto P_even and S_even (at kappa = 0 they are parallel), so the plain pairs are used.
    const bool static_combination = std::abs(w.ks2) < k * k;
    const detail::CentredValues v(a, b, h, static_combination);
    basis[0] = detail::centred(v, P_even);
    basis[1] = detail::centred(v, P_odd);
    if (static_combination) {
      const Complex r = 1.0 - q;
      // (P_even - kappa S_odd) / k_S^2
      basis[2] = detail::centred(v, [&](Complex Ca, Complex, Complex, Complex Nb, Complex dC, Complex dN) {
        const Complex X = a * a * r * dN - q * Nb;
        return Vector4c(k * r * dC, X, mu * k * (2.0 * X + Nb), mu * (2.0 * k * k * r * dC - Ca));
      });
      // (S_even - kappa P_odd) / k_S^2
      basis[3] = detail::centred(v, [&](Complex, Complex Na, Complex Cb, Complex, Complex dC, Complex dN) {
        const Complex Y = -b * b * r * dN - Na;
        return Vector4c(Y, -k * r * dC, mu * (-2.0 * k * k * r * dC - Cb), mu * k * (2.0 * Y + Na));
      });
    } else {
      basis[2] = detail::centred(v, S_even);
      basis[3] = detail::centred(v, S_odd);
    }
  } else if (both_travelling) {
    const Complex Ea = std::exp(-a * h);
    // (P - S) / k_S^2 at z = 0, each entry simplified so that nothing cancels.
    const Vector4c dPS(1.0 / (k + b), q / (k + a), mu * (2.0 * k * q / (k + a) - 1.0),
                       mu * w.ks2 / ((k + b) * (k + b)));
    const Vector4c Q_bottom =
        dPS * Ea + vS * ((1.0 - q) / (a + b) * railvib::detail::exp_divided_difference(a, b, h));
    basis[0] = {vP, vP * Ea};
    basis[1] = {detail::mirror(vP * Ea), detail::mirror(vP)};
    basis[2] = {dPS, Q_bottom};
    basis[3] = {detail::mirror(Q_bottom), detail::mirror(dPS)};
  } else {
    const detail::CentredValues v(a, b, h, false);
    if (reach_p > reach_s) {  // travelling P, centred S
      const Complex Ea = std::exp(-a * h);
      basis[0] = {vP, vP * Ea};
      basis[1] = {detail::mirror(vP * Ea), detail::mirror(vP)};
      basis[2] = detail::centred(v, S_even);
      basis[3] = detail::centred(v, S_odd);
    } else {  // centred P, travelling S
      const Complex Eb = std::exp(-b * h);
      basis[0] = detail::centred(v, P_even);
      basis[1] = detail::centred(v, P_odd);
      basis[2] = {vS, vS * Eb};
      basis[3] = {detail::mirror(vS * Eb), detail::mirror(vS)};
    }
  }

  return basis;
}

/// @brief layer_solutions() from the layer and (kappa [rad/m], omega [rad/s]).
inline std::array<detail::Solution, 4> layer_solutions(const Layer& layer, Real kappa, Real omega) {
  return layer_solutions(layer.thickness, WaveNumbers(layer.material, kappa, omega));
}

/// @brief kappa = omega = 0: the static one-dimensional column, shear mu/h on U and axial
/// (lambda + 2 mu)/h = mu/(q h) on W, dofs as in layer_stiffness(); real moduli (sgn 0 = 0).
template <class Scalar>
Eigen::Matrix<Scalar, 4, 4> static_column_stiffness(const Material& material, Real h) {
  const Real mu = material.shear_modulus();
  const Real shear = mu / h, axial = mu / (material.shear_to_p_modulus_ratio() * h);
  Eigen::Matrix<Scalar, 4, 4> K = Eigen::Matrix<Scalar, 4, 4>::Zero();
  K(0, 0) = K(2, 2) = shear;
  K(0, 2) = K(2, 0) = -shear;
  K(1, 1) = K(3, 3) = axial;
  K(1, 3) = K(3, 1) = -axial;
  return K;
}

/// @brief Dynamic stiffness of a layer for P-SV motion.
///
/// [F_top; F_bottom] = K [u_top; u_bottom] with the degrees of freedom ordered
/// (U_top, W_top, U_bottom, W_bottom), U = u_x / i, F_x = f_x / i; F are the external
/// forces per unit area applied to the layer's faces, positive along +x and +z (down).
/// At kappa = omega = 0 the P-SV motion is the static one-dimensional column.
/// @param kappa horizontal wavenumber [rad/m], >= 0
/// @param omega angular frequency [rad/s]
inline Matrix4c layer_stiffness(const Layer& layer, Real kappa, Real omega) {
  if (kappa == 0.0 && omega == 0.0) return static_column_stiffness<Complex>(layer.material, layer.thickness);
  const auto basis = layer_solutions(layer, kappa, omega);
  // Displacements at the faces, and the external forces that hold them: -T at the top
  // (outward normal -z), +T at the bottom.
  Matrix4c displacement, force;
  for (int j = 0; j < 4; ++j) {
    const auto& s = basis[j];
    displacement.col(j) << s.top(0), s.top(1), s.bottom(0), s.bottom(1);
    force.col(j) << -s.top(2), -s.top(3), s.bottom(2), s.bottom(3);
  }
  // K = force * displacement^{-1}, i.e. displacement^T K^T = force^T.
  return railvib::detail::solve<4, 4>(displacement.transpose(), force.transpose()).transpose();
}

}  // namespace railvib::ground
