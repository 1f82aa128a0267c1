#pragma once
/// @file strip_load_integrals.hpp
/// @brief The integrals across the track width (docs/model.md, 'Across the track width';
/// Sheng, Jones & Petyt 1999):
/// H(beta, y, omega) for many beta and several offsets y at one omega, with an error bound,
/// and k_G(beta, omega) = 1 / H(beta, 0, omega).
///
/// The track bears on the ground over |y| <= b with a traction uniform across the width. A
/// line force of 1 N per metre along the track (in the beta domain: 1 N) spread over 2b
/// transforms in y to sinc(gamma b), sinc(u) = sin(u)/u, so the surface displacement at
/// offset y is
///   H(beta, y, omega) = (1/2pi) int G(kappa, omega) sinc(gamma b) exp(i gamma y) d gamma
///                     = (1/pi) int_0^inf G(sqrt(beta^2 + gamma^2), omega) sinc(gamma b) cos(gamma y) d gamma
/// (G is even in gamma). Units: G [m^3/N] times d gamma [1/m] gives H in m^2/N: the
/// (x -> beta)-transformed displacement [m * m] per transformed line force [N/m * m].
/// k_G = 1 / H(beta, 0, omega) is a stiffness per unit length of track, N/m per m = N/m^2.
/// H and k_G are even in beta and in y; H(beta, y, -omega) = conj H(beta, y, omega).
///
/// Method. G comes from one ComplianceTable per omega (compliance_table.hpp). The gamma axis
/// is cut into panels whose ends include the images gamma_j = sqrt(kappa_j^2 - beta^2) of
/// every table edge kappa_j > beta, so that on each panel the integrand is one smooth
/// polynomial of the table composed with kappa(gamma); panels are also graded as beta 2^k
/// towards gamma = 0 (kappa(gamma) is singular at gamma = +-i beta, and for the static ground
/// on a half-space G ~ 1/kappa there), and have end ratio at most 2 beyond gamma = 1/b.
/// On each panel the non-oscillating amplitude a(gamma) is expanded in Legendre polynomials
/// from 16 Gauss points, a ~ sum_n c_n P_n(t), and the oscillating factor is integrated
/// exactly (a Filon-type rule): int_{-1}^{1} P_n(t) exp(i x t) dt = 2 i^n j_n(x), j_n the
/// spherical Bessel functions. So any offset y costs the same and the rule never samples
/// the oscillation. Two forms:
///   gamma < 1/b:  a = G sinc(gamma b), against cos(gamma y);
///   gamma > 1/b:  sinc(gamma b) cos(gamma y) = [sin((b + y) gamma) + sin((b - y) gamma)] / (2 b gamma),
///                 a = G / (2 b gamma) (smooth, decaying like 1/gamma^2), against the two sines.
/// Beyond the table end kappa_T the far-field form G = C / kappa is integrated the same way,
/// on panels [Gamma, 2 Gamma] added as needed. What lies beyond the last panel is bounded by
/// Bonnet's mean-value theorem: there a = C r(gamma) with r = 1 / (2 b gamma kappa) real,
/// positive and decreasing, so |int_Gamma^inf r sin(lambda .)| <= min(int r, 2 r(Gamma) / lambda),
/// for lambda = b + y and |b - y| and the worst offset (int r <= 1 / (2 b Gamma)).
///
/// Many wavenumbers of one frequency (evaluate_many: a prediction's nodes, a group of the
/// exact ground) share what lies beyond Gamma_0 = 3 max(max |beta|, k_d), k_d the end of the
/// table's dense panels: there G(sqrt(beta^2 + gamma^2)) is analytic in u = beta^2 far beyond
/// the batch's range of u, so that part is integrated at 6 Chebyshev nodes in u (and one
/// check point) and interpolated; each wavenumber integrates [0, Gamma_0] only.
///
/// Error control. The error of a panel is estimated from its last two Legendre
/// coefficients: |int (a - p) w| <= 2h max|a - p| ~ 2h (|c_15| + |c_14|) for any |w| <= 1
/// (h the half-length), whatever y; form 2 counts twice (two sines). For smooth amplitudes
/// this overestimates the actual error by orders of magnitude (the rule is of Gauss order
/// at y = 0), which is the price of an estimate that holds for every offset. The panel with
/// the largest estimate is halved (or the tail extended) until
///   sum of panel estimates + tail bound <= max(tolerance min_y |H(beta, y)|, E_table, floor M),
/// i.e. a relative tolerance on every requested offset, floored by the table's own error
/// bound E_table = (1/pi) int err_G(kappa) |sinc(gamma b)| d gamma (which no quadrature can
/// improve on) and by floor M, M = (1/pi) int |a| the magnitude of the integrand and
/// floor = max(1e-12, 1e-4 tolerance): offsets where |H| has decayed below 1e-4 M (80 dB
/// under the near field) get the absolute accuracy 1e-4 tolerance M instead, and nothing is
/// refined below the rounding level of G. The reported error bound is the sum of the three
/// parts and is the same for every offset. The table is built to 1e-3 of the tolerance (at
/// least 1e-12), so its part is normally negligible; at large offsets, where |H| << M, it can
/// be what limits the relative accuracy, and the bound says so.
///
/// Special points. For the static ground on a half-space (omega = 0) G ~ C_0 / kappa as
/// kappa -> 0: at beta = 0 the integrand behaves as 1/gamma and H is infinite (a static line
/// load on a half-space has no finite settlement; k_G(beta -> 0) -> 0 like 1/log). There
/// H = +inf (real) and k_G = 0 are returned without sampling; for beta > 0 the integrand is
/// finite but peaked on the scale gamma ~ beta, which the beta 2^k grading resolves.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "railvib/ground/compliance_table.hpp"
#include "railvib/ground/layered_ground.hpp"
#include "railvib/interrupt.hpp"
#include "railvib/types.hpp"

