#pragma once
/// @file tabulated_ground_under_track.hpp
/// @brief k_G(beta, omega) of a layered ground under a track, tabulated for moving loads.
///
/// Why. A moving-load line samples the ground at omega = Omega - beta c: every wavenumber has
/// its own frequency, so LayeredGroundUnderTrack, whose cost is one kappa-table of G per
/// distinct |omega| (a few ms), pays that for each of the thousands of samples of every line
/// (~10 s a line). But k_G does not depend on the speed or on Omega: one table over
/// (beta, omega) serves every line, every load frequency and every speed.
///
/// The grid. k_G (even in beta; k_G(beta, -omega) = conj k_G(beta, omega)) is stored on
/// beta_m = beta_min r_b^m (m = 0..M) and omega_j = omega_min r_w^j (j = 0..J), geometric
/// ratios r_b, r_w, and interpolated by 4x4-point Lagrange polynomials in (ln beta,
/// ln omega). Geometric spacing is what the ground needs: with hysteretic damping eta the
/// features of k_G (the guided modes of the layers smeared across the track width, the
/// cut-ons) have a width proportional to where they are, about eta beta (c / c_g) in beta at
/// fixed omega and about eta omega (c_g / c) in omega at fixed beta, c and c_g the phase and
/// group speeds of the mode. A dispersive mode (c_g < c) is therefore narrower in omega:
/// for the Table 2 ground measured about 5 % wide at 37 Hz, beta = 1.65 rad/m (half of
/// eta). Hence r_w is finer than r_b (python/railvib/strip_load.py chooses them). A row (all
/// beta at one omega_j) costs one kappa-table and M+1 strip integrals; rows are built when
/// first needed, on every core, and kept.
///
/// What is not interpolated goes to the exact ground: |beta| < beta_min or > beta_max,
/// |omega| < omega_min or > omega_max (there the pair lies near the ray of a feature closer
/// to the origin than the grid resolves, or beyond the table), and every batch whose pairs
/// all share one omega (a stationary load, a fixed-point spectrum: the exact ground is then
/// cheap). Off the centreline (y != 0) H is always exact.
///
/// Accuracy. The interpolation error is not bounded a priori; interpolation_error() measures
/// it against the exact ground at probe points midway between nodes, and the tests assert it.

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "railvib/ground/ground_under_track.hpp"
#include "railvib/ground/layered_ground_under_track.hpp"
#include "railvib/types.hpp"

namespace railvib::ground {

class TabulatedGroundUnderTrack final : public GroundUnderTrack {
 public:
  /// @param exact the ground evaluated exactly (shared, thread-safe)
  /// @param wavenumber_ratio r_b > 1 and @param omega_ratio r_w > 1 of the geometric grids
  /// @param wavenumber_min, wavenumber_max beta range of the table [rad/m], 0 < min < max
  /// @param omega_min, omega_max omega range of the table [rad/s], 0 < min < max
  /// @throws std::invalid_argument naming the offending parameter
  TabulatedGroundUnderTrack(std::shared_ptr<const LayeredGroundUnderTrack> exact, Real wavenumber_ratio,
                            Real omega_ratio, Real wavenumber_min, Real wavenumber_max, Real omega_min, Real omega_max)
      : exact_(std::move(exact)), beta_min_(wavenumber_min), beta_max_(wavenumber_max), omega_min_(omega_min),
        omega_max_(omega_max) {
    if (!exact_) throw std::invalid_argument("exact ground must not be null");
    for (Real r : {wavenumber_ratio, omega_ratio})
      if (!(std::isfinite(r) && r > 1.0001 && r < 2.0))
        throw std::invalid_argument("wavenumber_ratio and omega_ratio must be in (1.0001, 2), got " + std::to_string(r));
    if (!(wavenumber_min > 0.0 && std::isfinite(wavenumber_max) && wavenumber_max > wavenumber_min * std::pow(wavenumber_ratio, 3)))
      throw std::invalid_argument("wavenumber range must satisfy 0 < min and max > min wavenumber_ratio^3");
    if (!(omega_min > 0.0 && std::isfinite(omega_max) && omega_max > omega_min * std::pow(omega_ratio, 3)))
      throw std::invalid_argument("omega range must satisfy 0 < min and max > min omega_ratio^3");
    log_beta_ratio_ = std::log(wavenumber_ratio);
    log_omega_ratio_ = std::log(omega_ratio);
    const int M = static_cast<int>(std::ceil(std::log(beta_max_ / beta_min_) / log_beta_ratio_));
    const int J = static_cast<int>(std::ceil(std::log(omega_max_ / omega_min_) / log_omega_ratio_));
    betas_.resize(M + 1);
    for (int m = 0; m <= M; ++m) betas_[m] = beta_min_ * std::exp(m * log_beta_ratio_);
    omegas_.resize(J + 1);
    for (int j = 0; j <= J; ++j) omegas_[j] = omega_min_ * std::exp(j * log_omega_ratio_);
    beta_max_ = betas_.back();
    omega_max_ = omegas_.back();
    rows_.resize(J + 1);
  }

