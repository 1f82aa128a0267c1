#pragma once
/// @file nonuniform_fft.hpp
/// @brief A trigonometric sum at many arbitrary points through one FFT: the type-2
/// non-uniform FFT with a Gaussian kernel (Dutt & Rokhlin 1993; Greengard & Lee 2004), to
/// ~4e-15 of sum |c_k| plus rounding. Used by the moving-load rule for its sums at the many
/// axle distances of a long train (moving_load/moving_load_fft.hpp, `add_sums`).
///
/// The problem. P(t_p) = sum_{q=0}^{n-1} c_q exp(i (k0 + q) t_p) at m real points t_p: n m
/// products directly. Centred on k_c = k0 + floor(n/2), P(t) = exp(i k_c t) Q(t) with
///   Q(t) = sum_{|k| <= K} c_k exp(i k t),  K = floor(n/2)  (c_k: the coefficient of mode k_c + k).
///
/// The identity. Let phi(t) = sum_p exp(-(t - 2 pi p)^2 / (4 tau)), the periodised Gaussian,
/// whose Fourier coefficients are phihat_k = sqrt(tau/pi) exp(-k^2 tau). For the deconvolved
/// g(s) = sum_k (c_k / phihat_k) exp(i k s),
///   (1/2pi) int_0^2pi g(s) phi(t - s) ds = Q(t)   exactly.
/// The lattice. On s_m = m Delta, Delta = 2pi/M (M a power of two >= 2n), g_m = g(s_m) is one
/// inverse FFT of size M of the zero-padded c_k / phihat_k, and the rectangle rule
///   Q_M(t) = (1/M) sum_m g_m phi(t - s_m)
/// is exact up to aliasing: (1/M) sum_m exp(i (k - l) s_m) is 1 if l = k mod M and 0 else, so
///   Q_M(t) = sum_k c_k sum_p (phihat_{k+pM} / phihat_k) exp(i (k + pM) t),
/// whose p = 0 term is Q. With u = tau M^2 and |k| <= K <= M/4, (k + pM)^2 - k^2 >= M (M - 2K)
/// >= M^2/2 for p != 0: the aliasing error is <= exp(-u/2) sum |c_k| (the next terms,
/// exp(-3u/2) and beyond, are nothing beside it).
/// The truncation. Only the 2S lattice points nearest t are summed: m = m0 + l, l = -S+1..S,
/// m0 = floor(t/Delta); those dropped are >= S Delta away. |g_m| <= sum |c_k| / phihat_k <=
/// sqrt(pi/tau) exp(K^2 tau) sum |c_k| <= sqrt(pi/tau) exp(u/16) sum |c_k|, and with
/// a = Delta^2/(4 tau) = pi^2/u the dropped terms add at most
///   (1/M) sqrt(pi/tau) exp(u/16) 2 sum_{j>=0} exp(-a (S + j)^2) sum |c_k|
///   <= 2 sqrt(pi/u) exp(u/16 - pi^2 S^2 / u) / (1 - exp(-2 pi^2 S / u)) sum |c_k|.
/// The choice. Equal exponents, u/2 = pi^2 S^2/u - u/16, give u = 4 pi S / 3 and both errors
/// ~exp(-2 pi S / 3): S = 16 (32 points per output), u = 67.02, aliasing 2.8e-15, truncation
/// 1.2e-15, together <= 4.1e-15 of sum |c_k|. For M > 2n both bounds only fall.
/// The rounding. The deconvolution weights grow to exp(K^2 tau) <= exp(u/16) = 66 at the
/// highest modes, so a flat spectrum could lose up to ~66 eps of sum |c_k| (the price of
/// the Gaussian at this oversampling); coefficients that decay away from the centre, as the
/// moving-load integrand does (|beta|^-4 on a rail), see ~eps. The phase: an error eps |t|
/// in t (it is a product, rounded) moves mode k by eps |k t|, as the direct sum's own rounded
/// products do; k_c t likewise.
///
/// Cost. One FFT of M = 2n points (O(M log M)), n exponentials for the weights, 2S = 32
/// exponentials and products per output: against n m products directly, it pays once m is
/// more than a few dozen (the caller decides: `pays`).

#include <cmath>
#include <cstddef>
#include <memory>
#include <vector>

#include <unsupported/Eigen/FFT>

#include "railvib/types.hpp"

namespace railvib::detail {

/// @brief The type-2 non-uniform FFT of this file.
struct NonuniformFft {
  /// Lattice points each side of an output (S).
  static constexpr std::size_t half_width = 16;
  /// u = tau M^2 = 4 pi S / 3 (the equal-exponent choice above).
  static constexpr Real spread = 4.0 * pi * static_cast<Real>(half_width) / 3.0;