namespace railvib::ground {

namespace detail {

/// 16-point Gauss-Legendre rule and its Legendre analysis: c_n = sum_i by_node[i][n] a(t_i)
/// are the coefficients of the interpolant sum_n c_n P_n through the 16 nodes. The analysis
/// matrix is stored by node (by columns): c is then a sum of 16 columns (vector
/// multiply-adds), not 16 dot products each ending in a horizontal sum (~15 % of a strip
/// integral's time).
struct GaussLegendre {
  static constexpr int size = 16;
  std::array<Real, size> node{}, weight{};
  alignas(64) Real by_node[size][size]{};
  GaussLegendre() {
    constexpr int n = size;
    for (int i = 0; i < n; ++i) {
      Real x = std::cos(pi * (i + 0.75) / (n + 0.5)), dp = 0.0;
      for (int iteration = 0; iteration < 100; ++iteration) {
        Real p0 = 1.0, p1 = x;
        for (int k = 2; k <= n; ++k) {
          const Real p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (x * p1 - p0) / (x * x - 1.0);
        const Real step = p1 / dp;
        x -= step;
        if (std::abs(step) < 1e-16) break;
      }
      node[i] = x;
      weight[i] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    for (int i = 0; i < n; ++i) {
      Real legendre[n];
      legendre[0] = 1.0;
      legendre[1] = node[i];
      for (int k = 2; k < n; ++k) legendre[k] = ((2 * k - 1) * node[i] * legendre[k - 1] - (k - 1) * legendre[k - 2]) / k;
      for (int k = 0; k < n; ++k) by_node[i][k] = 0.5 * (2 * k + 1) * weight[i] * legendre[k];
    }
  }
};

inline const GaussLegendre& gauss_legendre() {
  static const GaussLegendre rule;
  return rule;
}

/// @brief Spherical Bessel functions j_0(x) .. j_{count-1}(x) for x >= 0 into out.
/// Upward recurrence j_{n+1} = (2n+1)/x j_n - j_{n-1} where it is stable (x > count);
/// otherwise Miller's downward recurrence from well above count, normalised by whichever
/// of j_0 = sin x / x and j_1 = sin x / x^2 - cos x / x is larger (they never vanish together);
/// for x < 1e-4 the two-term series x^n / (2n+1)!! (1 - x^2 / (2 (2n+3))).
inline void spherical_bessel_j(Real x, int count, Real* out) {
  if (x < 1e-4) {
    Real power = 1.0;  // x^n / (2n+1)!!
    for (int n = 0; n < count; ++n) {
      out[n] = power * (1.0 - x * x / (2.0 * (2 * n + 3)));
      power *= x / (2 * n + 3);
    }
    return;
  }
  const Real s = std::sin(x), c = std::cos(x);
  const Real j0 = s / x, j1 = s / (x * x) - c / x;
  if (x > count) {
    out[0] = j0;
    if (count > 1) out[1] = j1;
    const Real inverse = 1.0 / x;
    for (int n = 1; n + 1 < count; ++n) out[n + 1] = (2 * n + 1) * inverse * out[n] - out[n - 1];
    return;
  }
  const int top = count + 24 + static_cast<int>(x);
  const Real inverse = 1.0 / x;
  Real next = 0.0, current = 1e-280;
  for (int n = top; n > 0; --n) {
    const Real previous = (2 * n + 1) * inverse * current - next;  // j_{n-1}
    next = current;
    current = previous;
    if (n - 1 < count) out[n - 1] = current;
    if (std::abs(current) > 1e250) {  // rescale everything kept so far
      next *= 1e-250;
      current *= 1e-250;
      for (int k = std::max(n - 1, 0); k < count; ++k) out[k] *= 1e-250;
    }
  }
  const Real scale = std::abs(j0) >= std::abs(j1) ? j0 / out[0] : j1 / out[1];
  for (int n = 0; n < count; ++n) out[n] *= scale;
}

/// Miller's recurrence for j_0 .. j_15 on `lanes` points x[index[l]] (1e-4 <= x <= 16) in
/// lockstep, normalised by the sum rule (spherical_bessel_j16 says why it is safe).
template <std::size_t lanes>
inline void miller_chunk_16(const Real* x, const std::size_t* index, std::size_t used, Real* out) {
  constexpr int count = 16;
  // Each lane starts at its own 16 + 8 + x (held at the seed until then), so that a value
  // depends on its x alone, not on the points it shares a chunk with.
  Real inverse[lanes], current[lanes], next[lanes], norm[lanes], value[count][lanes];
  int start[lanes], top = 0;
  for (std::size_t l = 0; l < lanes; ++l) {
    const Real xl = x[index[std::min(l, used - 1)]];
    start[l] = count + 8 + static_cast<int>(xl);
    top = std::max(top, start[l]);
    inverse[l] = 1.0 / xl;
    current[l] = 1e-150;
    next[l] = 0.0;
    norm[l] = 0.0;
  }
  for (int n = top; n > 0; --n) {
    const Real factor = 2 * n + 1;
    for (std::size_t l = 0; l < lanes; ++l) {
      const bool running = n <= start[l];
      norm[l] += running ? factor * current[l] * current[l] : 0.0;  // (2n+1) j_n^2 at n
      const Real previous = factor * inverse[l] * current[l] - next[l];  // j_{n-1}
      next[l] = running ? current[l] : 0.0;
      current[l] = running ? previous : current[l];
    }
    if (n - 1 < count)
      for (std::size_t l = 0; l < lanes; ++l) value[n - 1][l] = current[l];
  }
  for (std::size_t l = 0; l < used; ++l) {
    const Real scale = 1.0 / std::sqrt(norm[l] + current[l] * current[l]);  // + j_0^2
    Real* o = out + count * index[l];
    for (int n = 0; n < count; ++n) o[n] = value[n][l] * scale;
  }
}

/// @brief j_0 .. j_15 at several points x_k >= 0 at once: out[16 k + n] = j_n(x_k).
/// The same three regimes as spherical_bessel_j (count 16), but Miller's recurrence runs on
/// all its points in lockstep (independent chains: the processor overlaps them, where one
/// chain waits on its own latency), starts at 16 + 8 + x rather than 16 + 24 + x (for x in
/// [1e-4, 16] the values agree with the longer start to 3e-16 absolute; |j_n| <= 1), and is
/// normalised without a sine or cosine by the sum rule sum_n (2n+1) j_n(x)^2 = 1, the
/// recurrence's positive seed fixing the sign (j_n(x) > 0 for n > x, as at the start).
/// With the seed 1e-150 nothing overflows or underflows there: the values grow by at most
/// ~1e128 (x = 1e-4, down from n = 24) and by at least ~1e10 (x = 16, from n = 40).
/// x > 16 takes the upward recurrence from j_0, j_1, with sin x and cos x from `sine` and
/// `cosine` (the caller has them by angle addition); x < 1e-4 the two-term series.
/// scratch: reused between calls (no allocation once grown).
inline void spherical_bessel_j16(const Real* x, const Real* sine, const Real* cosine, std::size_t nx, Real* out,
                                 std::vector<std::size_t>& scratch) {
  constexpr int count = 16;
  scratch.clear();
  for (std::size_t k = 0; k < nx; ++k) {
    Real* o = out + count * k;
    if (x[k] < 1e-4) {
      spherical_bessel_j(x[k], count, o);
    } else if (x[k] > count) {
      const Real inverse = 1.0 / x[k];
      o[0] = sine[k] * inverse;
      o[1] = (o[0] - cosine[k]) * inverse;
      for (int n = 1; n + 1 < count; ++n) o[n + 1] = (2 * n + 1) * inverse * o[n] - o[n - 1];
    } else {
      scratch.push_back(k);
    }
  }
  // Miller's points in chunks of 8, 4, 2 or 1 lanes (no idle lanes beyond one chunk's
  // rounding: a lone point, as on the centreline, runs one chain, not eight)
  for (std::size_t start = 0; start < scratch.size();) {
    const std::size_t left = scratch.size() - start;
    const std::size_t used = left >= 8 ? 8 : left >= 4 ? 4 : left >= 2 ? 2 : 1;
    if (used == 8) miller_chunk_16<8>(x, &scratch[start], used, out);
    else if (used == 4) miller_chunk_16<4>(x, &scratch[start], used, out);
    else if (used == 2) miller_chunk_16<2>(x, &scratch[start], used, out);
    else miller_chunk_16<1>(x, &scratch[start], used, out);
    start += used;
  }
}

/// sin(u)/u, exact near 0.
inline Real sinc(Real u) {
  if (std::abs(u) < 1e-4) return 1.0 - u * u / 6.0;
  return std::sin(u) / u;
}

}  // namespace detail

/// @brief What one evaluation at one beta did.
struct StripLoadReport {
  Real error = 0.0;         ///< bound on |H - H_exact| [m^2/N], the same for every offset
  std::size_t panels = 0;   ///< gamma panels used
  bool converged = true;    ///< false if the panel limit stopped the refinement
};

/// @brief H(beta, y, omega) and k_G(beta, omega) of a layered ground at one omega.
///
/// Thread-safe: evaluate() is const and allocates its own scratch. The ground is copied.
class StripLoadIntegrals {
 public:
  /// Panels per beta beyond which the refinement stops (reported as not converged).
  static constexpr std::size_t max_panels = 20000;

