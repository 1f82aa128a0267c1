#pragma once
/// @file moving_load_fft.hpp
/// @brief The response of a track on a ground to a moving harmonic load: the wavenumber
/// integrals of docs/model.md, 'Moving harmonic loads', on an adaptive grid, by Eigen's FFT
/// for whole lines and by direct summation at given points, each with an error estimate.
///
/// A unit load exp(i Omega t) moving at speed c in +x. Each wavenumber component is harmonic at
/// omega = Omega - beta c in the fixed frame, so in the moving frame (xi = x - c t, > 0 ahead)
///   w_R(xi)    = (1/2pi) int exp(i beta xi) / K_R(beta, Omega - beta c) d beta,
///   w_G(xi, y) = (1/2pi) int exp(i beta xi) T_G H(beta, y, Omega - beta c) d beta.
///
/// The rule. Midpoints of cells of width h: beta_j = o + (j - N/2 + 1/2) h, j = 0..N-1, N a
/// power of two. The offset o = fmod(Omega/c, h) puts a cell boundary at beta = Omega/c, where
/// omega changes sign and, with hysteretic damping, the integrand jumps (sgn omega). For
/// Omega = 0 (or c = 0) o = 0: beta = 0 is a cell boundary, so the point beta = 0, omega = 0,
/// where k_G of a half-space vanishes logarithmically, is never sampled.
///
/// Corrections (each derived where it is implemented):
/// - the jump at beta = Omega/c: Euler-Maclaurin's h^2/24 term from one-sided differences,
///   which turns the rule's O(h^2) there into O(h^4);
/// - a log singularity at beta = 0 (Omega = 0 over a ground with no static settlement): the
///   rule's exact overshoot (h/2pi)(log 2/2)(A_+ + A_-) for F ~ A log|beta|, O(h) -> O(h^2 log h);
/// - the tail beyond the range B = N h/2: the power law through the last samples integrated to
///   infinity, F ~ |beta|^-p with p read off the last octave (p = 4 for a rail: 1/(EI beta^4)),
///   which lets B stop at ~10-30 characteristic wavenumbers instead of ~100-300;
/// - a pole close to the real axis (a wave along the track with little net damping): its aliases,
///   a geometric series, subtracted in closed form, so that h need not resolve its width; the
///   pole is located from the samples that stand out of their neighbours (`pole_alias`,
///   `find_poles`).
///
/// The error estimate. Poisson's summation formula gives the plain rule's result as
///   sum_n (-1)^n exp(i 2 pi n o / h) w(xi - n L),  L = 2 pi / h:
/// the exact w plus its aliases one period away, plus the algebraic errors the corrections
/// reduce. The returned result uses step h; the same integral with step 2h (period L/2, errors
/// far larger) is formed alongside, and |w_h - w_2h| bounds the error of w_h (it is about the
/// error of w_2h). Its maximum over the outputs and xi = 0 is used for every output: pointwise
/// it can be small by coincidence far from the load. The tail model's error is estimated from
/// the change with the exponent of the octave before and its phase drift. The grid is adapted
/// (range doubled while the tail error is too large, step halved while the step error is)
/// until both are below tolerance/2 times max |w| (which includes w(0), under the load);
/// halving the step reuses the fine samples and sums as the new coarse rule, doubling the
/// range samples and sums only the new outer half.
///
/// Points far apart: the two-level rule. A train's axle distances reach hundreds of metres,
/// and the step must keep the aliases of the farthest one away (first grid: 2pi/h > 4 x the
/// distance), so the plain rule's samples grow with the train over the whole range, ~8-16
/// beta_s. But what reaches far along the track lives at small |beta| (the waves the track and
/// ground carry); beyond a few beta_s, K_R is the rail's bending and its transform is short-
/// ranged. So F = tau F + (1 - tau) F, tau a smooth step (C-infinity) from 1 at 2 beta_s to 0
/// at 4 beta_s: the inner part tau F on the fine step over its own short range only (no tail: it
/// is zero beyond), the outer part (1 - tau) F on the step of a short reach over the whole
/// range, added at the points within the reach. Each part is a rule of its own, adapted and
/// estimated as above; what the outer part leaves beyond the reach (the cut) is measured on
/// its FFT line from the reach to twice it and doubles the reach until small (docs/model.md,
/// section 7; MovingLoad::two_level). On the 171 and 531 distances of 10 and 30 Mk 3 coaches
/// (Table 2 ground, the track presets, 25-83 m/s, 0.5-200 Hz) it is used wherever Omega/c is
/// within ~1.7 beta_s, takes about half the plain rule's samples there, and agrees with it to
/// within 23 % of the sum of their error estimates.
///
/// Points or lines. At a handful of points (contact offsets, receivers) the sum is done
/// directly, O(N) per point (Horner in exp(i h xi)), exact for the discretised integral, with
/// no interpolation error to estimate; the 9 offsets of a 4-axle coach on N = 4096 cost ~0.1 ms.
/// At many points (the hundreds of signed axle distances of a long train: 531 for 30 coaches,
/// on grids of up to 65536 samples over the Table 2 ground) the same sums come from a type-2
/// non-uniform FFT (detail/nonuniform_fft.hpp: one FFT of 2N points, 32 lattice values per
/// point; grids of up to 131072 samples), within 4.1e-15 of (h/2pi) sum |F_j| of the exact
/// sums, below the direct sums' own rounding; it is used where it costs less (`add_sums`),
/// which never includes the 24 probes of the step error, so the grid chosen is the direct
/// sums' (only max |w| sees the transform, to rounding). A whole line (the maximum along the rail, paper Figs 10-11) is one FFT of N
/// points on its own grid xi_m = (m - N/2) 2pi/(N h), no interpolation either.

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <unsupported/Eigen/FFT>

#include "railvib/detail/complex_arithmetic.hpp"
#include "railvib/detail/nonuniform_fft.hpp"
#include "railvib/ground/winkler_foundation.hpp"
#include "railvib/interrupt.hpp"
#include "railvib/track/track_ground_coupling.hpp"
#include "railvib/types.hpp"