  const LayeredGroundUnderTrack& exact() const { return *exact_; }
  std::size_t wavenumber_nodes() const { return betas_.size(); }
  std::size_t frequency_nodes() const { return omegas_.size(); }
  /// Rows built so far (each one kappa-table and wavenumber_nodes() strip integrals).
  std::size_t rows_built() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<std::size_t>(std::count_if(rows_.begin(), rows_.end(), [](const auto& r) { return !r.empty(); }));
  }

  /// k_G(beta, omega) [N/m^2] for n pairs.
  void stiffness(const Real* beta, const Real* omega, std::size_t n, Complex* out) const override {
    if (n == 0) return;
    if (std::all_of(omega, omega + n, [&](Real w) { return w == omega[0]; })) {
      exact_->stiffness(beta, omega, n, out);  // one frequency: the exact ground is cheap
      return;
    }
    std::vector<std::size_t> exact_pairs;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(beta[i]) || !std::isfinite(omega[i]))
        throw std::invalid_argument("beta and omega must be finite");
      if (!tabulated(beta[i], omega[i])) exact_pairs.push_back(i);
    }
    ensure_rows(omega, n);
    for (std::size_t i = 0; i < n; ++i)
      if (tabulated(beta[i], omega[i])) out[i] = interpolate(std::abs(beta[i]), omega[i]);
    if (!exact_pairs.empty()) {
      std::vector<Real> b(exact_pairs.size()), w(exact_pairs.size());
      std::vector<Complex> k(exact_pairs.size());
      for (std::size_t e = 0; e < exact_pairs.size(); ++e) {
        b[e] = beta[exact_pairs[e]];
        w[e] = omega[exact_pairs[e]];
      }
      exact_->stiffness(b.data(), w.data(), b.size(), k.data());
      for (std::size_t e = 0; e < exact_pairs.size(); ++e) out[exact_pairs[e]] = k[e];
    }
  }

  /// H(beta, y, omega) [m^2/N]: 1/k_G on the centreline (the definition of k_G), exact off it.
  void displacement(const Real* beta, const Real* omega, std::size_t n, Real y, Complex* out) const override {
    if (y != 0.0) {
      exact_->displacement(beta, omega, n, y, out);
      return;
    }
    stiffness(beta, omega, n, out);
    for (std::size_t i = 0; i < n; ++i)
      out[i] = out[i] == 0.0 ? Complex(std::numeric_limits<Real>::infinity(), 0.0) : 1.0 / out[i];
  }

  /// @brief The largest relative interpolation error |k - k_exact| / |k_exact| at `probes`
  /// points midway between nodes in both directions, spread over the rows with omega_j in
  /// [omega_low, omega_high] [rad/s] (builds those rows). Costs about one kappa-table per probe.
  Real interpolation_error(Real omega_low, Real omega_high, std::size_t probes) const {
    std::vector<Real> b, w;
    const Real j_low = std::log(std::max(omega_low, omega_min_) / omega_min_) / log_omega_ratio_;
    const Real j_high = std::log(std::min(omega_high, omega_max_) / omega_min_) / log_omega_ratio_;
    for (std::size_t p = 0; p < probes; ++p) {
      // deterministic, spread over the range: golden-ratio sequence in both indices
      const Real fj = std::fmod(0.5 + 0.6180339887498949 * p, 1.0), fm = std::fmod(0.5 + 0.7548776662466927 * p, 1.0);
      const int j = std::clamp(static_cast<int>(j_low + fj * (j_high - j_low)), 1, static_cast<int>(omegas_.size()) - 3);
      const int m = std::clamp(static_cast<int>(1 + fm * (betas_.size() - 4)), 1, static_cast<int>(betas_.size()) - 3);
      b.push_back(beta_min_ * std::exp((m + 0.5) * log_beta_ratio_));
      w.push_back(omega_min_ * std::exp((j + 0.5) * log_omega_ratio_));
    }
    std::vector<Complex> exact(b.size());
    exact_->stiffness(b.data(), w.data(), b.size(), exact.data());
    ensure_rows(w.data(), w.size());
    Real worst = 0.0;
    for (std::size_t p = 0; p < b.size(); ++p)
      worst = std::max(worst, std::abs(interpolate(b[p], w[p]) - exact[p]) / std::abs(exact[p]));
    return worst;
  }

 private:
  bool tabulated(Real beta, Real omega) const {
    const Real b = std::abs(beta), w = std::abs(omega);
    return b >= beta_min_ && b <= beta_max_ && w >= omega_min_ && w <= omega_max_;
  }


  /// Builds every row the tabulated pairs of a batch will read.
  void ensure_rows(const Real* omega, std::size_t n) const {
    std::vector<int> wanted;
    for (std::size_t i = 0; i < n; ++i) {
      const Real w = std::abs(omega[i]);
      if (w < omega_min_ || w > omega_max_) continue;
      const int base = stencil_base(std::log(w / omega_min_) / log_omega_ratio_, static_cast<int>(omegas_.size()));
      for (int j = base; j < base + 4; ++j) wanted.push_back(j);
    }
    std::sort(wanted.begin(), wanted.end());
    wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<int> missing;
    for (int j : wanted)
      if (rows_[j].empty()) missing.push_back(j);
    if (missing.empty()) return;
    // Rows are independent (the exact ground is const and thread-safe): one thread per core,
    // each taking every k-th missing row.
    const std::size_t workers =
        std::min<std::size_t>(missing.size(), std::max(1u, std::thread::hardware_concurrency()));
    std::vector<std::vector<Complex>> built(missing.size());
    const auto work = [&](std::size_t first) {
      std::vector<Real> w(betas_.size());
      for (std::size_t k = first; k < missing.size(); k += workers) {
        std::fill(w.begin(), w.end(), omegas_[missing[k]]);
        built[k].resize(betas_.size());
        exact_->stiffness(betas_.data(), w.data(), betas_.size(), built[k].data());
      }
    };
    std::vector<std::thread> threads;
    for (std::size_t t = 1; t < workers; ++t) threads.emplace_back(work, t);
    work(0);
    for (auto& thread : threads) thread.join();
    for (std::size_t k = 0; k < missing.size(); ++k) rows_[missing[k]] = std::move(built[k]);
  }

  /// First node of the 4-point stencil around fractional index u on nodes 0..count-1.
  static int stencil_base(Real u, int count) {
    return std::clamp(static_cast<int>(std::floor(u)) - 1, 0, count - 4);
  }

  /// Cubic Lagrange weights at position t of the nodes t = -1, 0, 1, 2.
  static void lagrange_weights(Real t, Real weights[4]) {
    weights[0] = -t * (t - 1.0) * (t - 2.0) / 6.0;
    weights[1] = (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0;
    weights[2] = -(t + 1.0) * t * (t - 2.0) / 2.0;
    weights[3] = (t + 1.0) * t * (t - 1.0) / 6.0;
  }

  /// Bicubic interpolation in (ln beta, ln |omega|); rows must exist. beta >= 0.
  Complex interpolate(Real beta, Real omega) const {
    const Real u = std::log(beta / beta_min_) / log_beta_ratio_;
    const Real v = std::log(std::abs(omega) / omega_min_) / log_omega_ratio_;
    const int m0 = stencil_base(u, static_cast<int>(betas_.size()));
    const int j0 = stencil_base(v, static_cast<int>(omegas_.size()));
    Real wb[4], ww[4];
    lagrange_weights(u - (m0 + 1), wb);
    lagrange_weights(v - (j0 + 1), ww);
    Complex sum = 0.0;
    for (int a = 0; a < 4; ++a) {
      const std::vector<Complex>& row = rows_[j0 + a];
      Complex along = 0.0;
      for (int c = 0; c < 4; ++c) along += wb[c] * row[m0 + c];
      sum += ww[a] * along;
    }
    return omega < 0.0 ? std::conj(sum) : sum;
  }

  std::shared_ptr<const LayeredGroundUnderTrack> exact_;
  Real log_beta_ratio_ = 0.0, log_omega_ratio_ = 0.0, beta_min_, beta_max_, omega_min_, omega_max_;
  std::vector<Real> betas_, omegas_;
  mutable std::vector<std::vector<Complex>> rows_;
  mutable std::mutex mutex_;
};

}  // namespace railvib::ground
