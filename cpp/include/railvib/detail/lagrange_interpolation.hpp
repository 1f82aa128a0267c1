#pragma once
/// @file lagrange_interpolation.hpp
/// @brief Local Lagrange interpolation on an increasing grid: which nodes, and their weights.
/// Used by the k_G table (4 x 4 nodes in ln slowness and ln omega) and by the rail
/// receptance table of the wheel-rail coupling (4 nodes in ln f).

#include <algorithm>
#include <cstddef>

#include "railvib/types.hpp"

namespace railvib::detail {

/// First of `count` consecutive nodes of grid[0..n-1] (increasing, n >= count) around x:
/// count/2 of them at or below x where the grid allows, clamped at its ends.
inline std::size_t stencil_start(const Real* grid, std::size_t n, Real x, std::size_t count) {
  const auto above = static_cast<std::size_t>(std::upper_bound(grid, grid + n, x) - grid);
  return std::min(above >= count / 2 ? above - count / 2 : 0, n - count);
}

/// Weights w[a] of the Lagrange polynomial through the nodes xs[0..count-1] (distinct, any
/// spacing) at x: the interpolant is sum_a w[a] f(xs[a]).
inline void lagrange_weights(Real x, const Real* xs, std::size_t count, Real* weights) {
  for (std::size_t a = 0; a < count; ++a) {
    Real w = 1.0;
    for (std::size_t b = 0; b < count; ++b)
      if (b != a) w *= (x - xs[b]) / (xs[a] - xs[b]);
    weights[a] = w;
  }
}

}  // namespace railvib::detail