namespace railvib::moving_load {

/// @brief A wavenumber rule: cell width and number of cells (a power of two >= 16).
struct WavenumberGrid {
  Real step = 0.0;       ///< h [rad/m] of the returned (fine) rule
  std::size_t size = 0;  ///< N
  /// Half-width B = N h / 2 [rad/m] of the wavenumber range.
  Real range() const { return 0.5 * step * static_cast<Real>(size); }
};

/// @brief Accuracy target and optional user grid.
struct IntegrationOptions {
  /// Target: error estimate <= tolerance * max |w| (relative to the response under the load).
  Real tolerance = 1e-6;
  /// A user grid: used as given, no adaptation (the estimate is still returned).
  std::optional<WavenumberGrid> grid;
  /// Largest N the adaptation may reach.
  std::size_t max_size = std::size_t(1) << 22;
  /// Points far apart may use the two-level rule (the file's header); false: the plain rule.
  bool two_level = true;
};

/// @brief What the integration did and how accurate it is.
struct IntegrationReport {
  WavenumberGrid grid;     ///< the fine rule of the result
  Real offset = 0.0;       ///< o [rad/m]
  Real scale = 0.0;        ///< max |w| over the outputs and xi = 0 [m/N]
  Real step_error = 0.0;   ///< max |w_h - w_2h| over the outputs [m/N]
  Real range_error = 0.0;  ///< error of the modelled tail [m/N] (inf if the integrand is not decaying)
  bool converged = false;  ///< both errors <= tolerance/2 * scale
  /// The two-level rule's outer part (size 0: the plain rule) and the reach [m] it is added within.
  WavenumberGrid outer;
  Real reach = 0.0;
  Real error() const { return step_error + range_error; }
};

/// @brief Fills out[i] = F(beta[i]) for n wavenumbers [rad/m] (one batch: one ground call).
using Integrand = std::function<void(const Real* beta, std::size_t n, Complex* out)>;

namespace detail {

inline bool valid_size(std::size_t n) { return n >= 16 && (n & (n - 1)) == 0; }

inline std::size_t power_of_two_at_least(Real x) {
  std::size_t n = 16;
  while (static_cast<Real>(n) < x && n < (std::size_t(1) << 40)) n <<= 1;
  return n;
}

/// A simple pole of the integrand close to the real axis: F(beta) ~ residue / (beta - location)
/// near it (see `pole_alias` for what the rule does with it).
struct Pole {
  Complex location;  ///< beta_p [rad/m]
  Complex residue;   ///< R = lim (beta - beta_p) F(beta)
};

/// A midpoint rule and its samples F(beta_j), beta_j = offset + (j - size/2 + 1/2) step.
/// For sums at fixed points it keeps the running sums and the sample ranges not yet in them,
/// so that doubling the range adds only the new samples.
struct Rule {
  Real step = 0.0;
  Real offset = 0.0;
  std::size_t size = 0;
  std::vector<Complex> samples;
  /// Index of the first sample above the jump wavenumber, or -1 (no jump correction).
  std::ptrdiff_t jump = -1;
  /// Index of the first sample above beta = 0 if the integrand is log-singular there, or -1.
  std::ptrdiff_t singular = -1;
  std::vector<std::pair<std::size_t, std::size_t>> pending;  ///< [first, last) not yet summed
  std::vector<Complex> sums;                                 ///< sum_j F_j exp(i beta_j xi_i), unscaled
  std::vector<Pole> poles;  ///< near-real poles whose aliases are removed in closed form
  Real beta(std::size_t j) const { return offset + (static_cast<Real>(j) - 0.5 * static_cast<Real>(size) + 0.5) * step; }
};

/// Offset o in [0, h) with a cell boundary at beta_jump: beta_jump = o + k h.
inline Real offset_for(Real beta_jump, Real step) {
  const Real o = std::fmod(beta_jump, step);
  return o < 0.0 ? o + step : o;
}

/// Index of the first sample above the cell boundary at beta_b (beta_b = o + k h), or -1 if
/// the corrections' three samples on either side are not all there.
inline std::ptrdiff_t boundary_index(const Rule& r, Real beta_b) {
  const Real k = std::round((beta_b - r.offset) / r.step) + 0.5 * static_cast<Real>(r.size);
  return (k >= 3.0 && k + 3.0 <= static_cast<Real>(r.size)) ? static_cast<std::ptrdiff_t>(k) : -1;
}

/// What the integrand does at the special boundaries: a jump at beta_jump (hysteretic damping,
/// c > 0) and a log singularity at beta = 0 (Omega = 0 over a ground with no static settlement).
struct Features {
  Real beta_jump = 0.0;
  bool jump = false;
  bool log_singular = false;
  /// The integrand is zero beyond the range (the inner part of the two-level rule): no tail.
  bool compact = false;
};

inline void locate_features(Rule& r, const Features& f) {
  r.jump = f.jump ? boundary_index(r, f.beta_jump) : -1;
  r.singular = f.log_singular ? boundary_index(r, 0.0) : -1;
}

inline void sample(const Integrand& F, Rule& r, std::size_t first, std::size_t count) {
  std::vector<Real> beta(count);
  for (std::size_t i = 0; i < count; ++i) beta[i] = r.beta(first + i);
  F(beta.data(), count, r.samples.data() + first);
}

inline Rule make_rule(const Integrand& F, Real step, std::size_t size, const Features& features) {
  Rule r;
  r.step = step;
  r.offset = offset_for(features.beta_jump, step);
  r.size = size;
  r.samples.resize(size);
  sample(F, r, 0, size);
  locate_features(r, features);
  r.pending = {{0, size}};
  return r;
}

/// The same step and offset over twice the range: the old samples become the middle half
/// (their wavenumbers, hence their running sums, are unchanged).
inline void double_range(const Integrand& F, Rule& r, const Features& features) {
  const std::size_t n = r.size;
  std::vector<Complex> old = std::move(r.samples);
  r.size = 2 * n;
  r.samples.assign(2 * n, Complex(0.0));
  std::copy(old.begin(), old.end(), r.samples.begin() + static_cast<std::ptrdiff_t>(n / 2));
  sample(F, r, 0, n / 2);
  sample(F, r, n + n / 2, n / 2);
  for (auto& p : r.pending) p = {p.first + n / 2, p.second + n / 2};
  r.pending.push_back({0, n / 2});
  r.pending.push_back({n + n / 2, 2 * n});
  locate_features(r, features);
}

/// The direct sums of `add_sums`. In blocks of 256 samples, each block by Horner's rule in
/// z = exp(i h xi) (one complex product per term; backward stable since |z| = 1) times the
/// exact exp(i beta_s xi) of its first sample, so the rounding stays ~256 eps. Real arithmetic
/// by hand: std::complex products may go through the NaN-recovering __muldc3. An interrupt
/// check every 64 blocks (16384 samples at every point: ~10 ms at 1000 points).
inline void direct_sums(const Rule& r, std::size_t first, std::size_t last, const Real* xi, std::size_t n, Complex* sums) {
  constexpr std::size_t block = 256;
  std::vector<Real> acc_re(n), acc_im(n), z_re(n), z_im(n);
  for (std::size_t i = 0; i < n; ++i) {
    z_re[i] = std::cos(r.step * xi[i]);
    z_im[i] = std::sin(r.step * xi[i]);
  }
  for (std::size_t s = first; s < last; s += block) {
    if (((s - first) / block) % 64 == 63) check_interrupt();
    const std::size_t e = std::min(last, s + block);
    const Complex top = r.samples[e - 1];
    for (std::size_t i = 0; i < n; ++i) {
      acc_re[i] = top.real();
      acc_im[i] = top.imag();
    }
    for (std::size_t j = e - 1; j-- > s;) {
      const Real fr = r.samples[j].real(), fi = r.samples[j].imag();
      for (std::size_t i = 0; i < n; ++i) {
        const Real ar = acc_re[i], ai = acc_im[i];
        acc_re[i] = ar * z_re[i] - ai * z_im[i] + fr;
        acc_im[i] = ar * z_im[i] + ai * z_re[i] + fi;
      }
    }
    const Real b0 = r.beta(s);
    for (std::size_t i = 0; i < n; ++i) sums[i] += std::polar(1.0, b0 * xi[i]) * Complex(acc_re[i], acc_im[i]);
  }
}

/// The same sums by the type-2 non-uniform FFT (detail/nonuniform_fft.hpp). With
/// beta_j = (o + h/2) + k h, k = j - N/2, the sum is exp(i (o + h/2) xi) P(h xi) for the
/// trigonometric polynomial P(t) = sum_k F_{k+N/2} exp(i k t): one FFT of 2 (last - first)
/// points and 32 lattice values per output. Its error is at most 4.1e-15 of sum |F_j| (the
/// bound derived there; ~1e-16 measured), less than the direct sums' own rounding; both take
/// t = h xi rounded, so both phases k t carry its ~eps |beta_j xi|.
inline void nonuniform_sums(const Rule& r, std::size_t first, std::size_t last, const Real* xi, std::size_t n,
                            Complex* sums) {
  std::vector<Real> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = r.step * xi[i];
  std::vector<Complex> p(n);
  const std::ptrdiff_t first_mode = static_cast<std::ptrdiff_t>(first) - static_cast<std::ptrdiff_t>(r.size / 2);
  check_interrupt();
  railvib::detail::NonuniformFft::evaluate(r.samples.data() + first, last - first, first_mode, t.data(), n, p.data());
  const Real base = r.offset + 0.5 * r.step;
  for (std::size_t i = 0; i < n; ++i) sums[i] += std::polar(1.0, base * xi[i]) * p[i];
}

/// Adds sum_{j in [first, last)} F_j exp(i beta_j xi_i) to sums[i] for n points, directly
/// (few points) or through one FFT (many), whichever costs less.
inline void add_sums(const Rule& r, std::size_t first, std::size_t last, const Real* xi, std::size_t n, Complex* sums) {
  if (railvib::detail::NonuniformFft::pays(last - first, n)) nonuniform_sums(r, first, last, xi, n, sums);
  else direct_sums(r, first, last, xi, n, sums);
}

/// The Euler-Maclaurin correction of the midpoint rule at the jump beta_c (a cell boundary):
///   int = h sum f(mid) + (h^2/24) [f'(beta_c-) - f'(beta_c+)] + O(h^4),
/// with f = F exp(i beta xi) / 2pi and the one-sided derivatives from the three samples on each
/// side, f'(0+) = (-2 f(h/2) + 3 f(3h/2) - f(5h/2)) / h + O(h^2) (derivative at 0 of the
/// quadratic through them). The weights below are these, times h^2/24 and 1/2pi.
/// `phase(k)` returns exp(i beta_k xi) for the six samples k = jump-3 .. jump+2.
template <class Phase>
Complex jump_correction(const Rule& r, Phase&& phase) {
  const std::ptrdiff_t k = r.jump;
  auto f = [&](std::ptrdiff_t j) { return r.samples[static_cast<std::size_t>(j)] * phase(j); };
  const Complex right = -2.0 * f(k) + 3.0 * f(k + 1) - f(k + 2);
  const Complex left = 2.0 * f(k - 1) - 3.0 * f(k - 2) + f(k - 3);  // = h f'(beta_c-)
  return (r.step / (24.0 * 2.0 * pi)) * (left - right);
}

/// The correction of the midpoint rule for a log singularity at the cell boundary beta = 0.
/// Near 0, F = A_+- log|beta| + B_+- + C_+- |beta| + ... on either side. For g(t) = log t the
/// rule over t > 0 with nodes (j + 1/2) h overshoots: h sum log((j+1/2)h) - int log t dt
/// -> (h/2) log 2 (Stirling: log Gamma(M + 1/2) - log Gamma(1/2) - (M log M - M) -> log(2)/2).
/// So the rule exceeds the integral by (h/2pi)(log 2 / 2)(A_+ + A_-); exp(i beta xi) = 1 + O(beta)
/// at the singularity leaves only O(h^2 log h). A_+- from the second difference of the three
/// samples at |beta| = h/2, 3h/2, 5h/2 on each side, which cancels B and C:
///   f1 - 2 f2 + f3 = A (log(1/2) - 2 log(3/2) + log(5/2)) = A log(5/9).
/// The remaining error is O(h^2 log h) instead of O(h).
inline Complex log_correction(const Rule& r) {
  const std::ptrdiff_t k = r.singular;
  auto F = [&](std::ptrdiff_t j) { return r.samples[static_cast<std::size_t>(j)]; };
  const Real log_ratio = std::log(5.0 / 9.0);
  const Complex a_plus = (F(k) - 2.0 * F(k + 1) + F(k + 2)) / log_ratio;
  const Complex a_minus = (F(k - 1) - 2.0 * F(k - 2) + F(k - 3)) / log_ratio;
  return -(r.step / (2.0 * pi)) * (0.5 * std::log(2.0)) * (a_plus + a_minus);
}

/// 24-node Gauss-Laguerre (weight exp(-t) on [0, inf)) and Gauss-Legendre ([-1, 1]) rules, by
/// Newton's iteration on the three-term recurrences (the Numerical Recipes starting guesses),
/// computed once. (No Eigen eigensolver: its headers warn under -Wall.)
struct GaussRule {
  std::vector<Real> x, w;
};

inline GaussRule make_gauss_legendre() {
  constexpr int n = 24;
  GaussRule g;
  for (int i = 1; i <= n; ++i) {
    Real x = std::cos(pi * (i - 0.25) / (n + 0.5)), pp = 1.0;
    for (int it = 0; it < 100; ++it) {
      Real p1 = 1.0, p2 = 0.0;
      for (int j = 1; j <= n; ++j) {
        const Real p3 = p2;
        p2 = p1;
        p1 = ((2.0 * j - 1.0) * x * p2 - (j - 1.0) * p3) / j;
      }
      pp = n * (x * p1 - p2) / (x * x - 1.0);
      const Real dx = p1 / pp;
      x -= dx;
      if (std::abs(dx) < 1e-15) break;
    }
    g.x.push_back(x);
    g.w.push_back(2.0 / ((1.0 - x * x) * pp * pp));
  }
  return g;
}

inline GaussRule make_gauss_laguerre() {
  constexpr int n = 24;
  GaussRule g;
  Real z = 0.0;
  for (int i = 0; i < n; ++i) {
    if (i == 0) z = 3.0 / (1.0 + 2.4 * n);
    else if (i == 1) z += 15.0 / (1.0 + 2.5 * n);
    else {
      const Real ai = i - 1.0;
      z += (1.0 + 2.55 * ai) / (1.9 * ai) * (z - g.x[i - 2]);
    }
    Real pp = 1.0, p2 = 0.0;
    for (int it = 0; it < 100; ++it) {
      Real p1 = 1.0;
      p2 = 0.0;
      for (int j = 0; j < n; ++j) {
        const Real p3 = p2;
        p2 = p1;
        p1 = ((2.0 * j + 1.0 - z) * p2 - j * p3) / (j + 1.0);
      }
      pp = (n * p1 - n * p2) / z;
      const Real dz = p1 / pp;
      z -= dz;
      if (std::abs(dz) < 1e-15 * std::max(1.0, z)) break;
    }
    g.x.push_back(z);
    g.w.push_back(-1.0 / (pp * n * p2));
  }
  return g;
}

inline const GaussRule& gauss_laguerre() {
  static const GaussRule g = make_gauss_laguerre();
  return g;
}
inline const GaussRule& gauss_legendre() {
  static const GaussRule g = make_gauss_legendre();
  return g;
}

/// J(p, v) = int_1^inf t^-p exp(i v t) dt for p > 1, v real: the tail of a power law.
/// - v = 0: 1/(p - 1).
/// - |v| >= 40: integration by parts, J = (i/v) exp(i v) sum_k (p)_k / (i v)^k, 12 terms
///   (asymptotic; the first omitted term is < 1e-8 of the sum for p < 6).
/// - 4 <= |v| < 40: the path t = 1 + i sgn(v) tau/|v| into the half-plane where exp(i v t)
///   decays: J = (i sgn v / |v|) exp(i v) int_0^inf (1 + i sgn(v) tau/|v|)^-p exp(-tau) d tau,
///   24-node Gauss-Laguerre (the integrand's branch point is |v| >= 4 away: ~1e-7 or better).
/// - |v| < 4: int_1^T on t = exp(s) by 24-node Gauss-Legendre (at most 4 rad of phase), with
///   T = 4/|v|, plus T^(1-p) J(p, 4 sgn v).
/// The tails it models are ~1e-3 of the response, so these accuracies are ample.
inline Complex power_tail(Real p, Real v) {
  if (v == 0.0) return 1.0 / (p - 1.0);
  const Real a = std::abs(v), sgn = v > 0.0 ? 1.0 : -1.0;
  if (a >= 40.0) {
    Complex sum = 0.0, term = 1.0;
    for (int k = 0; k < 12; ++k) {
      sum += term;
      term *= (p + k) / Complex(0.0, v);
    }
    return Complex(0.0, 1.0 / v) * std::polar(1.0, v) * sum;
  }
  if (a >= 4.0) {
    const GaussRule& g = gauss_laguerre();
    Complex sum = 0.0;
    for (std::size_t k = 0; k < g.x.size(); ++k) sum += g.w[k] * std::pow(Complex(1.0, sgn * g.x[k] / a), -p);
    return Complex(0.0, sgn / a) * std::polar(1.0, v) * sum;
  }
  const Real T = 4.0 / a, half = 0.5 * std::log(T);
  const GaussRule& g = gauss_legendre();
  Complex near = 0.0;
  for (std::size_t k = 0; k < g.x.size(); ++k) {
    const Real t = std::exp(half * (1.0 + g.x[k]));
    near += g.w[k] * std::pow(t, 1.0 - p) * std::polar(1.0, v * t);
  }
  return half * near + std::pow(T, 1.0 - p) * power_tail(p, 4.0 * sgn);
}

/// The integrand beyond the range, modelled on each side as the power law through the last
/// sample, F(beta) = F_e (|beta|/|beta_e|)^-p, with p read off the last octave (|beta_e|/2 to
/// |beta_e|). Its integral from the outer cell edge to infinity is added to the rule; the same
/// with p read off the octave before estimates the model's error.
struct TailFit {
  struct Side {
    Complex amplitude;  ///< F at the last sample
    Real reference;     ///< |beta| of the last sample
    Real edge;          ///< |beta| of the outer cell boundary
    Real p_last, p_prev;
    Real mismatch;      ///< |F(B/2) / model(B/2) - 1|: the phase drift the model ignores
    Real direction;     ///< +1 right, -1 left: exp(i beta xi) = exp(i direction |beta| xi)
    bool past_jump;     ///< the jump lies beyond the range on this side: the model's phase is off there
  } side[2];
  bool decaying = true;  ///< both exponents > 1.5 on both sides (power-law regime)
};

inline TailFit fit_tail(const Rule& r, const Features& f) {
  TailFit t;
  const std::size_t n = r.size;
  const std::size_t idx[2][3] = {{0, n / 4, 3 * n / 8}, {n - 1, 3 * n / 4, 5 * n / 8}};  // end, B/2, B/4
  for (int s = 0; s < 2; ++s) {
    auto& side = t.side[s];
    if (f.compact) {  // nothing beyond the range: a zero tail, known exactly
      side = TailFit::Side{Complex(0.0), 1.0, 1.0, 2.0, 2.0, 0.0, s == 0 ? -1.0 : 1.0, false};
      continue;
    }
    const Real b0 = std::abs(r.beta(idx[s][0])), b1 = std::abs(r.beta(idx[s][1])), b2 = std::abs(r.beta(idx[s][2]));
    const Real f0 = std::abs(r.samples[idx[s][0]]), f1 = std::abs(r.samples[idx[s][1]]),
               f2 = std::abs(r.samples[idx[s][2]]);
    side.amplitude = r.samples[idx[s][0]];
    side.reference = b0;
    side.edge = b0 + 0.5 * r.step;
    side.direction = s == 0 ? -1.0 : 1.0;
    side.p_last = f0 > 0.0 ? std::log(f1 / f0) / std::log(b0 / b1) : 2.0;
    side.p_prev = f1 > 0.0 ? std::log(f2 / f1) / std::log(b1 / b2) : 2.0;
    if (!(side.p_last > 1.5 && side.p_prev > 1.5)) t.decaying = false;
    side.mismatch = f0 > 0.0 ? std::abs(r.samples[idx[s][1]] / (side.amplitude * std::pow(b1 / b0, -side.p_last)) - 1.0) : 0.0;
    side.past_jump = f.jump && (s == 0 ? f.beta_jump < r.beta(0) : f.beta_jump > r.beta(n - 1));
  }
  return t;
}

/// (1/2pi) int over one side's tail of F_e (|beta|/|beta_e|)^-p exp(i beta xi).
inline Complex side_tail(const TailFit::Side& s, Real p, Real xi) {
  return s.amplitude * std::pow(s.reference / s.edge, p) * s.edge * power_tail(p, s.direction * s.edge * xi) / (2.0 * pi);
}

/// The modelled tail at xi, and its error estimate: twice the change with the exponent of the
/// octave before (the two agree as the power law sets in), plus the tail times the model's
/// mismatch at B/2 (the phase drift it ignores, larger at B/2 than beyond B), plus the whole
/// tail of a side past the jump, whose phase the model does not know; inf if not decaying.
inline Complex tail_value(const TailFit& t, Real xi, Real& error) {
  Complex total = 0.0;
  error = 0.0;
  for (const auto& s : t.side) {
    if (s.amplitude == Complex(0.0)) continue;
    const Complex last = side_tail(s, std::max(s.p_last, 1.5), xi);
    total += last;
    error += 2.0 * std::abs(last - side_tail(s, std::max(s.p_prev, 1.5), xi)) +
             std::abs(last) * (s.mismatch + (s.past_jump ? 1.0 : 0.0));
  }
  if (!t.decaying) error = std::numeric_limits<Real>::infinity();
  return total;
}

/// The aliases of a near-real pole, removed from the rule in closed form.
///
/// Why. Where the load's line omega = Omega - beta c passes close to a zero of K_R(beta, omega)
/// that has little damping, the integrand has a simple pole R/(beta - beta_p) at a distance
/// |Im beta_p| from the real axis, and w has the wave i R exp(i beta_p xi) on the side of the
/// load that the sign of Im beta_p picks, decaying only as exp(-|Im beta_p xi|). Its aliases
/// (Poisson's formula, at the top of this file) are as large as the wave until the period
/// L = 2pi/h spans many decay lengths: a plain rule needs h well below |Im beta_p|, a grid
/// that grows as 1/|Im beta_p|. (A passive track and ground keep such poles away from the
/// axis. The k_G = 1/H(beta, 0, omega) of the centreline compatibility is not passive
/// everywhere, and a zero of K_R can cross the real axis at an isolated load frequency:
/// docs/model.md, section 7.)
///
/// The closed form. Let s(x) be the pole's own transform, (1/2pi) int exp(i beta x) R/(beta -
/// beta_p) d beta = i R exp(i beta_p x) for x > 0 if Im beta_p > 0, -i R exp(i beta_p x) for
/// x < 0 if Im beta_p < 0, zero on the other side. The infinite rule adds to it
///   E(xi) = sum_{n != 0} (-1)^n exp(i 2pi n o/h) s(xi - n L),
/// and for |xi| < L only the terms on the wave's side survive: a geometric series in
/// r = -exp(i (o - beta_p) L), |r| = exp(Im beta_p L),
///   Im beta_p > 0:  E = i R exp(i beta_p xi) / (r - 1)        (n = -1, -2, ...),
///   Im beta_p < 0:  E = i R exp(i beta_p xi) r / (r - 1)      (n = 1, 2, ...),
///   Im beta_p = 0:  their mean, the principal value.
/// Subtracting E leaves the rule of the remainder F - R/(beta - beta_p), which is smooth at
/// beta_p and whose waves decay: the rule then converges at the grid the rest of the integrand
/// needs. Outputs are at |xi| <= L/2 (points: the first grid's L is > 4 times the farthest
/// point; lines: the FFT grid). The exponent of r is reduced mod 2pi first: beta_p - o is at
/// most ~10^6 steps, so the phase keeps ~1e-9.
inline Complex pole_alias(const Rule& r, const Pole& p, Real xi) {
  const Real t = (p.location.real() - r.offset) / r.step;  // (beta_p - o)/h
  const Real frac = t - std::round(t);                      // exp(i (o - beta_p) L) = exp(-i 2pi frac) exp(decay)
  const Real decay = 2.0 * pi * p.location.imag() / r.step;  // Im beta_p L
  const Complex wave = I * p.residue;
  if (decay > 0.0) {  // with q = 1/r: E = i R exp(i beta_p xi) q / (1 - q), |q| < 1
    const Complex q = -std::exp(Complex(-decay, 2.0 * pi * frac));
    return wave * -std::exp(I * p.location * xi + Complex(-decay, 2.0 * pi * frac)) / (1.0 - q);
  }
  const Complex rr = -std::exp(Complex(decay, -2.0 * pi * frac));
  const Complex shifted = -std::exp(I * p.location * xi + Complex(decay, -2.0 * pi * frac));  // exp(i beta_p xi) r
  if (decay < 0.0) return wave * shifted / (rr - 1.0);
  return 0.5 * wave * (std::exp(I * p.location * xi) + shifted) / (rr - 1.0);
}

/// An interpolant through n samples at the Chebyshev points x_k = cos(pi (k + 1/2)/n) of
/// [-1, 1], evaluated with its derivative at a complex t by Clenshaw's recurrence: the
/// continuation of an analytic function off the real segment, accurate while t stays well
/// inside the ellipse through its nearest singularity.
struct ChebyshevInterpolant {
  std::vector<Complex> c;