  /// @param ground the layered ground (copied)
  /// @param omega angular frequency [rad/s], any sign, finite
  /// @param half_width b [m], > 0: the track bears on |y| <= b (paper's contact width = 2b)
  /// @param tolerance relative accuracy sought for every H(beta, y), in (0, 0.1]; below ~1e-11
  /// the rounding of G sets the floor and the returned bound says what was reached
  /// @throws std::invalid_argument naming the offending parameter
  StripLoadIntegrals(LayeredGround ground, Real omega, Real half_width, Real tolerance)
      : ground_(std::move(ground)),
        omega_(checked_(omega, "omega [rad/s]")),
        half_width_(checked_half_width_(half_width)),
        tolerance_(checked_tolerance_(tolerance)),
        table_(ground_, std::abs(omega), table_tolerance(tolerance_)) {}

  /// @brief The same integrals with their kappa-table given: one built before for this ground
  /// at |omega| (ComplianceTable::Content, kept on disk), so that nothing of G is computed.
  /// @throws std::invalid_argument as above, or if the table is not one of |omega| built to
  /// this tolerance (the caller vouches for the ground: railvib.ground.table_cache keys its
  /// files by it)
  StripLoadIntegrals(LayeredGround ground, Real omega, Real half_width, Real tolerance, ComplianceTable table)
      : ground_(std::move(ground)),
        omega_(checked_(omega, "omega [rad/s]")),
        half_width_(checked_half_width_(half_width)),
        tolerance_(checked_tolerance_(tolerance)),
        table_(std::move(table)) {
    if (table_.omega() != std::abs(omega_) || table_.tolerance() != table_tolerance(tolerance_))
      throw std::invalid_argument("the kappa-table given is not one of |omega| = " + std::to_string(std::abs(omega_)) +
                                  " rad/s at this tolerance");
  }

  /// The kappa-table's relative accuracy for integrals to `tolerance`: a thousandth of it,
  /// within [1e-12, 1e-2].
  static Real table_tolerance(Real tolerance) { return std::max(1e-12, std::min(1e-2, 1e-3 * tolerance)); }

  Real omega() const { return omega_; }
  Real half_width() const { return half_width_; }
  Real tolerance() const { return tolerance_; }
  /// The kappa-table of G at |omega| (conjugated for omega < 0).
  const ComplianceTable& table() const { return table_; }

  /// @brief True at beta = 0 for the static ground on a half-space: H = inf, k_G = 0.
  bool is_singular(Real beta) const { return table_.scaled() && beta == 0.0; }

  /// @brief H(beta, offsets[j], omega) [m^2/N] into H[j], j < n_offsets.
  /// @param beta wavenumber along the track [rad/m], finite (H is even in beta)
  /// @param offsets distances from the track centre line [m], finite (H is even in y)
  /// @return the error bound and the work done
  StripLoadReport evaluate(Real beta, const Real* offsets, std::size_t n_offsets, Complex* H) const {
    checked_(beta, "beta [rad/m]");
    std::vector<Real> y(n_offsets);
    for (std::size_t j = 0; j < n_offsets; ++j) y[j] = std::abs(checked_(offsets[j], "y [m]"));
    beta = std::abs(beta);
    StripLoadReport report;
    if (is_singular(beta)) {
      for (std::size_t j = 0; j < n_offsets; ++j) H[j] = Complex(std::numeric_limits<Real>::infinity(), 0.0);
      return report;
    }
    if (n_offsets == 0) return report;
    Work work;
    report = integrate_(work, beta, y, Tail{});
    finish_(work, H);
    report.error = work.error;
    return report;
  }

