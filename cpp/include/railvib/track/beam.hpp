#pragma once
/// @file beam.hpp
/// @brief An Euler-Bernoulli beam per unit length of track in the (beta, omega) domain.

#include <cmath>
#include <stdexcept>
#include <string>

#include "railvib/conventions.hpp"
#include "railvib/types.hpp"

namespace railvib::track {

/// @brief Euler beam: EI w'''' + m w.. = q  ->  (EI (1 + i eta sgn omega) beta^4 - omega^2 m) w~ = q~.
///
/// Used for the rail (both rails together) and for a slab. The loss factor is hysteretic
/// (conventions.hpp): real bending stiffness at omega = 0.
struct EulerBeam {
  Real bending_stiffness;  ///< EI [N m^2], > 0
  Real mass;               ///< m [kg/m], >= 0
  Real loss_factor;        ///< eta [-], >= 0

  /// @brief Dynamic stiffness per unit length [N/m^2] at wavenumber beta [rad/m], omega [rad/s].
  Complex dynamic_stiffness(Real beta, Real omega) const {
    const Real b2 = beta * beta;
    return hysteretic_modulus(bending_stiffness, loss_factor, omega) * (b2 * b2) - omega * omega * mass;
  }

  /// @throws std::invalid_argument naming the offending parameter of `owner`
  void validate(const std::string& owner) const {
    if (!(std::isfinite(bending_stiffness) && bending_stiffness > 0.0))
      throw std::invalid_argument(owner + " bending_stiffness [N m^2] must be finite and > 0");
    if (!(std::isfinite(mass) && mass >= 0.0)) throw std::invalid_argument(owner + " mass [kg/m] must be finite and >= 0");
    if (!(std::isfinite(loss_factor) && loss_factor >= 0.0))
      throw std::invalid_argument(owner + " loss_factor must be finite and >= 0");
  }
};

}  // namespace railvib::track