  static Real node(std::size_t k, std::size_t n) { return std::cos(pi * (static_cast<Real>(k) + 0.5) / static_cast<Real>(n)); }

  explicit ChebyshevInterpolant(const std::vector<Complex>& f) : c(f.size()) {
    const std::size_t n = f.size();
    for (std::size_t m = 0; m < n; ++m) {
      Complex sum = 0.0;
      for (std::size_t k = 0; k < n; ++k)
        sum += f[k] * std::cos(pi * static_cast<Real>(m) * (static_cast<Real>(k) + 0.5) / static_cast<Real>(n));
      c[m] = (m == 0 ? 1.0 : 2.0) * sum / static_cast<Real>(n);
    }
  }

  /// p(t) and p'(t): b_m = c_m + 2t b_{m+1} - b_{m+2}, p = c_0 + t b_1 - b_2, differentiated.
  void evaluate(Complex t, Complex& value, Complex& derivative) const {
    Complex b1 = 0.0, b2 = 0.0, d1 = 0.0, d2 = 0.0;
    for (std::size_t m = c.size() - 1; m >= 1; --m) {
      const Complex b = c[m] + 2.0 * t * b1 - b2, d = 2.0 * b1 + 2.0 * t * d1 - d2;
      b2 = b1;
      b1 = b;
      d2 = d1;
      d1 = d;
    }
    value = c[0] + t * b1 - b2;
    derivative = b1 + t * d1 - d2;
  }

