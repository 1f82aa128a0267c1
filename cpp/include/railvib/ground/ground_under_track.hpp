#pragma once
/// @file ground_under_track.hpp
/// @brief What a track stands on, seen per unit length of track in the (beta, omega) domain.
#include <cstddef>
#include "railvib/types.hpp"
namespace railvib::ground {
/// What a track stands on: per unit length of track, at pairs (beta_i, omega_i).
class GroundUnderTrack {
 public:
  virtual ~GroundUnderTrack() = default;
  /// k_G(beta, omega) [N/m^2] for n pairs (beta[i], omega[i] [rad/s]); out[i].
  virtual void stiffness(const Real* beta, const Real* omega, std::size_t n, Complex* out) const = 0;
  /// H(beta, y, omega) for n pairs at one offset y [m]; out[i] (units as documented).
  virtual void displacement(const Real* beta, const Real* omega, std::size_t n, Real y, Complex* out) const = 0;
};
}  // namespace railvib::ground
