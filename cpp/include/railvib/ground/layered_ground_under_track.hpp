#pragma once
/// @file layered_ground_under_track.hpp
/// @brief A layered ground under a track of contact half-width b: k_G(beta, omega) and
/// H(beta, y, omega) at arbitrary pairs, one kappa-table per distinct |omega|.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "railvib/ground/ground_under_track.hpp"
#include "railvib/ground/layered_ground.hpp"
#include "railvib/ground/strip_load_integrals.hpp"
#include "railvib/interrupt.hpp"
#include "railvib/types.hpp"

namespace railvib::ground {

/// @brief A LayeredGround seen by a track bearing on it over |y| <= half_width with a
/// uniform traction (docs/model.md, 'Across the track width'; strip_load_integrals.hpp for the
/// method and the error control).
///
/// The pairs of a call are grouped by |omega|; each group shares one StripLoadIntegrals (one
/// kappa-table of G, its main cost: ~2000-3000 evaluations of G, a few ms, for the Table 2
/// ground), and H(beta, y, -omega) = conj H(beta, y, omega) lets both signs share it. Nothing
/// is cached between calls, so the const methods are thread-safe; batch the pairs of one
/// frequency into one call. At the singular point (beta = 0, omega = 0 over a half-space)
/// k_G = 0 and H = +inf, exactly and without sampling.
class LayeredGroundUnderTrack final : public GroundUnderTrack {
 public:
  /// @param ground the layered ground (copied)
  /// @param half_width b [m] > 0 (the paper's contact width is 2b)
  /// @param tolerance relative accuracy of every H, in (0, 0.1]
  /// @throws std::invalid_argument naming the offending parameter
  LayeredGroundUnderTrack(LayeredGround ground, Real half_width, Real tolerance)
      : ground_(std::move(ground)), half_width_(half_width), tolerance_(tolerance) {
    if (!std::isfinite(half_width) || half_width <= 0.0)
      throw std::invalid_argument("half_width [m] must be finite and > 0, got " + std::to_string(half_width));
    if (!(std::isfinite(tolerance) && tolerance > 0.0 && tolerance <= 0.1))
      throw std::invalid_argument("tolerance must be in (0, 0.1], got " + std::to_string(tolerance));
  }

  const LayeredGround& ground() const { return ground_; }
  /// The integrals at one |omega| [rad/s] (one kappa-table), for callers that evaluate the
  /// same frequency in several batches (H(beta, y, -omega) is the conjugate).
  StripLoadIntegrals integrals(Real omega) const { return StripLoadIntegrals(ground_, std::abs(omega), half_width_, tolerance_); }
  /// The same integrals on a kappa-table built before at |omega| (StripLoadIntegrals' second
  /// constructor): nothing of G is computed.
  StripLoadIntegrals integrals(Real omega, ComplianceTable table) const {
    return StripLoadIntegrals(ground_, std::abs(omega), half_width_, tolerance_, std::move(table));
  }
  Real half_width() const { return half_width_; }
  Real tolerance() const { return tolerance_; }

  /// k_G(beta, omega) = 1 / H(beta, 0, omega) [N/m^2] for n pairs (beta [rad/m], omega [rad/s]).
  void stiffness(const Real* beta, const Real* omega, std::size_t n, Complex* out) const override {
    displacement(beta, omega, n, 0.0, out, nullptr);
    for (std::size_t i = 0; i < n; ++i) out[i] = std::isinf(out[i].real()) ? Complex(0.0) : 1.0 / out[i];
  }

  /// H(beta, y, omega) [m^2/N]: surface displacement at offset y [m] per unit line force along
  /// the track spread uniformly over the width, for n pairs.
  void displacement(const Real* beta, const Real* omega, std::size_t n, Real y, Complex* out) const override {
    displacement(beta, omega, n, y, out, nullptr);
  }

  /// As displacement(), with error[i] a bound on |H - H_exact| [m^2/N] if error is not null.
  void displacement(const Real* beta, const Real* omega, std::size_t n, Real y, Complex* out, Real* error) const {
    if (!std::isfinite(y)) throw std::invalid_argument("y [m] must be finite, got " + std::to_string(y));
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t(0));
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(omega[i])) throw std::invalid_argument("omega [rad/s] must be finite, got " + std::to_string(omega[i]));
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return std::abs(omega[a]) < std::abs(omega[b]); });
    for (std::size_t start = 0; start < n;) {
      const Real w = std::abs(omega[order[start]]);
      std::size_t stop = start;
      while (stop < n && std::abs(omega[order[stop]]) == w) ++stop;
      check_interrupt();  // a group costs one kappa-table (a few ms) and its strip integrals
      const StripLoadIntegrals integrals(ground_, w, half_width_, tolerance_);
      // the group's wavenumbers in one batch (a large one shares the integral's tail)
      std::vector<Real> b(stop - start);
      std::vector<Complex> h(stop - start);
      std::vector<StripLoadReport> reports(stop - start);
      for (std::size_t k = start; k < stop; ++k) b[k - start] = beta[order[k]];
      integrals.evaluate_many(b.data(), b.size(), &y, 1, h.data(), reports.data());
      for (std::size_t k = start; k < stop; ++k) {
        const std::size_t i = order[k];
        out[i] = omega[i] < 0.0 ? std::conj(h[k - start]) : h[k - start];
        if (error) error[i] = reports[k - start].error;
      }
      start = stop;
    }
  }

 private:
  LayeredGround ground_;
  Real half_width_, tolerance_;
};

}  // namespace railvib::ground