  /// A zero by Newton's iteration from t, or nothing if it does not settle within |t| <= 2.
  std::optional<Complex> zero(Complex t) const {
    for (int it = 0; it < 60; ++it) {
      Complex v, d;
      evaluate(t, v, d);
      if (!(std::abs(d) > 0.0)) return std::nullopt;
      const Complex step = v / d;
      t -= step;
      if (!std::isfinite(t.real()) || !std::isfinite(t.imag()) || std::abs(t) > 2.0) return std::nullopt;
      if (std::abs(step) <= 1e-14 * (1.0 + std::abs(t))) return t;
    }
    return std::nullopt;
  }
};

/// The zero of K (the integrand's denominator: the condensed K_R along the load's line) near
/// a candidate wavenumber `center`, and F's residue there, or nothing. Two Chebyshev windows
/// of 8 points: the first of half-width `half_width` (2h: the sample that stood out is within
/// h/2 of the pole's real part) locates the zero; the second, centred on it with half-width
/// max(2 |Im beta_p|, half_width/32), where the continuation to beta_p is short and K nearly
/// linear, gives it to ~1e-12 of the window (the windows span a few cells of the rule; K,
/// unlike F, has no near-singular feature at the pole). The residue is N(beta_p)/K'(beta_p)
/// with N = F K analytic there (N = 1 for the rail, T_G H K_R for the ground). A window that
/// would cross `barrier` (the jump at Omega/c, where sgn(omega) switches the damping; beta = 0
/// for Omega = 0) is refused: K is not analytic across it.
inline std::optional<Pole> locate_pole(const Integrand& F, const Integrand& K, Real center, Real half_width,
                                       Real barrier) {
  constexpr std::size_t n = 8;
  std::vector<Real> beta(n);
  std::vector<Complex> k(n), f(n);
  auto window = [&](Real mid, Real half) {
    if (std::abs(barrier - mid) <= half) return false;
    for (std::size_t i = 0; i < n; ++i) beta[i] = mid + half * ChebyshevInterpolant::node(i, n);
    K(beta.data(), n, k.data());
    return true;
  };
  if (!window(center, half_width)) return std::nullopt;
  const auto first = ChebyshevInterpolant(k).zero(0.0);
  if (!first) return std::nullopt;
  const Complex guess = center + half_width * *first;
  const Real half = std::max(2.0 * std::abs(guess.imag()), half_width / 32.0);
  if (!window(guess.real(), half)) return std::nullopt;
  const ChebyshevInterpolant denominator(k);
  const auto t = denominator.zero(Complex(0.0, guess.imag() / half));
  if (!t || std::abs(*t) > 1.5) return std::nullopt;
  F(beta.data(), n, f.data());
  for (std::size_t i = 0; i < n; ++i) f[i] *= k[i];
  Complex kv, kd, nv, nd;
  denominator.evaluate(*t, kv, kd);
  ChebyshevInterpolant(f).evaluate(*t, nv, nd);
  const Pole p{guess.real() + half * *t, nv * half / kd};
  if (!std::isfinite(p.residue.real()) || !std::isfinite(p.residue.imag())) return std::nullopt;
  return p;
}

/// Finds the poles the rule cannot resolve among its samples and adds them to `poles`. A pole
/// of width |Im beta_p| below ~2h shows as a sample that stands out of those two cells away
/// (|F| falls as 1/|beta - beta_p|: by 1.25 or more from the largest to them; a feature
/// resolved over several cells falls less). Up to 8 such local maxima, the largest first and
/// none within 2h of a pole already known, are refined by `locate_pole`; a pole is kept if its
/// aliases matter to the coarse rule, exp(-|Im beta_p| L/2) > exp(-40), i.e. |Im beta_p| <
/// 40 h/pi. Where no sample stands out nothing changes, bit for bit.
inline void find_poles(const Integrand& F, const Integrand& K, const Rule& r, const Features& features,
                       std::vector<Pole>& poles) {
  constexpr std::size_t most = 8;
  constexpr Real sharpness = 1.25;
  std::vector<Real> a(r.size);  // |F_j|^2
  for (std::size_t j = 0; j < r.size; ++j) a[j] = std::norm(r.samples[j]);
  std::vector<std::pair<Real, std::size_t>> peaks;
  for (std::size_t j = 2; j + 2 < r.size; ++j)
    if (a[j] >= a[j - 1] && a[j] >= a[j + 1] && a[j] > sharpness * sharpness * std::max(a[j - 2], a[j + 2]))
      peaks.push_back({a[j], j});
  std::sort(peaks.begin(), peaks.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  if (peaks.size() > most) peaks.resize(most);
  for (const auto& peak : peaks) {
    const Real beta = r.beta(peak.second);
    const auto known = [&](Real b) {
      return std::any_of(poles.begin(), poles.end(), [&](const Pole& p) { return std::abs(p.location.real() - b) < 2.0 * r.step; });
    };
    if (known(beta)) continue;
    const auto p = locate_pole(F, K, beta, 2.0 * r.step, features.beta_jump);
    if (p && std::abs(p->location.imag()) < 40.0 * r.step / pi && !known(p->location.real())) poles.push_back(*p);
  }
}

/// The rule's result at n points: (h/2pi) times the running sums (brought up to date), the jump
/// and log corrections, the modelled tail and the poles' aliases removed; range_error[i] the
/// tail's error estimate.
inline void point_values(Rule& r, const TailFit& tail, const Real* xi, std::size_t n, Complex* out, Real* range_error) {
  if (r.sums.size() != n) {
    r.sums.assign(n, Complex(0.0));
    r.pending = {{0, r.size}};
  }
  for (const auto& p : r.pending) add_sums(r, p.first, p.second, xi, n, r.sums.data());
  r.pending.clear();
  const Real w = r.step / (2.0 * pi);
  const Complex singular = r.singular >= 0 ? log_correction(r) : Complex(0.0);
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = w * r.sums[i] + singular + tail_value(tail, xi[i], range_error[i]);
    if (r.jump >= 0) out[i] += jump_correction(r, [&](std::ptrdiff_t j) { return std::polar(1.0, r.beta(static_cast<std::size_t>(j)) * xi[i]); });
    for (const Pole& p : r.poles) out[i] -= pole_alias(r, p, xi[i]);
  }
}

/// The rule at all xi_m = (m - N/2) dxi, dxi = 2pi/(N h), by one inverse FFT of N points.
/// beta_j xi_m = o xi_m + (2pi/N)(j - N/2 + 1/2)(m - N/2), and for N/2 even
/// exp(i (2pi/N)(j - N/2)(m - N/2)) = exp(i 2pi j m/N) (-1)^j (-1)^m, so
///   w_m = (h/2pi) exp(i o xi_m) (-1)^m exp(i pi (m - N/2)/N) sum_j (-1)^j F_j exp(i 2pi j m/N),
/// the last sum being Eigen's unscaled inverse transform (kissfft; N a power of two >= 16:
/// fast, and clear of its N = 1 crash). The pointer overload: the MatrixBase one rejects Ref.
inline void fft_line(const Rule& r, const TailFit& tail, Eigen::FFT<Real>& fft, std::vector<Complex>& out,
                     std::vector<Real>& range_error) {
  const std::size_t n = r.size;
  std::vector<Complex> in(n);
  for (std::size_t j = 0; j < n; ++j) in[j] = (j & 1) ? -r.samples[j] : r.samples[j];
  out.resize(n);
  range_error.resize(n);
  fft.SetFlag(Eigen::FFT<Real>::Unscaled);
  fft.inv(out.data(), in.data(), static_cast<Eigen::Index>(n));
  const Real dxi = 2.0 * pi / (static_cast<Real>(n) * r.step);
  const Real w = r.step / (2.0 * pi);
  const Complex singular = r.singular >= 0 ? log_correction(r) : Complex(0.0);
  for (std::size_t m = 0; m < n; ++m) {
    const Real centred = static_cast<Real>(m) - 0.5 * static_cast<Real>(n);
    const Real xi = centred * dxi;
    out[m] *= ((m & 1) ? -w : w) * std::polar(1.0, r.offset * xi + pi * centred / static_cast<Real>(n));
    out[m] += singular + tail_value(tail, xi, range_error[m]);
    if (r.jump >= 0) {
      // The six phases exp(i beta_k xi) = exp(i beta_jump xi) exp(i (k - jump + 1/2) h xi).
      const Real beta_jump = r.beta(static_cast<std::size_t>(r.jump)) - 0.5 * r.step;
      const Complex base = std::polar(1.0, beta_jump * xi), half = std::polar(1.0, 0.5 * r.step * xi);
      const Complex z = half * half, zi = std::conj(z), hi = std::conj(half);
      const Complex p0 = base * half, m0 = base * hi;  // k = jump, jump - 1
      const Complex table[6] = {m0 * zi * zi, m0 * zi, m0, p0, p0 * z, p0 * z * z};
      out[m] += jump_correction(r, [&](std::ptrdiff_t j) { return table[j - r.jump + 3]; });
    }
    for (const Pole& p : r.poles) out[m] -= pole_alias(r, p, xi);
  }
}

/// What one evaluation of the rules gives: the response scale, the step error and the tail error.
struct Measured {
  Real scale;
  Real step_error;
  Real range_error;
};

/// @brief The adaptive loop shared by points and lines. `measure(fine, coarse, all)` forms
/// the outputs of the rules, keeps those of the fine one, and returns what it measured; with
/// all == false it may look at a representative subset of the outputs only (many points),
/// and the loop measures with all == true before it stops, refining further if that says so.
/// `denominator` (K with F = N/K) locates the poles the fine rule cannot resolve, looked for
/// whenever the fine rule has new samples; both rules remove their aliases. The targets:
/// step error <= tolerance/2 and tail error <= range_tolerance/2 (0: the tolerance) times
/// max(scale, scale_floor). A part of the two-level rule is held to the scale of the whole
/// response, not to its own, and its outer part, which carries the whole tail, to shares of
/// the tolerance that differ for the two errors.
template <class Measure>
IntegrationReport integrate(const Integrand& F, const Integrand& denominator, const Features& features,
                            WavenumberGrid start, bool adapt, const IntegrationOptions& options, Measure&& measure,
                            Real scale_floor = 0.0, Real range_tolerance = 0.0) {
  if (range_tolerance <= 0.0) range_tolerance = options.tolerance;
  Rule fine = make_rule(F, start.step, start.size, features);
  Rule coarse = make_rule(F, 2.0 * start.step, start.size / 2, features);
  std::vector<Pole> poles;
  const auto look_for_poles = [&] {
    find_poles(F, denominator, fine, features, poles);
    fine.poles = poles;
    coarse.poles = poles;
  };
  look_for_poles();
  IntegrationReport report;
  bool all = false;
  for (;;) {
    check_interrupt();  // each pass samples up to N new wavenumbers and sums them
    Measured m = measure(fine, coarse, all);
    const auto met = [&](const Measured& x) {
      const Real scale = std::max(x.scale, scale_floor);
      return x.range_error <= 0.5 * range_tolerance * scale && x.step_error <= 0.5 * options.tolerance * scale;
    };
    if (!all && (met(m) || !adapt || 2 * fine.size > options.max_size)) {
      all = true;  // about to stop: the values and the estimate on every output
      m = measure(fine, coarse, all);
    }
    report.grid = WavenumberGrid{fine.step, fine.size};
    report.offset = fine.offset;
    report.scale = m.scale;
    report.step_error = m.step_error;
    report.range_error = m.range_error;
    const Real scale = std::max(m.scale, scale_floor);
    const bool range_ok = report.range_error <= 0.5 * range_tolerance * scale,
               step_ok = m.step_error <= 0.5 * options.tolerance * scale;
    report.converged = range_ok && step_ok;
    if (!adapt || report.converged || 2 * fine.size > options.max_size) break;
    if (!range_ok) {
      double_range(F, fine, features);
      double_range(F, coarse, features);
    } else {
      coarse = std::move(fine);  // the fine rule at step h is the coarse rule of step h/2
      fine = make_rule(F, 0.5 * coarse.step, 2 * coarse.size, features);
    }
    look_for_poles();
  }
  return report;
}

/// The split of the two-level rule: tau(beta) = 1 for |beta| <= start, 0 for |beta| >= end,
/// and between them the smooth step tau = g(1 - t) / (g(t) + g(1 - t)), g(t) = exp(-1/t),
/// t = (|beta| - start)/(end - start). All its derivatives vanish at both ends, so each part's
/// transform falls faster than any power of |xi| beyond its own structure (a cosine step,
/// C1 only, left a |xi|^-3 tail that took the outer part ~50 m out at tolerance 1e-6).
struct Taper {
  Real start = 0.0, end = 0.0;
  Real inner(Real beta) const {
    const Real a = std::abs(beta);
    if (a <= start) return 1.0;
    if (a >= end) return 0.0;
    const Real t = (a - start) / (end - start);
    const Real up = std::exp(-1.0 / t), down = std::exp(-1.0 / (1.0 - t));
    return down / (up + down);
  }
};

/// tau F (inner) or (1 - tau) F, with F evaluated only where its factor is not zero.
inline Integrand tapered(const Integrand& F, Taper taper, bool inner) {
  return [F, taper, inner](const Real* beta, std::size_t n, Complex* out) {
    std::vector<Real> at, factor;
    std::vector<std::size_t> index;
    for (std::size_t i = 0; i < n; ++i) {
      const Real t = inner ? taper.inner(beta[i]) : 1.0 - taper.inner(beta[i]);
      out[i] = Complex(0.0);
      if (t > 0.0) {
        at.push_back(beta[i]);
        factor.push_back(t);
        index.push_back(i);
      }
    }
    std::vector<Complex> values(at.size());
    if (!at.empty()) F(at.data(), at.size(), values.data());
    for (std::size_t k = 0; k < at.size(); ++k) out[index[k]] = factor[k] * values[k];
  };
}

inline void check_finite(Real value, const char* name, bool non_negative) {
  if (!std::isfinite(value) || (non_negative && value < 0.0))
    throw std::invalid_argument(std::string(name) + (non_negative ? " must be finite and >= 0" : " must be finite"));
}

}  // namespace detail

/// @brief A whole line of the response on the FFT's own grid.
struct ResponseLine {
  std::vector<Real> xi;         ///< moving coordinate [m], > 0 ahead of the load
  std::vector<Complex> values;  ///< receptance [m/N]
  std::vector<Real> errors;     ///< error estimate [m/N]: one absolute bound for the whole line
  IntegrationReport report;
};

/// @brief Receptances of a track on a ground under a moving harmonic load (paper Section 2.2).
class MovingLoad {
 public:
  /// @throws std::invalid_argument if coupling is null
  explicit MovingLoad(std::shared_ptr<const track::TrackGroundCoupling> coupling) : coupling_(std::move(coupling)) {
    if (!coupling_) throw std::invalid_argument("coupling must not be null");
    // Hysteretic damping anywhere makes the integrand jump where omega changes sign. The only
    // ground known to be free of it is the (viscous) Winkler bed; any other is assumed to
    // have it. Without a jump the correction would only add an O(h^4) error to a rule that
    // converges faster.
    hysteretic_ = dynamic_cast<const ground::WinklerFoundation*>(&coupling_->ground()) == nullptr;
    const auto& t = coupling_->track();
    for (const auto& node : t.nodes())
      for (const auto& b : node.beams) hysteretic_ = hysteretic_ || b.loss_factor > 0.0;
    for (const auto& sp : t.springs()) hysteretic_ = hysteretic_ || sp.loss_factor > 0.0;
    // A ground whose static stiffness k_G(beta, 0) falls by more than a quarter from beta = 1e-3
    // to 1e-6 rad/m has no finite static settlement under a line load: k_G ~ 1/log(1/|beta|), as
    // over a half-space (a halving there); a Winkler bed or a layer on a rigid base stays put.
    const Real probe_beta[2] = {1e-3, 1e-6}, probe_omega[2] = {0.0, 0.0};
    Complex probe_kg[2];
    coupling_->ground().stiffness(probe_beta, probe_omega, 2, probe_kg);
    log_singular_ = std::abs(probe_kg[1]) < 0.75 * std::abs(probe_kg[0]);
  }