  /// The FFT size for n coefficients: the least power of two >= 2n (and >= 4 S, so the 2S
  /// lattice points of an output are distinct).
  static std::size_t lattice_size(std::size_t n) {
    std::size_t m = 4 * half_width;
    while (m < 2 * n) m <<= 1;
    return m;
  }

  /// Whether one transform is cheaper than the n m direct products (Horner: ~0.7 ns each in
  /// the vectorised loop of the moving-load rule). The transform costs ~2.4 ns M log2 M
  /// (Eigen's kissfft, its plan kept), ~10 ns per coefficient for the weights and ~0.2 us per
  /// output (2S exponentials and products); measured on one core. Below the crossover
  /// (~60 outputs at n = 8192, ~130 at 65536) the direct sums stay.
  static bool pays(std::size_t n, std::size_t m) {
    const Real M = static_cast<Real>(lattice_size(n)), nn = static_cast<Real>(n), mm = static_cast<Real>(m);
    return 0.7 * nn * mm > 2.4 * M * std::log2(M) + 10.0 * nn + 200.0 * mm;
  }

  /// @brief out[p] = sum_{q=0}^{n-1} c[q] exp(i (first_mode + q) t[p]) for p < m (t finite).
  static void evaluate(const Complex* c, std::size_t n, std::ptrdiff_t first_mode, const Real* t, std::size_t m,
                       Complex* out) {
    if (n == 0) {
      for (std::size_t p = 0; p < m; ++p) out[p] = 0.0;
      return;
    }
    const std::size_t M = lattice_size(n), mask = M - 1;
    const std::ptrdiff_t K = static_cast<std::ptrdiff_t>(n / 2);
    const std::ptrdiff_t centre = first_mode + K;  // k_c
    // The weights (1/M) / phihat_k = sqrt(pi/u) exp(u k^2 / M^2), the 1/M of the rectangle
    // rule folded in; mode k at index k mod M.
    const Real tau = spread / (static_cast<Real>(M) * static_cast<Real>(M));
    const Real scale = std::sqrt(pi / spread);
    std::vector<Complex> lattice(M, Complex(0.0)), g(M);
    for (std::size_t q = 0; q < n; ++q) {
      const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(q) - K;
      const Real kk = static_cast<Real>(k);
      lattice[static_cast<std::size_t>(k) & mask] = c[q] * (scale * std::exp(tau * kk * kk));
    }
    transform(lattice.data(), g.data(), M);
    // phi(t - s_{m0+l}) = exp(-a (d - l)^2), d = t/Delta - m0 in [0, 1), a = pi^2/u; the
    // periodic images of the Gaussian are >= pi - S Delta away: exp(-(pi/2)^2/tau), nothing.
    const Real a = pi * pi / spread, per_step = static_cast<Real>(M) / (2.0 * pi);
    constexpr std::ptrdiff_t S = static_cast<std::ptrdiff_t>(half_width);
    for (std::size_t p = 0; p < m; ++p) {
      const Real x = t[p] * per_step;
      const Real floor_x = std::floor(x);
      const Real d = x - floor_x;  // exact
      const std::ptrdiff_t m0 = static_cast<std::ptrdiff_t>(floor_x);
      Real re = 0.0, im = 0.0;
      for (std::ptrdiff_t l = -S + 1; l <= S; ++l) {
        const Real e = d - static_cast<Real>(l), w = std::exp(-a * e * e);
        const Complex v = g[static_cast<std::size_t>(m0 + l) & mask];
        re += w * v.real();
        im += w * v.imag();
      }
      const Complex q(re, im);
      out[p] = centre == 0 ? q : std::polar(1.0, static_cast<Real>(centre) * t[p]) * q;
    }
  }

 private:
  /// g_m = sum_k in_k exp(+2 pi i k m / M), unscaled (Eigen's inverse; kissfft). Eigen keeps
  /// the twiddle factors of each size it has seen (its plan: M complex numbers, whose sines
  /// and cosines cost a third of a transform), so one per thread is kept for sizes up to
  /// 2^20 (16 MB); a larger transform plans afresh and frees its plan.
  static void transform(const Complex* in, Complex* out, std::size_t M) {
    constexpr std::size_t largest_kept = std::size_t(1) << 20;
    thread_local Eigen::FFT<Real> kept;
    if (M <= largest_kept) {
      kept.SetFlag(Eigen::FFT<Real>::Unscaled);
      kept.inv(out, in, static_cast<Eigen::Index>(M));
      return;
    }
    Eigen::FFT<Real> once;
    once.SetFlag(Eigen::FFT<Real>::Unscaled);
    once.inv(out, in, static_cast<Eigen::Index>(M));
  }
};

}  // namespace railvib::detail