  /// Batches from this size on share the integral beyond Gamma_0 (evaluate_many).
  static constexpr std::size_t shared_tail_batch = 12;
  /// Chebyshev nodes in u = beta^2 of the shared tail (with one check point: 7 tail integrals
  /// for the batch, so batches from 12 wavenumbers on gain).
  static constexpr int tail_nodes = 6;

  /// @brief H(beta[i], offsets[j], omega) into H[i * n_offsets + j] for nb wavenumbers, with
  /// reports[i] (if not null); as evaluate() for each, but batches of shared_tail_batch or more
  /// share the part of the integral beyond
  ///   Gamma_0 = 3 max(max |beta|, k_d),
  /// k_d the table's dense_end() (every pole and branch point of G lies below it). There
  /// kappa^2 = u + gamma^2 with u = beta^2 keeps G(kappa) away from its singularities, which
  /// sit at u = kappa_p^2 - gamma^2, beyond -8 max(u) for gamma >= Gamma_0: the tail
  ///   T(u, y) = (1/pi) int_Gamma_0^inf G(sqrt(u + gamma^2)) sinc(gamma b) cos(gamma y) d gamma
  /// is analytic in u on an ellipse about [0, max u] of parameter rho >= 17 + sqrt(17^2 - 1)
  /// ~ 34, and the 6-point Chebyshev interpolant in u misses it by ~34^-6 ~ 1e-9 relative. T is
  /// integrated as evaluate() does (tolerance on |T| itself) at the 6 nodes and at one check
  /// point; the miss there, with the nodes' own bounds, is the shared part of every bound. Each
  /// wavenumber then integrates [0, Gamma_0] only, to tolerance against |head + T|, the
  /// shared error counted in its floor: the ratio-2 panels of the table beyond Gamma_0 (about
  /// a third of a wavenumber's panels in a prediction) are integrated 7 times instead of nb.
  void evaluate_many(const Real* beta, std::size_t nb, const Real* offsets, std::size_t n_offsets, Complex* H,
                     StripLoadReport* reports = nullptr) const {
    std::vector<Real> y(n_offsets);
    for (std::size_t j = 0; j < n_offsets; ++j) y[j] = std::abs(checked_(offsets[j], "y [m]"));
    Real largest = 0.0;
    for (std::size_t i = 0; i < nb; ++i) largest = std::max(largest, std::abs(checked_(beta[i], "beta [rad/m]")));
    if (nb < shared_tail_batch || n_offsets == 0) {
      for (std::size_t i = 0; i < nb; ++i) {
        check_interrupt();  // one strip integral per wavenumber
        const StripLoadReport r = evaluate(beta[i], offsets, n_offsets, H + i * n_offsets);
        if (reports) reports[i] = r;
      }
      return;
    }
    evaluate_with(tail_beyond(largest, offsets, n_offsets), beta, nb, offsets, n_offsets, H, reports);
  }

  /// @brief The part of the integral beyond `start` = Gamma_0, shared by the wavenumbers up
  /// to beta_max at the offsets it was made for (tail_beyond): its error bound, the magnitude
  /// of its integrand and the Chebyshev data it is interpolated from in u = beta^2.
  /// start = 0: none.
  struct Tail {
    Real start = 0.0, error = 0.0, magnitude = 0.0, beta_max = 0.0;
    std::vector<Real> offsets;      // |y| it was integrated for
    Real u_max = 0.0;
    std::vector<Real> nodes;        // u_k
    std::vector<Real> weights;      // the barycentric weights (-1)^k sin((2k + 1) pi / 2n)
    std::vector<Complex> samples;   // T(u_k, y_j) at k * n_offsets + j
    std::vector<Complex> at(Real u, std::size_t ny) const {
      // barycentric formula for the Chebyshev points of the first kind, weights
      // (-1)^k sin((2k + 1) pi / 2n)
      std::vector<Complex> out(ny, Complex(0.0));
      const int n = static_cast<int>(nodes.size());
      Real denominator = 0.0;
      for (int k = 0; k < n; ++k) {
        const Real d = u - nodes[k];
        const Real wk = weights[k];
        if (d == 0.0) {
          for (std::size_t j = 0; j < ny; ++j) out[j] = samples[k * ny + j];
          return out;
        }
        const Real q = wk / d;
        denominator += q;
        for (std::size_t j = 0; j < ny; ++j) out[j] += q * samples[k * ny + j];
      }
      for (std::size_t j = 0; j < ny; ++j) out[j] /= denominator;
      return out;
    }
  };


  /// @brief The tail beyond Gamma_0 = 3 max(beta_max, k_d) for wavenumbers |beta| <=
  /// beta_max at these offsets (evaluate_many's; a caller that evaluates one frequency in
  /// several batches, as the k_G table's rows, keeps it for them all: the values do not then
  /// depend on how the batches fell).
  Tail tail_beyond(Real beta_max, const Real* offsets, std::size_t n_offsets) const {
    std::vector<Real> y(n_offsets);
    for (std::size_t j = 0; j < n_offsets; ++j) y[j] = std::abs(checked_(offsets[j], "y [m]"));
    if (!(beta_max >= 0.0) || !std::isfinite(beta_max)) throw std::invalid_argument("beta_max [rad/m] must be finite and >= 0");
    return shared_tail_(beta_max, y);
  }

  /// @brief As evaluate_many, with a tail made by tail_beyond() for these offsets and for
  /// wavenumbers up to at least max |beta|.
  /// @throws std::invalid_argument if the tail does not cover them
  void evaluate_with(const Tail& tail, const Real* beta, std::size_t nb, const Real* offsets, std::size_t n_offsets,
                     Complex* H, StripLoadReport* reports = nullptr) const {
    std::vector<Real> y(n_offsets);
    for (std::size_t j = 0; j < n_offsets; ++j) y[j] = std::abs(checked_(offsets[j], "y [m]"));
    if (y != tail.offsets) throw std::invalid_argument("the tail was made for other offsets");
    Work work;
    for (std::size_t i = 0; i < nb; ++i) {
      check_interrupt();  // one head integral per wavenumber
      const Real b = std::abs(checked_(beta[i], "beta [rad/m]"));
      if (b > tail.beta_max) throw std::invalid_argument("beta beyond the tail's beta_max");
      StripLoadReport r;
      if (is_singular(b)) {
        for (std::size_t j = 0; j < n_offsets; ++j)
          H[i * n_offsets + j] = Complex(std::numeric_limits<Real>::infinity(), 0.0);
      } else {
        work.shared_values = tail.at(b * b, n_offsets);
        r = integrate_(work, b, y, tail);
        finish_(work, H + i * n_offsets, &work.shared_values);
        r.error = work.error;
      }
      if (reports) reports[i] = r;
    }
  }