  const track::TrackGroundCoupling& coupling() const { return *coupling_; }

  /// @brief The wavenumber [rad/m] at which the rail's integrand starts to fall as beta^-4:
  /// the largest of (|K_R(probe)|/EI)^(1/4) (the rail on its support), (m Omega^2/EI)^(1/4) (the
  /// free bending wave) and c sqrt(m/EI) (where EI beta^4 overtakes m (beta c)^2). It sets the
  /// first grid only; the adaptation finds the rest. The probe is beta = 0 unless Omega = 0,
  /// where beta = 0 would sample the ground's static singularity.
  Real characteristic_wavenumber(Real Omega, Real speed) const {
    const auto& rail = coupling_->track().rail();
    Real mass = coupling_->track().nodes()[0].mass;
    for (const auto& b : coupling_->track().nodes()[0].beams) mass += b.mass;
    const Real probe = Omega != 0.0 ? 0.0 : 1e-3, w = Omega - probe * speed;
    Complex kr;
    coupling_->condense(&probe, &w, 1, &kr, nullptr);
    const Real ei = rail.bending_stiffness;
    Real beta = std::max({std::pow(std::abs(kr) / ei, 0.25), std::pow(mass * Omega * Omega / ei, 0.25),
                          speed * std::sqrt(mass / ei)});
    if (!(beta > 1e-3) || !std::isfinite(beta)) beta = std::isfinite(beta) ? 1e-3 : 1.0;
    return beta;
  }

