#pragma once
/// @file layered_ground.hpp
/// @brief A horizontally layered ground over a half-space or a rigid base, and its surface
/// Green's function G(kappa, omega) by the exact stiffness-matrix method.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/LU>

#include "railvib/ground/halfspace_stiffness_matrix.hpp"
#include "railvib/ground/layer_stiffness_matrix.hpp"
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

  /// @brief 2x2 surface dynamic stiffness, dofs (U, W) with U = u_x / i (see
  /// layer_stiffness()), by condensing the layers from the bottom up:
  /// K_top <- K11 - K12 (K22 + K_below)^{-1} K21.
  /// @param kappa horizontal wavenumber [rad/m] >= 0; @param omega [rad/s]
  Matrix2c surface_stiffness(Real kappa, Real omega) const {
    bool rigid_below = !halfspace_;
    Matrix2c below = Matrix2c::Zero();
    if (halfspace_) below = is_singular(kappa, omega) ? Matrix2c::Zero() : halfspace_stiffness(*halfspace_, kappa, omega);
    for (auto layer = layers_.rbegin(); layer != layers_.rend(); ++layer) {
      const Matrix4c K = layer_stiffness(*layer, kappa, omega);
      if (rigid_below) {
        below = K.topLeftCorner<2, 2>();
        rigid_below = false;
      } else {
        const Matrix2c bottom = K.bottomRightCorner<2, 2>() + below;
        below = K.topLeftCorner<2, 2>() - K.topRightCorner<2, 2>() * bottom.partialPivLu().solve(K.bottomLeftCorner<2, 2>());
      }
    }
    return below;
  }

  /// @brief G(kappa, omega): vertical surface displacement per unit vertical surface point
  /// load in the 2D wavenumber domain [m^3/N]; kappa = sqrt(beta^2 + gamma^2).
  /// Returns +inf at the singular point (see is_singular()).
  Complex surface_compliance(Real kappa, Real omega) const {
    if (is_singular(kappa, omega)) return Complex(std::numeric_limits<Real>::infinity(), 0.0);
    const Matrix2c K = surface_stiffness(kappa, omega);
    // (K^{-1})_{WW} = K_UU / det K
    return K(0, 0) / (K(0, 0) * K(1, 1) - K(0, 1) * K(1, 0));
  }

 private:
  std::vector<Layer> layers_;
  std::optional<Material> halfspace_;
};

}  // namespace railvib::ground
