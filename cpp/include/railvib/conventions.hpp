#pragma once
/// @file conventions.hpp
/// @brief The conventions of the whole engine, stated once (mirrored in railvib/conventions.py).
///
/// - SI units: m, s, kg, N, Pa. C++ kernels take angular frequency omega [rad/s]; the
///   Python API takes frequency [Hz].
/// - Time dependence exp(+i omega t).
/// - Spatial transform  f~(beta) = int f(x) exp(-i beta x) dx,
///   f(x) = (1/2 pi) int f~(beta) exp(+i beta x) d beta; the same for y <-> gamma. A unit
///   point load transforms to 1, so a surface compliance G(kappa, omega) is in m^3/N.
/// - z points down; loads and displacements are positive downward.
/// - Hysteretic damping: a modulus E becomes E (1 + i eta sgn omega); real at omega = 0.
///   In moving-load integrals omega = Omega - beta c takes both signs, so the sign matters.
/// - Vertical wavenumbers alpha = sqrt(kappa^2 - omega^2/c^2) on the decaying branch
///   (Re alpha >= 0); on the imaginary axis (no damping) the branch is the limit of a
///   vanishing positive damping, Im alpha = +sqrt(...) sgn omega (outgoing waves).

#include "railvib/types.hpp"

namespace railvib {

/// @brief sgn(omega): -1, 0 or +1.
inline Real sign_of(Real omega) { return omega > 0.0 ? 1.0 : (omega < 0.0 ? -1.0 : 0.0); }

/// @brief Hysteretic complex modulus E (1 + i eta sgn omega).
/// @param modulus real modulus [Pa]; @param loss_factor eta [-]; @param omega [rad/s]
inline Complex hysteretic_modulus(Real modulus, Real loss_factor, Real omega) {
  return Complex(modulus, modulus * loss_factor * sign_of(omega));
}

}  // namespace railvib