  /// @brief k_G(beta, omega) = 1 / H(beta, 0, omega) [N/m^2]; 0 at the singular point.
  /// @param error if not null, receives a bound on |k_G - k_G exact| [N/m^2]
  Complex stiffness(Real beta, Real* error = nullptr) const {
    const Real zero = 0.0;
    Complex h;
    const StripLoadReport r = evaluate(beta, &zero, 1, &h);
    if (std::isinf(h.real())) {
      if (error) *error = 0.0;
      return Complex(0.0, 0.0);
    }
    if (error) *error = r.error / std::max(std::abs(h) * (std::abs(h) - r.error), std::numeric_limits<Real>::min());
    return 1.0 / h;
  }

 private:
  struct Panel {
    Real lo, hi;
    std::ptrdiff_t source;  // table panel, or -1 for the far-field form C / kappa
    bool sinc_form;         // form 1 (a = G sinc, cos weight) or form 2 (a = G / (2 b gamma), sines)
    Real error = 0.0, table_error = 0.0, magnitude = 0.0;
  };

  // A panel between add_panels_'s two parts: where it is stored, its first Bessel argument in
  // the batch's and its coefficients c_n times 2 (-1)^floor(n/2) (the moments' signs).
  struct PendingPanel {
    std::size_t slot, first_lane;
    std::array<Complex, detail::GaussLegendre::size> signed_c;
  };

  struct Work {
    Real beta = 0.0;
    std::vector<Real> y;
    std::vector<Panel> panels;
    std::vector<Complex> contributions;  // panels.size() x y.size()
    Real tail_start = 0.0, tail_bound = 0.0;
    Real y_max = 0.0;
    Real lower = 0.0, upper = std::numeric_limits<Real>::infinity();  // the gamma range integrated
    const Tail* shared = nullptr;  // the shared tail beyond upper, if any
    std::vector<Complex> shared_values;  // its values at this wavenumber
    Real error = 0.0, magnitude = 0.0;  // of the final panels (finish_)
    // scratch of add_panels_ (kept between panels: no allocation per panel)
    std::vector<Real> x, sine, cosine, j;
    std::vector<std::size_t> lanes;
    std::vector<PendingPanel> pending;
    // scratch of initial_panels_
    std::vector<Real> breaks, edges;
    std::vector<Panel> initial;
  };

  // T(u, y) at the Chebyshev nodes of [0, u_max] and its check against one more point.
  Tail shared_tail_(Real beta_max, const std::vector<Real>& y) const {
    Tail tail;
    const std::size_t ny = y.size();
    tail.beta_max = beta_max;
    tail.offsets = y;
    tail.start = 3.0 * std::max(beta_max, table_.dense_end());
    tail.u_max = beta_max * beta_max;
    Work work;
    const auto tail_at = [&](Real u, Complex* out) {
      integrate_(work, std::sqrt(u), y, Tail{}, tail.start);
      finish_(work, out, nullptr, false);
      tail.error = std::max(tail.error, work.error);
      tail.magnitude = std::max(tail.magnitude, work.magnitude);
    };
    tail.nodes.resize(tail_nodes);
    tail.weights.resize(tail_nodes);
    tail.samples.resize(tail_nodes * ny);
    for (int k = 0; k < tail_nodes; ++k) {
      tail.weights[k] = ((k % 2) ? -1.0 : 1.0) * std::sin((2 * k + 1) * pi / (2 * tail_nodes));
      tail.nodes[k] = 0.5 * tail.u_max * (1.0 + std::cos((2 * k + 1) * pi / (2 * tail_nodes)));
      tail_at(tail.nodes[k], &tail.samples[k * ny]);
    }
    // the check point: midway in the angle between nodes 1 and 2 (angles 3 pi / 2n, 5 pi / 2n),
    // where the interpolant is not pinned to a sample
    const Real u_check = 0.5 * tail.u_max * (1.0 + std::cos(2.0 * pi / tail_nodes));
    std::vector<Complex> exact(ny);
    tail_at(u_check, exact.data());
    const std::vector<Complex> interpolated = tail.at(u_check, ny);
    Real miss = 0.0;
    for (std::size_t j = 0; j < ny; ++j) miss = std::max(miss, std::abs(interpolated[j] - exact[j]));
    tail.error += miss;
    return tail;
  }

  // One wavenumber over gamma in [lower, upper] (upper: the shared tail's start, or infinity
  // when tail.start = 0 and `lower` is 0 or the start of a tail being tabulated): panels,
  // refinement; the contributions stay in `work` (finish_ sums them).
  StripLoadReport integrate_(Work& w, Real beta, const std::vector<Real>& y, const Tail& tail,
                             Real lower = 0.0) const {
    w.beta = beta;
    w.y = y;
    w.y_max = *std::max_element(y.begin(), y.end());
    w.panels.clear();
    w.contributions.clear();
    w.lower = lower;
    w.upper = tail.start > 0.0 ? tail.start : std::numeric_limits<Real>::infinity();
    w.shared = tail.start > 0.0 ? &tail : nullptr;
    StripLoadReport report;
    initial_panels_(w);
    refine_(w, report);
    report.panels = w.panels.size();
    return report;
  }

