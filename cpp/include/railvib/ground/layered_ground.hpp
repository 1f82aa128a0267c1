#pragma once
/// @file layered_ground.hpp
/// @brief A horizontally layered ground over a half-space or a rigid base, and its surface
/// Green's function G(kappa, omega) by the exact stiffness-matrix method.

#include <limits>
#include <optional>
#include <string>
#include <vector>


#include "railvib/ground/halfspace_stiffness_matrix.hpp"
#include "railvib/ground/layered_ground_stiffness.hpp"
#include "railvib/ground/soil_layer.hpp"
#include "railvib/types.hpp"

namespace railvib::ground {

/// @brief Layers from the surface down, over a half-space (or a rigid base if none).
class LayeredGround {
 public:
  /// @throws std::invalid_argument naming the offending parameter
  LayeredGround(std::vector<Layer> layers, std::optional<Material> halfspace)
      : layers_(std::move(layers)), halfspace_(std::move(halfspace)) {
    if (layers_.empty() && !halfspace_)
      throw std::invalid_argument("layers must not be empty when there is no half-space (rigid base)");
    for (std::size_t j = 0; j < layers_.size(); ++j) validate(layers_[j], "layer " + std::to_string(j + 1));
    if (halfspace_) validate(*halfspace_, "halfspace");
  }

  const std::vector<Layer>& layers() const { return layers_; }
  const std::optional<Material>& halfspace() const { return halfspace_; }

  /// @brief True where G is infinite: kappa = omega = 0 over a half-space (a uniform
  /// static load on a half-space has no finite settlement).
  bool is_singular(Real kappa, Real omega) const { return halfspace_ && kappa == 0.0 && omega == 0.0; }

  /// @brief 2x2 surface dynamic stiffness [N/m^3], dofs (U, W) with U = u_x / i (see
  /// layer_stiffness()), by condensing the layers from the bottom up
  /// (stiffness_through_layer()).
  /// @param kappa horizontal wavenumber [rad/m] >= 0; @param omega [rad/s]
  Matrix2c surface_stiffness(Real kappa, Real omega) const { return at_frequency(omega).surface_stiffness(kappa); }

  /// @brief G(kappa, omega): vertical surface displacement per unit vertical surface point
  /// load in the 2D wavenumber domain [m^3/N]; kappa = sqrt(beta^2 + gamma^2).
  /// Returns +inf at the singular point (see is_singular()).
  Complex surface_compliance(Real kappa, Real omega) const { return at_frequency(omega).surface_compliance(kappa); }

  /// @brief The ground at one angular frequency: the kappa-independent part of every
  /// material computed once, for evaluating G on a table of wavenumbers.
  class AtFrequency {
   public:
    AtFrequency(const LayeredGround& ground, Real omega) : ground_(&ground), omega_(omega) {
      layers_.reserve(ground.layers_.size());
      for (const auto& layer : ground.layers_) layers_.emplace_back(layer.material, omega);
      if (ground.halfspace_) halfspace_.emplace(*ground.halfspace_, omega);
    }
    Real omega() const { return omega_; }

    /// 2x2 surface stiffness at kappa [rad/m] (see LayeredGround::surface_stiffness).
    Matrix2c surface_stiffness(Real kappa) const {
      if (kappa == 0.0 && omega_ == 0.0) return ground_->static_uniform_stiffness();
      Matrix2c below;
      const Matrix2c* support = nullptr;  // null: rigid base
      if (halfspace_) {
        below = halfspace_stiffness(WaveNumbers(*halfspace_, kappa));
        support = &below;
      }
      for (std::size_t j = layers_.size(); j-- > 0;) {
        below = stiffness_through_layer(ground_->layers_[j].thickness, WaveNumbers(layers_[j], kappa), support);
        support = &below;
      }
      return below;
    }

    /// G at kappa [rad/m] [m^3/N]; +inf at the singular point and on an exact pole.
    Complex surface_compliance(Real kappa) const {
      if (ground_->is_singular(kappa, omega_)) return Complex(std::numeric_limits<Real>::infinity(), 0.0);
      const Matrix2c K = surface_stiffness(kappa);
      // (K^{-1})_{WW} = K_UU / det K. det K = 0 exactly only on a pole of an undamped
      // ground (a surface mode at exactly this kappa): G is infinite there, returned as +inf
      // like the singular point, never as inf/NaN from the division.
      const Complex det = K(0, 0) * K(1, 1) - K(0, 1) * K(1, 0);
      if (det == 0.0) return Complex(std::numeric_limits<Real>::infinity(), 0.0);
      return K(0, 0) / det;
    }

   private:
    const LayeredGround* ground_;
    Real omega_;
    std::vector<MaterialAtFrequency> layers_;
    std::optional<MaterialAtFrequency> halfspace_;
  };

  AtFrequency at_frequency(Real omega) const { return AtFrequency(*this, omega); }

 private:
  /// kappa = omega = 0: the static one-dimensional column (series springs); a half-space
  /// adds an infinitely soft spring, i.e. zero stiffness.
  Matrix2c static_uniform_stiffness() const {
    if (halfspace_) return Matrix2c::Zero();
    Real shear_flexibility = 0.0, axial_flexibility = 0.0;
    for (const auto& layer : layers_) {
      const Real mu = layer.material.shear_modulus();
      shear_flexibility += layer.thickness / mu;
      axial_flexibility += layer.thickness * layer.material.shear_to_p_modulus_ratio() / mu;
    }
    Matrix2c K = Matrix2c::Zero();
    K(0, 0) = 1.0 / shear_flexibility;
    K(1, 1) = 1.0 / axial_flexibility;
    return K;
  }

  std::vector<Layer> layers_;
  std::optional<Material> halfspace_;
};

}  // namespace railvib::ground
