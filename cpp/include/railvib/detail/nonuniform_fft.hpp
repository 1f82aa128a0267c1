#pragma once
/// @file nonuniform_fft.hpp
/// @brief A trigonometric sum at many arbitrary points through one FFT: the type-2
/// non-uniform FFT with a Gaussian kernel (Dutt & Rokhlin 1993; Greengard & Lee 2004), to
/// 4.1e-15 of sum |c_k| plus rounding (bound; ~1e-16 measured against long-double sums,
/// tests/cpp/test_nonuniform_fft.cpp). Used by the moving-load rule for its sums at the many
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
/// moving-load integrand does (|beta|^-4 on a rail), see ~eps. The phase: the lattice
/// position t/Delta is formed to ~eps absolute (below), so the transform adds no rounding of
/// the phases k t beyond ~eps; the direct sums round each k t (eps |k t|). Only the factor
/// exp(i k_c t) of an off-centre range rounds k_c t, as they do.
///
/// Cost. One FFT of M = 2n points (O(M log M)), n exponentials for the weights (kept between
/// calls of the same size), 2S = 32 exponentials and products per output: against n m
/// products directly, it pays once m is more than a few dozen (the caller decides: `pays`).

#include <algorithm>
#include <cmath>
#include <cstddef>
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

  /// The largest lattice used, 2^18 points (grids of up to 131072 samples): beyond it Eigen's
  /// kissfft falls out of cache (~5 ns per M log2 M at 2^19 and up, against ~1 ns below) and
  /// the per-thread workspace is not kept (a fresh plan and fresh pages each call), so the
  /// direct sums are as fast or faster there (measured at 2^19: 46-66 ms against 40 ms at 532
  /// points); they also check for interrupts every 16384 samples, where a transform is one
  /// call that cannot be interrupted (~5 ms at this size).
  static constexpr std::size_t largest_lattice = std::size_t(1) << 18;

  /// Whether one transform is cheaper than the n m direct products. The direct loop costs
  /// ~0.29 ns per product where the build has AVX (4 lanes of doubles: `make` builds for the
  /// machine) and ~0.7 ns with SSE2 (2 lanes: a portable build); the transform ~0.8 ns
  /// M log2 M (kissfft, its plan kept) and ~1 us per output (2S exponentials and products,
  /// the lattice values fetched). Measured on one core of this machine. The crossover: ~100-130
  /// outputs at n = 8192-131072 with AVX (where the transform is ~1.1-1.7x faster from ~120 on:
  /// the model errs towards the direct sums), ~40 without.
  static bool pays(std::size_t n, std::size_t m) {
    const std::size_t lattice = lattice_size(n);
    if (lattice > largest_lattice) return false;
#ifdef __AVX__
    constexpr Real direct_product = 0.29;  // [ns]
#else
    constexpr Real direct_product = 0.7;
#endif
    const Real M = static_cast<Real>(lattice), nn = static_cast<Real>(n), mm = static_cast<Real>(m);
    return direct_product * nn * mm > 0.8 * M * std::log2(M) + 1000.0 * mm;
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
    Workspace local;  // only for a caller that asks beyond `pays`
    Workspace& work = M <= largest_lattice ? Workspace::kept() : local;
    work.prepare(n, M);
    // Mode k at index k mod M, weighted; the rest of the lattice stays zero.
    for (std::size_t q = 0; q < n; ++q) {
      const std::size_t index = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(q) - K) & mask;
      work.lattice[index] = c[q] * work.weights[q];
    }
    work.fft.inv(work.g.data(), work.lattice.data(), static_cast<Eigen::Index>(M));
    const std::vector<Complex>& g = work.g;
    // phi(t - s_{m0+l}) = exp(-a (d - l)^2), d = t/Delta - m0 in [0, 1), a = pi^2/u; the
    // periodic images of the Gaussian are >= pi - S Delta away: exp(-(pi/2)^2/tau), nothing.
    const Real a = pi * pi / spread;
    constexpr std::ptrdiff_t S = static_cast<std::ptrdiff_t>(half_width);
    // The lattice position x = t M/(2pi) to ~eps absolute, not eps |x|: 1/(2pi) as the pair
    // r_hi + r_lo (to ~5e-34), M r exact (M a power of two), t (M r_hi) split exactly into
    // its rounded value and remainder by a fused multiply-add. A position error dx moves mode
    // k by k dx 2pi/M <= (pi/2) dx rad: so the transform adds no phase rounding of its own.
    constexpr Real inv_two_pi_hi = 0x1.45f306dc9c883p-3, inv_two_pi_lo = -0x1.6b01ec5417056p-57;
    const Real per_step_hi = static_cast<Real>(M) * inv_two_pi_hi, per_step_lo = static_cast<Real>(M) * inv_two_pi_lo;
    for (std::size_t p = 0; p < m; ++p) {
      const Real x = t[p] * per_step_hi;
      const Real remainder = std::fma(t[p], per_step_hi, -x) + t[p] * per_step_lo;
      Real floor_x = std::floor(x);
      Real d = (x - floor_x) + remainder;  // x - floor(x) is exact
      if (d < 0.0) {
        d += 1.0;
        floor_x -= 1.0;
      } else if (d >= 1.0) {
        d -= 1.0;
        floor_x += 1.0;
      }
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
  /// The transform's arrays, the deconvolution weights of the last (n, M) and Eigen's FFT
  /// (kissfft: g_m = sum_k in_k exp(+2 pi i k m / M) unscaled by `inv`), which keeps the
  /// twiddle factors of each size it has seen: their sines and cosines cost a third of a
  /// transform, the weights' exponentials and the fresh pages of the arrays another tenth
  /// each. So one workspace per thread is kept for M up to `largest_lattice` (at most ~17 MB
  /// with the plans); a larger transform (never asked for by `pays`) uses its own.
  struct Workspace {
    std::vector<Complex> lattice, g;
    std::vector<Real> weights;  // (1/M) / phihat_k for k = q - floor(n/2)
    std::size_t modes = 0, size = 0;
    Eigen::FFT<Real> fft;

    static Workspace& kept() {
      thread_local Workspace w;
      return w;
    }

    /// The weights (1/M) / phihat_k = sqrt(pi/u) exp(u k^2 / M^2): the 1/M of the rectangle
    /// rule folded in. The lattice zeroed (its modes are all overwritten after).
    void prepare(std::size_t n, std::size_t M) {
      fft.SetFlag(Eigen::FFT<Real>::Unscaled);
      if (size != M) {
        lattice.assign(M, Complex(0.0));
        g.resize(M);
      } else if (modes > n) {
        std::fill(lattice.begin(), lattice.end(), Complex(0.0));
      }
      if (modes != n || size != M) {
        const Real tau = spread / (static_cast<Real>(M) * static_cast<Real>(M)), scale = std::sqrt(pi / spread);
        const std::ptrdiff_t K = static_cast<std::ptrdiff_t>(n / 2);
        weights.resize(n);
        for (std::size_t q = 0; q < n; ++q) {
          const Real k = static_cast<Real>(static_cast<std::ptrdiff_t>(q) - K);
          weights[q] = scale * std::exp(tau * k * k);
        }
      }
      modes = n;
      size = M;
    }
  };
};

}  // namespace railvib::detail