  // H = the exact sum of the final panels (the running sums only steered the refinement) plus
  // the shared tail's values if any; the bound of the report completed in w.
  // (conjugate = false: as integrated, for a tail's samples, conjugated with the rest later)
  void finish_(Work& w, Complex* H, const std::vector<Complex>* tail = nullptr, bool conjugate = true) const {
    const std::size_t ny = w.y.size();
    std::vector<Complex> total(ny, Complex(0.0));
    Real quadrature = w.tail_bound, table_part = 0.0, magnitude = 0.0;
    for (std::size_t p = 0; p < w.panels.size(); ++p) {
      quadrature += w.panels[p].error;
      table_part += w.panels[p].table_error;
      magnitude += w.panels[p].magnitude;
      for (std::size_t j = 0; j < ny; ++j) total[j] += w.contributions[p * ny + j];
    }
    if (tail)
      for (std::size_t j = 0; j < ny; ++j) total[j] += (*tail)[j];
    conjugate = conjugate && omega_ < 0.0;
    for (std::size_t j = 0; j < ny; ++j) H[j] = conjugate ? std::conj(total[j]) : total[j];
    w.error = quadrature + table_part + (w.shared ? w.shared->error : 0.0);
    w.magnitude = magnitude;
  }

  static Real checked_(Real value, const char* name) {
    if (!std::isfinite(value)) throw std::invalid_argument(std::string(name) + " must be finite, got " + std::to_string(value));
    return value;
  }
  static Real checked_half_width_(Real half_width) {
    if (!std::isfinite(half_width) || half_width <= 0.0)
      throw std::invalid_argument("half_width [m] must be finite and > 0, got " + std::to_string(half_width));
    return half_width;
  }
  static Real checked_tolerance_(Real tolerance) {
    if (!(std::isfinite(tolerance) && tolerance > 0.0 && tolerance <= 0.1))
      throw std::invalid_argument("tolerance must be in (0, 0.1], got " + std::to_string(tolerance));
    return tolerance;
  }

  Real gamma_table_end_(Real beta) const {
    const Real kt = table_.end();
    return beta < kt ? std::sqrt((kt - beta) * (kt + beta)) : 0.0;
  }

  Panel make_panel_(const Work& w, Real lo, Real hi) const {
    Panel p{lo, hi, -1, false};
    const Real mid = 0.5 * (lo + hi);
    if (mid < gamma_table_end_(w.beta)) p.source = static_cast<std::ptrdiff_t>(table_.panel_of(std::sqrt(w.beta * w.beta + mid * mid)));
    p.sinc_form = mid * half_width_ < 1.0;
    return p;
  }

  void initial_panels_(Work& w) const {
    const Real beta = w.beta, b = half_width_, gt = gamma_table_end_(beta);
    // (the lists in w's scratch: no allocation per wavenumber)
    std::vector<Real>& s = w.breaks;
    s.assign({0.0, 1.0 / b});
    Real first_mapped = std::numeric_limits<Real>::infinity();
    for (Real k : table_.edges())
      if (k > beta) {
        const Real g = std::sqrt((k - beta) * (k + beta));
        s.push_back(g);
        first_mapped = std::min(first_mapped, g);
      }
    const Real end = 2.0 * std::max({gt, 1.0 / b, beta});
    if (beta > 0.0)
      for (Real g = beta; g < std::min(first_mapped, end); g *= 2.0) s.push_back(g);
    s.push_back(end);
    if (std::isfinite(w.upper)) {  // a head before a shared tail: up to its start
      s.erase(std::remove_if(s.begin(), s.end(), [&](Real g) { return g >= w.upper; }), s.end());
      s.push_back(w.upper);
    }
    std::sort(s.begin(), s.end());
    std::vector<Real>& edges = w.edges;
    edges.assign(1, w.lower);
    for (Real g : s) {
      if (g <= edges.back() * (1.0 + 1e-13)) continue;
      // End ratio at most 2 away from 0 (the amplitude varies on the scale of gamma there).
      while (edges.back() > 0.0 && g > 2.0 * edges.back() * (1.0 + 1e-13)) edges.push_back(2.0 * edges.back());
      edges.push_back(g);
    }
    std::vector<Panel>& panels = w.initial;
    panels.clear();
    for (std::size_t i = 0; i + 1 < edges.size(); ++i) panels.push_back(make_panel_(w, edges[i], edges[i + 1]));
    add_panels_(w, panels.data(), nullptr, panels.size());
    w.tail_start = edges.back();
    w.tail_bound = std::isfinite(w.upper) ? 0.0 : tail_bound_(w, w.tail_start);
  }

  // Bound on what lies beyond gamma (in the far-field region, a = C r(gamma) sin(lambda gamma)
  // summed over lambda = b + y, |b - y|, r = 1 / (2 b gamma kappa) real, positive, decreasing):
  // |int_gamma^inf r sin(lambda .)| <= min(int r, 2 r(gamma) / lambda) (Bonnet's mean value
  // theorem), with int r <= 1 / (2 b gamma); the worst offset counts. Plus the far-field
  // form's own relative error times int |a|.
  Real tail_bound_(const Work& w, Real gamma) const {
    const Real b = half_width_, C = std::abs(table_.tail_constant());
    const Real kappa = std::sqrt(w.beta * w.beta + gamma * gamma);
    const Real plain = 1.0 / (2.0 * b * gamma);
    Real worst = 0.0;
    for (const Real y : w.y) {
      Real sum = 0.0;
      for (const Real lambda : {b + y, std::abs(b - y)})
        if (lambda > 0.0) sum += std::min(plain, 1.0 / (b * lambda * gamma * kappa));
      worst = std::max(worst, sum);
    }
    return C / pi * (worst + table_.tail_relative_error() * 2.0 * plain);
  }

  // Evaluates panels[q] (its amplitude, Legendre coefficients, error and contributions) and
  // stores it at index slots[q] (appending if that is panels.size() or more, or if slots is
  // null), q < count. The
  // panels are one batch so that the spherical Bessel functions of all their arguments are one
  // call: Miller's recurrences of different panels then run side by side, where a panel on the
  // centreline, with one argument, ran its recurrence alone, waiting on its own latency (a
  // seventh of a strip integral's time).
  void add_panels_(Work& w, const Panel* panels, const std::size_t* slots, std::size_t count) const {
    constexpr int n = detail::GaussLegendre::size;
    w.x.clear();
    w.sine.clear();
    w.cosine.clear();
    w.pending.resize(count);
    constexpr std::size_t append = std::numeric_limits<std::size_t>::max();
    for (std::size_t q = 0; q < count; ++q) w.pending[q] = analyse_panel_(w, panels[q], slots ? slots[q] : append);
    w.j.resize(n * w.x.size());
    detail::spherical_bessel_j16(w.x.data(), w.sine.data(), w.cosine.data(), w.x.size(), w.j.data(), w.lanes);
    for (std::size_t q = 0; q < count; ++q) panel_contributions_(w, w.pending[q]);
  }