  /// @brief w_R(xi_i) [m/N] per unit rail load at n points.
  /// @param Omega load angular frequency [rad/s] >= 0; @param speed c [m/s] >= 0
  /// @param xi moving coordinates [m]; @param values out, n; @param errors out, n (nullable): the
  /// report's error() at every point, an absolute bound [m/N]
  IntegrationReport rail_receptance(Real Omega, Real speed, const Real* xi, std::size_t n, Complex* values, Real* errors,
                                    const IntegrationOptions& options = {}) const {
    return points(rail_integrand(Omega, speed), Omega, speed, xi, n, values, errors, options);
  }

  /// @brief w_G(xi_i, y) [m/N] per unit rail load at n points and one lateral offset y [m].
  IntegrationReport ground_receptance(Real Omega, Real speed, Real y, const Real* xi, std::size_t n, Complex* values,
                                      Real* errors, const IntegrationOptions& options = {}) const {
    detail::check_finite(y, "y [m]", false);
    return points(ground_integrand(Omega, speed, y), Omega, speed, xi, n, values, errors, options);
  }

  /// @brief w_R on the FFT grid for |xi| <= half_length [m], spacing <= max_spacing [m].
  ResponseLine rail_line(Real Omega, Real speed, Real half_length, Real max_spacing,
                         const IntegrationOptions& options = {}) const {
    return line(rail_integrand(Omega, speed), Omega, speed, half_length, max_spacing, options);
  }

  /// @brief w_G(., y) on the FFT grid for |xi| <= half_length [m], spacing <= max_spacing [m].
  ResponseLine ground_line(Real Omega, Real speed, Real y, Real half_length, Real max_spacing,
                           const IntegrationOptions& options = {}) const {
    detail::check_finite(y, "y [m]", false);
    return line(ground_integrand(Omega, speed, y), Omega, speed, half_length, max_spacing, options);
  }

