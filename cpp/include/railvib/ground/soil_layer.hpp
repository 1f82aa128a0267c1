#pragma once
/// @file soil_layer.hpp
/// @brief An isotropic visco-elastic soil: its moduli, wave speeds and validation.

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "railvib/conventions.hpp"
#include "railvib/types.hpp"

namespace railvib::ground {

/// @brief Isotropic, hysteretically damped elastic material.
///
/// The loss factor multiplies the Young's modulus, E (1 + i eta sgn omega), at fixed
/// Poisson's ratio, so both Lame constants carry the same factor (paper section 2.2, Ref. [6]).
struct Material {
  Real young_modulus = 0.0;  ///< E [Pa], > 0
  Real poisson_ratio = 0.0;  ///< nu [-], in (-1, 0.5)
  Real density = 0.0;        ///< rho [kg/m^3], > 0
  Real loss_factor = 0.0;    ///< eta [-], >= 0

  /// @brief Real shear modulus mu = E / (2 (1 + nu)) [Pa].
  Real shear_modulus() const { return young_modulus / (2.0 * (1.0 + poisson_ratio)); }
  /// @brief mu / (lambda + 2 mu) = (1 - 2 nu) / (2 (1 - nu)) = (c_S / c_P)^2, written so
  /// that it stays exact as nu -> 0.5 (no subtraction of large Lame constants).
  Real shear_to_p_modulus_ratio() const {
    return (1.0 - 2.0 * poisson_ratio) / (2.0 * (1.0 - poisson_ratio));
  }
  /// @brief Undamped shear-wave speed c_S = sqrt(mu / rho) [m/s].
  Real shear_wave_speed() const { return std::sqrt(shear_modulus() / density); }
  /// @brief Undamped compressional-wave speed c_P [m/s].
  Real p_wave_speed() const { return shear_wave_speed() / std::sqrt(shear_to_p_modulus_ratio()); }
  /// @brief Complex shear modulus mu (1 + i eta sgn omega) [Pa] at omega [rad/s].
  Complex complex_shear_modulus(Real omega) const {
    return hysteretic_modulus(shear_modulus(), loss_factor, omega);
  }
};

/// @brief A layer of given thickness [m] of a material.
struct Layer {
  Material material;
  Real thickness = 0.0;  ///< h [m], > 0
};

namespace detail {
[[noreturn]] inline void reject(const std::string& name, Real value, const std::string& range) {
  std::ostringstream message;
  message.precision(17);
  message << name << " must be " << range << ", got " << value;
  throw std::invalid_argument(message.str());
}
}  // namespace detail

/// @brief Throws std::invalid_argument naming the parameter and its accepted range.
/// @param what prefix naming the material in the message, e.g. "layer 2"
inline void validate(const Material& material, const std::string& what) {
  const auto finite = [](Real v) { return std::isfinite(v); };
  if (!finite(material.young_modulus) || material.young_modulus <= 0.0)
    detail::reject(what + " young_modulus", material.young_modulus, "finite and > 0 Pa");
  if (!finite(material.poisson_ratio) || material.poisson_ratio <= -1.0 || material.poisson_ratio >= 0.5)
    detail::reject(what + " poisson_ratio", material.poisson_ratio, "in the open interval (-1, 0.5)");
  if (!finite(material.density) || material.density <= 0.0)
    detail::reject(what + " density", material.density, "finite and > 0 kg/m^3");
  if (!finite(material.loss_factor) || material.loss_factor < 0.0)
    detail::reject(what + " loss_factor", material.loss_factor, "finite and >= 0");
}

inline void validate(const Layer& layer, const std::string& what) {
  validate(layer.material, what);
  if (!std::isfinite(layer.thickness) || layer.thickness <= 0.0)
    detail::reject(what + " thickness", layer.thickness, "finite and > 0 m");
}

}  // namespace railvib::ground