  void add_panel_(Work& w, const Panel& p, std::size_t slot = std::numeric_limits<std::size_t>::max()) const {
    add_panels_(w, &p, &slot, 1);
  }

  // add_panels_'s first part for one panel: its coefficients, error and magnitude; the panel
  // stored at `slot`; the arguments of its Bessel functions appended to w.x (their sines and
  // cosines to w.sine, w.cosine). Returns what the contributions need.
  PendingPanel analyse_panel_(Work& w, Panel p, std::size_t slot) const {
    constexpr int n = detail::GaussLegendre::size;
    using Nodes = Eigen::Array<Real, n, 1>;
    const auto& rule = detail::gauss_legendre();
    const Real b = half_width_, h = 0.5 * (p.hi - p.lo), m = 0.5 * (p.hi + p.lo);
    const Complex C = table_.tail_constant();
    const Nodes g = m + h * Eigen::Map<const Nodes>(rule.node.data());
    const Nodes weight = Eigen::Map<const Nodes>(rule.weight.data());
    const Nodes kappa = (w.beta * w.beta + g * g).sqrt();
    Nodes re, im, error_G;
    if (p.source >= 0) {
      const auto i = static_cast<std::size_t>(p.source);
      table_.compliance_in(i, kappa, re, im);
      error_G = Nodes::Constant(table_.error_in(i, 1.0));
      if (table_.scaled()) error_G /= kappa;
    } else {
      re = C.real() / kappa;
      im = C.imag() / kappa;
      error_G = table_.tail_relative_error() * std::abs(C) / kappa;
    }
    Nodes factor, weight_bound;  // a = G * factor; |sinc(gamma b) cos(gamma y)| <= weight_bound
    if (p.sinc_form) {
      // sin(u)/u = sum_k (-u^2)^k / (2k+1)!, to k = 11 (u^24/25! < 1e-16 for |u| <= 2; form
      // 1 panels have mid b < 1 and end ratio <= 2, so |u| < 2): no sine per node
      // (Horner in -u^2 with the reciprocals 1/((2k)(2k+1)) as constants: a division per term
      // and node was a third of a panel's time)
      const Nodes u2 = (g * b).square();
      factor = Nodes::Constant(1.0);
      for (int k = 11; k >= 1; --k) factor = 1.0 - u2 * (1.0 / Real((2 * k) * (2 * k + 1))) * factor;
      weight_bound = factor.abs();
    } else {
      factor = 1.0 / (2.0 * b * g);
      weight_bound = 2.0 * factor;
    }
    Eigen::Matrix<Real, n, 2> amplitude;
    amplitude.col(0) = (re * factor).matrix();
    amplitude.col(1) = (im * factor).matrix();
    const Eigen::Map<const Eigen::Matrix<Real, n, n>, Eigen::Aligned64> analysis(&rule.by_node[0][0]);
    const Eigen::Matrix<Real, n, 2> c2 = analysis.lazyProduct(amplitude);  // small: no GEMM; by columns
    std::array<Complex, n> c;
    for (int k = 0; k < n; ++k) c[k] = Complex(c2(k, 0), c2(k, 1));

    const Real forms = p.sinc_form ? 1.0 : 2.0;
    p.error = forms / pi * 2.0 * h * (std::sqrt(std::norm(c[n - 1])) + std::sqrt(std::norm(c[n - 2])));
    p.magnitude = forms / pi * h * (weight * amplitude.rowwise().norm().array()).sum();
    p.table_error = h / pi * (weight * error_G * weight_bound).sum();

    const std::size_t ny = w.y.size();
    if (slot >= w.panels.size()) {
      slot = w.panels.size();
      w.panels.push_back(p);
      w.contributions.resize(w.contributions.size() + ny);
    } else {
      w.panels[slot] = p;
    }
    // sum_n c_n int_{-1}^{1} P_n(t) f(m + h t) dt with f = cos(y .) or sin(lambda .):
    // int P_n cos(x t) = 2 (-1)^(n/2) j_n(x) (n even), int P_n sin(x t) = 2 (-1)^((n-1)/2) j_n(x) (n odd).
    // The signed coefficients once; the j_n of every argument x of the batch at once.
    PendingPanel pending{slot, w.x.size(), {}};
    for (int k = 0; k < n; ++k) pending.signed_c[k] = ((k / 2) % 2 ? -2.0 : 2.0) * c[k];
    // The arguments x, per offset: y h (form 1); b h (form 2, y = 0); (b + y) h and, unless
    // y = b, |b - y| h (form 2). Their sines and cosines (needed where x > 16, the upward
    // recurrence) by angle addition from those of b h and y h.
    const Real bh = b * h;
    const bool any_upward = (b + w.y_max) * h > n;
    const Real sbh = any_upward ? std::sin(bh) : 0.0, cbh = any_upward ? std::cos(bh) : 1.0;
    for (std::size_t q = 0; q < ny; ++q) {
      const Real y = w.y[q], yh = y * h;
      const bool upward = (p.sinc_form ? yh : (b + y) * h) > n;
      const Real syh = upward && y != 0.0 ? std::sin(yh) : 0.0, cyh = upward && y != 0.0 ? std::cos(yh) : 1.0;
      const auto lane = [&](Real x, Real sine, Real cosine) {
        w.x.push_back(x);
        w.sine.push_back(sine);
        w.cosine.push_back(cosine);
      };
      if (p.sinc_form) {
        lane(yh, syh, cyh);
      } else if (y == 0.0) {
        lane(bh, sbh, cbh);
      } else {
        lane((b + y) * h, sbh * cyh + cbh * syh, cbh * cyh - sbh * syh);
        if (y != b) lane(std::abs(b - y) * h, (b > y ? 1.0 : -1.0) * (sbh * cyh - cbh * syh), cbh * cyh + sbh * syh);
      }
    }
    return pending;
  }