 private:
  // K_R(beta, Omega - beta c): the denominator of both integrands, whose zeros are their poles.
  Integrand denominator(Real Omega, Real speed) const {
    return [this, Omega, speed](const Real* beta, std::size_t n, Complex* out) {
      std::vector<Real> omega(n);
      for (std::size_t i = 0; i < n; ++i) omega[i] = Omega - beta[i] * speed;
      coupling_->condense(beta, omega.data(), n, out, nullptr);
    };
  }

  Integrand rail_integrand(Real Omega, Real speed) const {
    return [K = denominator(Omega, speed)](const Real* beta, std::size_t n, Complex* out) {
      K(beta, n, out);
      for (std::size_t i = 0; i < n; ++i) out[i] = railvib::detail::reciprocal(out[i]);
    };
  }

  Integrand ground_integrand(Real Omega, Real speed, Real y) const {
    return [this, Omega, speed, y](const Real* beta, std::size_t n, Complex* out) {
      std::vector<Real> omega(n);
      for (std::size_t i = 0; i < n; ++i) omega[i] = Omega - beta[i] * speed;
      coupling_->ground_displacement(beta, omega.data(), n, y, out);
    };
  }

  static void check_load(Real Omega, Real speed, const IntegrationOptions& options) {
    detail::check_finite(Omega, "Omega [rad/s]", true);
    detail::check_finite(speed, "speed [m/s]", true);
    if (!(options.tolerance > 0.0 && std::isfinite(options.tolerance)))
      throw std::invalid_argument("tolerance must be finite and > 0");
    if (options.grid && !(options.grid->step > 0.0 && std::isfinite(options.grid->step) && detail::valid_size(options.grid->size)))
      throw std::invalid_argument("grid step [rad/m] must be > 0 and grid size a power of two >= 16");
  }

  // The jump correction needs a jump (hysteretic damping, c > 0) with one-sided derivatives. At
  // Omega = 0 the jump is at beta = 0, and over a ground without static settlement the
  // integrand is log-singular there too: no one-sided derivative exists, the log correction
  // applies instead, and the jump in the regular part leaves O(h^2) (measured by the estimate).
  detail::Features features(Real Omega, Real speed) const {
    detail::Features f;
    f.beta_jump = speed > 0.0 ? Omega / speed : 0.0;
    f.log_singular = log_singular_ && Omega == 0.0;
    f.jump = hysteretic_ && speed > 0.0 && !f.log_singular;
    return f;
  }

  // First grid: range 8 beta_s (the integrand is down ~8^4 there); half the coarse rule's alias
  // period, pi/(2h), reaching beyond the farthest distance by 8 characteristic wavelengths
  // (16 pi/beta_s). Damping is not guessed: the step halvings measure the decay it sets.
  WavenumberGrid first_grid(Real Omega, Real speed, Real distance, Real min_range) const {
    const Real beta_s = characteristic_wavenumber(Omega, speed);
    const Real range = std::max(8.0 * beta_s, min_range);
    const Real step = pi / (2.0 * (distance + 16.0 * pi / beta_s));
    return WavenumberGrid{step, detail::power_of_two_at_least(2.0 * range / step)};
  }

  IntegrationReport points(const Integrand& F, Real Omega, Real speed, const Real* xi, std::size_t n, Complex* values,
                           Real* errors, const IntegrationOptions& options) const {
    check_load(Omega, speed, options);
    std::vector<Real> at(n + 1, 0.0);  // at[0] = 0: the response under the load sets the scale
    Real distance = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      detail::check_finite(xi[i], "xi [m]", false);
      at[i + 1] = xi[i];
      distance = std::max(distance, std::abs(xi[i]));
    }
    const detail::Features feat = features(Omega, speed);
    std::vector<Complex> w;
    IntegrationReport report;
    if (options.grid || !options.two_level || !two_level(F, Omega, speed, feat, at, distance, options, w, report)) {
      const WavenumberGrid start = options.grid ? *options.grid : first_grid(Omega, speed, distance, 0.0);
      report = rule_at(F, Omega, speed, feat, start, !options.grid, options, at, w, 0.0);
    }
    // One absolute bound for all points: pointwise |w_h - w_2h| can be small by coincidence at
    // a point far from the load (convergence not yet monotone there), the maximum over the
    // points (which include the load's own, xi = 0) is not.
    for (std::size_t i = 0; i < n; ++i) {
      values[i] = w[i + 1];
      if (errors) errors[i] = report.error();
    }
    return report;
  }

  // What rule_at hands its fine rule and tail to whenever it forms the values everywhere.
  using FineRule = std::function<void(const detail::Rule&, const detail::TailFit&)>;

  // One rule (the plain one, or a part of the two-level one) at the points `at` (at[0] = 0:
  // the response under the load is in the scale), its values in wf; the targets relative to
  // max(scale, scale_floor), the tail's to range_tolerance (0: the tolerance; `integrate`);
  // `watch` (if given) sees the fine rule each time the values are formed everywhere, the
  // last time on the rule of the result.
  IntegrationReport rule_at(const Integrand& F, Real Omega, Real speed, const detail::Features& feat,
                            WavenumberGrid start, bool adapt, const IntegrationOptions& options,
                            const std::vector<Real>& at, std::vector<Complex>& wf, Real scale_floor,
                            const FineRule& watch = nullptr, Real range_tolerance = 0.0) const {
    const std::size_t n = at.size() - 1;
    wf.resize(n + 1);
    std::vector<Complex> wc(n + 1);
    std::vector<Real> range(n + 1), unused(n + 1);
    // The estimate |w_h - w_2h| looks at up to `probes` outputs: xi = 0 (which sets the scale)
    // and points spread over the sorted |xi| (the largest included, where the aliases of the
    // coarse rule and so the estimate grow). While adapting, both rules are summed there
    // only; before the loop stops the fine rule is summed at every output (the values), the
    // coarse rule again at the probes: for a 10-coach train (171 distances) that halves the
    // direct sums. The probes are always summed directly (`add_sums` keeps the transform for
    // hundreds of outputs), so the step error, and the grid it chooses, is the same whichever
    // way the values at every output are summed.
    constexpr std::size_t probes = 24;
    std::vector<Real> subset;
    if (n + 1 > probes) {
      std::vector<Real> sorted(at.begin() + 1, at.end());
      std::sort(sorted.begin(), sorted.end(), [](Real a, Real b) { return std::abs(a) < std::abs(b); });
      subset.push_back(0.0);
      for (std::size_t k = 1; k < probes; ++k) subset.push_back(sorted[(k * (sorted.size() - 1)) / (probes - 1)]);
    }
    std::vector<Complex> probe_fine;
    std::vector<Real> probe_range;
    auto measure = [&](detail::Rule& fine, detail::Rule& coarse, bool all) {
      detail::Measured m{0.0, 0.0, 0.0};
      if (all && watch) watch(fine, detail::fit_tail(fine, feat));
      if (subset.empty()) {  // few outputs: both rules at all of them
        detail::point_values(fine, detail::fit_tail(fine, feat), at.data(), n + 1, wf.data(), range.data());
        detail::point_values(coarse, detail::fit_tail(coarse, feat), at.data(), n + 1, wc.data(), unused.data());
        for (std::size_t i = 0; i <= n; ++i) {
          m.scale = std::max(m.scale, std::abs(wf[i]));
          m.step_error = std::max(m.step_error, std::abs(wf[i] - wc[i]));
          m.range_error = std::max(m.range_error, range[i]);
        }
        return m;
      }
      const std::size_t k = subset.size();
      probe_fine.resize(k);
      probe_range.resize(k);
      const detail::TailFit tail = detail::fit_tail(fine, feat);
      detail::point_values(fine, tail, subset.data(), k, probe_fine.data(), probe_range.data());
      detail::point_values(coarse, detail::fit_tail(coarse, feat), subset.data(), k, wc.data(), unused.data());
      for (std::size_t i = 0; i < k; ++i) {
        m.scale = std::max(m.scale, std::abs(probe_fine[i]));
        m.step_error = std::max(m.step_error, std::abs(probe_fine[i] - wc[i]));
        m.range_error = std::max(m.range_error, probe_range[i]);
      }
      if (all) {  // the values everywhere, and their scale and tail error
        detail::point_values(fine, tail, at.data(), n + 1, wf.data(), range.data());
        for (std::size_t i = 0; i <= n; ++i) {
          m.scale = std::max(m.scale, std::abs(wf[i]));
          m.range_error = std::max(m.range_error, range[i]);
        }
      }
      return m;
    };
    return detail::integrate(F, denominator(Omega, speed), feat, start, adapt, options, measure, scale_floor,
                             range_tolerance);
  }

