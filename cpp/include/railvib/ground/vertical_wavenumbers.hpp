#pragma once
/// @file vertical_wavenumbers.hpp
/// @brief The wavenumbers of P and SV waves in one material at (kappa, omega).

#include <cmath>

#include "railvib/conventions.hpp"
#include "railvib/ground/soil_layer.hpp"
#include "railvib/types.hpp"

namespace railvib::ground {

/// @brief Principal complex square root without libm's csqrt/hypot (the hot loop's largest
/// cost). With r = |z|, t = sqrt((r + |x|)/2) the root is (t, y/2t) for x >= 0 and
/// (|y|/2t, +-t) for x < 0: no cancellation in either case. |z|^2 is formed directly: the
/// engine's arguments (kappa^2, k^2 in rad^2/m^2) are far from overflow.
inline Complex principal_sqrt(Complex z) {
  const Real x = z.real(), y = z.imag();
  const Real r = std::sqrt(x * x + y * y);
  if (r == 0.0) return Complex(0.0, 0.0);
  const Real t = std::sqrt(0.5 * (r + std::abs(x)));
  if (x >= 0.0) return Complex(t, y / (2.0 * t));
  return Complex(std::abs(y) / (2.0 * t), std::copysign(t, y));
}

/// @brief sqrt(kappa^2 - k^2) on the decaying branch (Re >= 0), written as
/// sqrt((kappa - k)(kappa + k)) so that it keeps its relative accuracy near kappa = k.
/// On the imaginary axis (an undamped propagating wave) the sign of the imaginary part is
/// sgn(omega): the limit of a vanishing positive damping, i.e. an outgoing wave.
inline Complex decaying_root(Real kappa, Complex k, Real omega) {
  Complex root = principal_sqrt((kappa - k) * (kappa + k));
  if (root.real() < 0.0) root = -root;
  if (root.real() == 0.0) root = Complex(0.0, std::abs(root.imag()) * (omega < 0.0 ? -1.0 : 1.0));
  return root;
}

/// @brief What a material's wave equations need at one angular frequency (independent of
/// kappa): computed once per frequency and reused over a table of wavenumbers.
struct MaterialAtFrequency {
  Real omega = 0.0;  ///< angular frequency [rad/s]
  Complex mu;        ///< complex shear modulus mu (1 + i eta sgn omega) [Pa]
  Real q = 0.0;      ///< mu / (lambda + 2 mu) = (k_P / k_S)^2 [-] (one loss factor: real)
  Complex ks2;       ///< k_S^2 = rho omega^2 / mu [rad^2/m^2]
  Complex ks, kp;    ///< shear and compressional wavenumbers [rad/m]

  MaterialAtFrequency(const Material& material, Real omega_) : omega(omega_) {
    mu = material.complex_shear_modulus(omega);
    q = material.shear_to_p_modulus_ratio();
    ks2 = material.density * omega * omega / mu;
    ks = principal_sqrt(ks2);
    kp = std::sqrt(q) * ks;
  }
};

/// @brief Everything the P-SV stiffness matrices need of one material at (kappa, omega).
struct WaveNumbers {
  Real kappa = 0.0;  ///< horizontal wavenumber [rad/m]
  Complex mu;        ///< complex shear modulus [Pa]
  Complex q;         ///< mu / (lambda + 2 mu) = (k_P / k_S)^2 [-]
  Complex ks2;       ///< k_S^2 = rho omega^2 / mu [rad^2/m^2]
  Complex alpha;     ///< P vertical wavenumber sqrt(kappa^2 - k_P^2) [rad/m]
  Complex nu;        ///< S vertical wavenumber sqrt(kappa^2 - k_S^2) [rad/m]
  Complex zeta;      ///< 2 kappa^2 - k_S^2 [rad^2/m^2]

  WaveNumbers(const MaterialAtFrequency& m, Real kappa_)
      : kappa(kappa_), mu(m.mu), q(m.q), ks2(m.ks2),
        alpha(decaying_root(kappa_, m.kp, m.omega)), nu(decaying_root(kappa_, m.ks, m.omega)),
        zeta(2.0 * kappa_ * kappa_ - m.ks2) {}
  WaveNumbers(const Material& material, Real kappa_, Real omega)
      : WaveNumbers(MaterialAtFrequency(material, omega), kappa_) {}
};

}  // namespace railvib::ground