  // add_panels_'s last part for one panel: its contributions at every offset from its
  // signed coefficients and the Bessel functions of its arguments (w.j from pending.first_lane).
  void panel_contributions_(Work& w, const PendingPanel& pending) const {
    constexpr int n = detail::GaussLegendre::size;
    const Panel& p = w.panels[pending.slot];
    const Real b = half_width_, h = 0.5 * (p.hi - p.lo), m = 0.5 * (p.hi + p.lo);
    const std::size_t ny = w.y.size(), slot = pending.slot;
    const std::array<Complex, n>& signed_c = pending.signed_c;
    std::size_t next_lane = pending.first_lane;
    const auto moments = [&](Complex& even, Complex& odd) {
      const Real* j = &w.j[n * next_lane++];
      even = odd = 0.0;
      for (int k = 0; k < n; k += 2) even += j[k] * signed_c[k];
      for (int k = 1; k < n; k += 2) odd += j[k] * signed_c[k];
    };
    // Phases at the panel centre: sin((b +- y) m) and cos((b +- y) m) from those of b m and y m
    // (form 2 only: form 1 has the cosine of y alone).
    const Real sb = p.sinc_form ? 0.0 : std::sin(b * m), cb = p.sinc_form ? 1.0 : std::cos(b * m);
    for (std::size_t q = 0; q < ny; ++q) {
      Complex even, odd, sum = 0.0;
      const Real y = w.y[q];
      const Real sy = y == 0.0 ? 0.0 : std::sin(y * m), cy = y == 0.0 ? 1.0 : std::cos(y * m);
      if (p.sinc_form) {
        // cos(y (m + h t)) = cos(y m) cos(y h t) - sin(y m) sin(y h t)
        moments(even, odd);
        sum = cy * even - sy * odd;
      } else if (y == 0.0) {
        moments(even, odd);  // both sines are sin(b gamma)
        sum = 2.0 * (sb * even + cb * odd);
      } else {
        // sin(l (m + h t)) = sin(l m) cos(l h t) + cos(l m) sin(l h t), l = b + y and b - y
        moments(even, odd);
        sum = (sb * cy + cb * sy) * even + (cb * cy - sb * sy) * odd;
        if (y != b) {
          // sin((b - y)(m + h t)) with b - y = sign l: sin((b - y) m) cos(l h t) + sign cos((b - y) m) sin(l h t)
          const Real sign = b > y ? 1.0 : -1.0;
          moments(even, odd);
          sum += (sb * cy - cb * sy) * even + sign * (cb * cy + sb * sy) * odd;
        }
      }
      w.contributions[slot * ny + q] = h / pi * sum;
    }
  }

  void refine_(Work& w, StripLoadReport& report) const {
    const std::size_t ny = w.y.size();
    std::vector<Complex> H(ny, Complex(0.0));
    Real quadrature = 0.0, table_part = 0.0, magnitude = 0.0;
    std::priority_queue<std::pair<Real, std::size_t>> worst;
    for (std::size_t p = 0; p < w.panels.size(); ++p) {
      quadrature += w.panels[p].error;
      table_part += w.panels[p].table_error;
      magnitude += w.panels[p].magnitude;
      worst.emplace(w.panels[p].error, p);
      for (std::size_t q = 0; q < ny; ++q) H[q] += w.contributions[p * ny + q];
    }
    const auto account = [&](std::size_t p, Real sign) {
      quadrature += sign * w.panels[p].error;
      table_part += sign * w.panels[p].table_error;
      magnitude += sign * w.panels[p].magnitude;
      for (std::size_t q = 0; q < ny; ++q) H[q] += sign * w.contributions[p * ny + q];
    };
    // A head before a shared tail: H counts the tail's values, and the tail's error (which no
    // refinement here can improve on) and magnitude join the table's in the floor.
    const Tail* shared = w.shared;
    const bool bounded = std::isfinite(w.upper);
    for (;;) {
      check_interrupt();  // up to max_panels refinements; each a few G evaluations
      Real smallest = std::numeric_limits<Real>::infinity();
      for (std::size_t q = 0; q < ny; ++q)
        smallest = std::min(smallest, std::norm(shared ? H[q] + w.shared_values[q] : H[q]));
      smallest = std::sqrt(smallest);
      const Real target = std::max({tolerance_ * smallest, table_part + (shared ? shared->error : 0.0),
                                    floor_ * (magnitude + (shared ? shared->magnitude : 0.0))});
      if (quadrature + w.tail_bound <= target) return;
      if (w.panels.size() >= max_panels) {
        report.converged = false;
        return;
      }
      if (bounded && worst.empty()) return;  // nothing to integrate below the shared tail
      if (!bounded && (worst.empty() || w.tail_bound >= worst.top().first)) {
        const Real lo = w.tail_start;
        w.tail_start = 2.0 * lo;
        w.tail_bound = tail_bound_(w, w.tail_start);
        add_panel_(w, make_panel_(w, lo, w.tail_start));
        const std::size_t p = w.panels.size() - 1;
        account(p, 1.0);
        worst.emplace(w.panels[p].error, p);
        continue;
      }
      const std::size_t p = worst.top().second;
      worst.pop();
      const Panel parent = w.panels[p];
      account(p, -1.0);
      const Real mid = 0.5 * (parent.lo + parent.hi);
      Panel left = parent, right = parent;
      left.hi = mid;
      right.lo = mid;
      const Panel halves[2] = {left, right};
      const std::size_t slots[2] = {p, std::numeric_limits<std::size_t>::max()};
      add_panels_(w, halves, slots, 2);
      const std::size_t r = w.panels.size() - 1;
      account(p, 1.0);
      account(r, 1.0);
      worst.emplace(w.panels[p].error, p);
      worst.emplace(w.panels[r].error, r);
    }
  }

  LayeredGround ground_;
  Real omega_, half_width_, tolerance_;
  ComplianceTable table_;
  // Absolute floor of the target, relative to M: offsets where |H| < 1e-4 M (80 dB below
  // the magnitude of the integrand) get an absolute accuracy tolerance * 1e-4 * M, never
  // finer than the rounding level 1e-12 M.
  Real floor_ = std::max(1e-12, 1e-4 * tolerance_);
};

}  // namespace railvib::ground