  // The two-level rule for points far apart (the file's header). True with w and report
  // filled, or false: the points are too close together for it to pay (the farthest within
  // 8 first reaches), the jump at Omega/c lies too far out (Omega/c > 1.67 beta_s: the inner
  // part would reach past 5.3 beta_s, 2/3 of the plain rule's first range, and its outer
  // part 4 times further for a clean tail: no saving), or the outer part still reaches past a
  // quarter of the farthest point; the caller then uses the plain rule.
  //
  // The taper runs from 2 beta_s (beta_s the characteristic wavenumber), or from Omega/c +
  // beta_s if that is further out, to twice that. Below it lie the waves that travel along
  // the track, the reason for the fine step; beyond it K_R is dominated by the rail's bending
  // and the outer part's transform is short-ranged. The jump at Omega/c stays inside the
  // inner part: in the outer one its |xi|^-1 transform would carry the reach out to the
  // farthest point. (A taper half as wide reached further: at tolerance 1e-6 the 10-coach
  // distances then kept the plain rule almost everywhere.) The first reach is 4 pi/beta_s;
  // the reach doubles while the cut is above 2.5 % of the tolerance.
  //
  // The budget, against the plain rule's tolerance/2 for each kind of error, all relative to
  // the inner part's scale: the step error, the inner part's at 0.4 x tolerance and the outer
  // part's at 0.05; the tail error, which the outer part alone has (the inner part is zero
  // beyond its range), at 0.45, and twice the measured cut (at most 0.05) added to it. At
  // most tolerance/2 each in all. (With the tail at 0.05 like the outer step, the outer range
  // doubled past the plain rule's, to |beta| ~ 90 rad/m at 83 m/s and 38 Hz: frequencies
  // beyond the k_G table's, exact and 20x slower.)
  bool two_level(const Integrand& F, Real Omega, Real speed, const detail::Features& feat, const std::vector<Real>& at,
                 Real distance, const IntegrationOptions& options, std::vector<Complex>& w,
                 IntegrationReport& report) const {
    const Real beta_s = characteristic_wavenumber(Omega, speed);
    const Real first_reach = 4.0 * pi / beta_s;
    if (distance < 8.0 * first_reach) return false;
    const Real taper_start = std::max(2.0 * beta_s, feat.jump ? feat.beta_jump + beta_s : 0.0);
    if (1.5 * taper_start > 4.0 * beta_s) return false;
    // the inner part: the plain rule's first step, its range the taper's end rounded up to a
    // multiple of 8 steps (its size a multiple of 16, so that the coarse rule's stays even;
    // no FFT is taken of it), the taper ending there (no sums over zeros). A power of two,
    // and the taper stretched to it, took the end up to 2x further out, and with it the
    // outer part's range (up to 4x the end, below) past the k_G table's frequencies at 83 m/s.
    const Real step = first_grid(Omega, speed, distance, 0.0).step;
    const WavenumberGrid inner_grid{step, 16 * static_cast<std::size_t>(std::ceil(2.0 * 2.0 * taper_start / (16.0 * step)))};
    const detail::Taper taper{taper_start, inner_grid.range()};
    detail::Features compact = feat;
    compact.compact = true;
    IntegrationOptions part = options;
    part.tolerance = 0.8 * options.tolerance;
    const IntegrationReport inner =
        rule_at(detail::tapered(F, taper, true), Omega, speed, compact, inner_grid, true, part, at, w, 0.0);
    part.tolerance = 0.1 * options.tolerance;
    std::vector<Real> near;
    std::vector<std::size_t> which;
    std::vector<Complex> v;
    Eigen::FFT<Real> fft;
    std::vector<Complex> line;
    std::vector<Real> line_range;
    for (Real reach = first_reach; 4.0 * reach <= distance; reach *= 2.0) {
      near.assign(1, 0.0);
      which.clear();
      for (std::size_t i = 1; i < at.size(); ++i)
        if (std::abs(at[i]) <= reach) {
          near.push_back(at[i]);
          which.push_back(i);
        }
      // the cut: the largest |outer part| for reach <= |xi| <= 2 reach, on the FFT line of the
      // outer rule (spacing pi/B <= pi/(2 x the taper's end): ~4 points per period of the
      // fastest beat between the taper's waves; measured, they beat by 5x within a metre)
      Real cut = 0.0;
      // (the line without its tail, which is added where it is looked at only: most of the
      // line is beyond the window, and the tail is the costliest part of a line point)
      const FineRule measure_cut = [&](const detail::Rule& fine, const detail::TailFit& tail) {
        detail::TailFit no_tail = tail;
        for (auto& side : no_tail.side) side.amplitude = Complex(0.0);
        no_tail.decaying = true;
        detail::fft_line(fine, no_tail, fft, line, line_range);
        const Real dxi = 2.0 * pi / (static_cast<Real>(fine.size) * fine.step);
        cut = 0.0;
        for (std::size_t m = 0; m < fine.size; ++m) {
          const Real x = (static_cast<Real>(m) - 0.5 * static_cast<Real>(fine.size)) * dxi;
          Real unused = 0.0;
          if (std::abs(x) >= reach && std::abs(x) <= 2.0 * reach)
            cut = std::max(cut, std::abs(line[m] + detail::tail_value(tail, x, unused)));
        }
      };
      // the outer part's first grid as first_grid's for points out to 2 x the reach, with
      // the taper's start for beta_s, over 2 x the taper's end at least; the adaptation
      // doubles that where the tail fit's octave before the last (B/4 to B/2) is not yet
      // clear of the taper
      const Real outer_step = pi / (2.0 * (2.0 * reach + 16.0 * pi / taper.start));
      const WavenumberGrid outer_grid{
          outer_step, detail::power_of_two_at_least(2.0 * std::max(8.0 * beta_s, 2.0 * taper.end) / outer_step)};
      const IntegrationReport outer = rule_at(detail::tapered(F, taper, false), Omega, speed, feat, outer_grid, true,
                                              part, near, v, inner.scale, measure_cut, 0.9 * options.tolerance);
      if (cut > 0.025 * options.tolerance * inner.scale) continue;
      w[0] += v[0];
      for (std::size_t k = 0; k < which.size(); ++k) w[which[k]] += v[k + 1];
      report = inner;
      report.outer = outer.grid;
      report.reach = reach;
      report.scale = 0.0;
      for (const Complex& x : w) report.scale = std::max(report.scale, std::abs(x));
      report.step_error = inner.step_error + outer.step_error;
      report.range_error = inner.range_error + outer.range_error + 2.0 * cut;
      const Real target = 0.5 * options.tolerance * report.scale;
      report.converged = inner.converged && outer.converged && report.step_error <= target && report.range_error <= target;
      return true;
    }
    return false;
  }

  ResponseLine line(const Integrand& F, Real Omega, Real speed, Real half_length, Real max_spacing,
                    const IntegrationOptions& options) const {
    check_load(Omega, speed, options);
    if (!(half_length > 0.0 && std::isfinite(half_length))) throw std::invalid_argument("half_length [m] must be > 0");
    if (!(max_spacing > 0.0 && std::isfinite(max_spacing))) throw std::invalid_argument("max_spacing [m] must be > 0");
    // Output spacing 2pi/(N h) = pi/B: the range must reach pi/max_spacing.
    const WavenumberGrid start =
        options.grid ? *options.grid : first_grid(Omega, speed, half_length, pi / max_spacing);
    const detail::Features feat = features(Omega, speed);
    Eigen::FFT<Real> fft;
    std::vector<Complex> lf, lc;
    std::vector<Real> rf, rc;
    ResponseLine out;
    auto measure = [&](const detail::Rule& fine, const detail::Rule& coarse, bool /*all: a line is one FFT*/) {
      detail::fft_line(fine, detail::fit_tail(fine, feat), fft, lf, rf);
      detail::fft_line(coarse, detail::fit_tail(coarse, feat), fft, lc, rc);
      // Both grids have spacing 2pi/(N h); the coarse one (N/2 points) is the middle half.
      const std::size_t n = fine.size, quarter = n / 4;
      const Real dxi = 2.0 * pi / (static_cast<Real>(n) * fine.step);
      out.xi.clear();
      out.values.clear();
      out.errors.clear();
      detail::Measured m{0.0, 0.0, 0.0};
      for (std::size_t k = quarter; k < n - quarter; ++k) {
        const Real x = (static_cast<Real>(k) - 0.5 * static_cast<Real>(n)) * dxi;
        if (std::abs(x) > half_length) continue;
        const Real d = std::abs(lf[k] - lc[k - quarter]);
        out.xi.push_back(x);
        out.values.push_back(lf[k]);

        m.scale = std::max(m.scale, std::abs(lf[k]));
        m.step_error = std::max(m.step_error, d);
        m.range_error = std::max(m.range_error, rf[k]);
      }
      return m;
    };
    out.report = detail::integrate(F, denominator(Omega, speed), feat, start, !options.grid, options, measure);
    out.errors.assign(out.xi.size(), out.report.error());  // one absolute bound, as for points
    return out;
  }

  std::shared_ptr<const track::TrackGroundCoupling> coupling_;
  bool hysteretic_ = true;
  bool log_singular_ = false;
};

}  // namespace railvib::moving_load
