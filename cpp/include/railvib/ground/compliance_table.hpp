#pragma once
/// @file compliance_table.hpp
/// @brief G(kappa, omega) at one angular frequency as a piecewise Chebyshev interpolant in
/// kappa with a measured error: the "kappa-table" that every wavenumber beta of one
/// frequency reuses (docs/model.md, 'The G table at one frequency').
///
/// At fixed omega, G depends on kappa = sqrt(beta^2 + gamma^2) only, so one table serves all
/// the integrals across the track width of that frequency (strip_load_integrals.hpp).
///
/// Where G varies fast. With hysteretic damping every wavenumber of the ground scales as
/// k (1 + i eta)^(-1/2) ~ k (1 - i eta / 2): the Rayleigh-type poles and the branch points
/// k_P, k_S of the half-space sit a distance ~ eta k / 2 below the real kappa axis, so G has
/// peaks of half-width ~ eta_min kappa / 2 (eta_min: the smallest loss factor of the ground).
/// Real poles of a layered ground (surface-wave modes, and cut-on modes over a rigid base)
/// lie at kappa < omega / min c_R (min over materials of the Rayleigh speed), branch points at
/// omega / c_P and omega / c_S of the half-space. The table is seeded there densely enough
/// that no peak can fall between samples: uniform panels of length 2 eta_min k_lo on
/// [0, k_lo] (k_lo = omega / max c_P) and panels of ratio 1 + 2 eta_min on [k_lo, k_hi]
/// (k_hi = 1.25 omega / min c_R); a peak of half-width eta kappa / 2 is then as wide as half
/// a panel and always covers a dozen or more of the 33 samples the panel is checked on. Above k_hi panels of ratio 2 up to the end
/// kappa_T of the table. Undamped grounds (eta = 0 somewhere) at omega != 0 are rejected:
/// their poles lie on the real axis and the integrals exist only as the limit eta -> 0+.
///
/// Error control (measured, not assumed). Each panel holds the degree-16 Chebyshev
/// interpolant through the 17 Chebyshev-Lobatto points; G is also evaluated at the 16
/// points halfway between them (the odd points of the 33-point grid), and the panel is
/// accepted when the interpolant misses none of these by more than tolerance * max |F| on
/// the panel, else it is halved. The stored error bound of a panel is twice the largest
/// measured miss (a polynomial error oscillates between its extrema, which the check points
/// sample). The rounding noise of G (~1e-14 relative; up to ~1e-8 near kappa ~ omega / c at
/// frequencies of 1e-6 Hz, as in moving-load integrals where omega = Omega - beta c passes
/// near 0; the noise grows like 1/omega, ~4e-3 at 1e-12 Hz) caps what refinement can reach.
/// A panel is therefore also accepted, with its measured error, when halving has stopped
/// helping: three halvings without the relative miss falling below a quarter of the last
/// one that did (a smooth function gains ~2^17 per halving), while the miss is at most 1e-2
/// (an unresolved peak misses by the order of its height, 0.1 to 1 of the panel's scale).
/// Also when it is narrower than 1e-11 of its position, or once the table has four times as
/// many panels as it was seeded with (at least 500: a cap only G's own noise reaches, as at
/// 1e-12 Hz, where G is noisy to 1e-2 near kappa ~ omega / c). Whatever stops it, the stored bound is the
/// measured one, so the integrals' error bounds stay honest.
///
/// Beyond kappa_T the table uses the far-field form G = C / kappa, C = kappa_T G(kappa_T):
/// for kappa >> every k_S and kappa h_1 >> 1 the top layer behaves as a static half-space
/// (Boussinesq, (1 - nu) / (mu kappa)) up to O((k_S / kappa)^2) and exp(-2 kappa h_1).
/// kappa_T = max(1e4 k_hi, 1e3 / h_min) makes both far below 1e-8; the deviation is measured
/// from kappa_T G(kappa_T) against (kappa_T / 2) G(kappa_T / 2) and reported.
///
/// Evaluation: the 33 points of a panel go to G together, as one batch of the lanes evaluator
/// (batched_compliance.hpp: four wavenumbers per operation).
///
/// What is stored. F = G, except for the static ground on a half-space (omega = 0), where G
/// = C_0 / kappa + O(1) at kappa -> 0 (no finite settlement) and F = kappa G, smooth at 0, is
/// tabulated instead; F(0) = C_0 = (1 - nu) / mu of the half-space.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "railvib/ground/batched_compliance.hpp"
#include "railvib/ground/layered_ground.hpp"
#include "railvib/types.hpp"

namespace railvib::ground {

namespace detail {

/// @brief (c_R / c_S) of a half-space of Poisson's ratio nu: the root x = (c_R/c_S)^2 in
/// (0, 1) of (2 - x)^2 - 4 sqrt(1 - q x) sqrt(1 - x), q = (c_S/c_P)^2, by bisection (the
/// function is negative just above the trivial root x = 0 and equals 1 at x = 1).
inline Real rayleigh_to_shear_speed_ratio(Real poisson_ratio) {
  const Real q = (1.0 - 2.0 * poisson_ratio) / (2.0 * (1.0 - poisson_ratio));
  const auto f = [q](Real x) { return (2.0 - x) * (2.0 - x) - 4.0 * std::sqrt(1.0 - q * x) * std::sqrt(1.0 - x); };
  Real lo = 1e-6, hi = 1.0 - 1e-15;
  for (int i = 0; i < 200; ++i) {
    const Real mid = 0.5 * (lo + hi);
    (f(mid) > 0.0 ? hi : lo) = mid;
  }
  return std::sqrt(0.5 * (lo + hi));
}

/// Chebyshev-Lobatto analysis of degree 16: coefficients from the values at
/// t_j = cos(j pi / 16), j = 0..16.
struct ChebyshevLobatto {
  static constexpr int degree = 16;
  std::array<Real, degree + 1> node{};
  std::array<Real, degree> midpoint{};  // cos((2i + 1) pi / 32): the odd points of 33
  Real analysis[degree + 1][degree + 1]{};
  ChebyshevLobatto() {
    const int p = degree;
    for (int j = 0; j <= p; ++j) node[j] = std::cos(j * pi / p);
    for (int i = 0; i < p; ++i) midpoint[i] = std::cos((2 * i + 1) * pi / (2 * p));
    // c_k = (2/p) sum''_j f_j cos(j k pi / p), the end terms (j = 0, p) halved; c_0, c_p halved.
    for (int k = 0; k <= p; ++k)
      for (int j = 0; j <= p; ++j) {
        Real w = 2.0 / p * std::cos(Real(j * k) * pi / p);
        if (j == 0 || j == p) w *= 0.5;
        if (k == 0 || k == p) w *= 0.5;
        analysis[k][j] = w;
      }
  }
};

inline const ChebyshevLobatto& chebyshev_lobatto() {
  static const ChebyshevLobatto rule;
  return rule;
}

/// Clenshaw summation of sum_k c_k T_k(t), t in [-1, 1].
template <std::size_t N>
inline Complex clenshaw(const std::array<Complex, N>& c, Real t) {
  Complex b1 = 0.0, b2 = 0.0;
  const Real t2 = 2.0 * t;
  for (std::size_t k = N - 1; k >= 1; --k) {
    const Complex b0 = c[k] + t2 * b1 - b2;
    b2 = b1;
    b1 = b0;
  }
  return c[0] + t * b1 - b2;
}

}  // namespace detail

/// @brief G(kappa, omega) of a layered ground at one omega, tabulated with a measured error.
class ComplianceTable {
 public:
  static constexpr int degree = detail::ChebyshevLobatto::degree;

  /// @param ground the layered ground
  /// @param omega angular frequency [rad/s], >= 0 (G(kappa, -omega) = conj G(kappa, omega))
  /// @param tolerance relative accuracy of the interpolant on each panel, in [1e-13, 1e-2]
  /// @throws std::invalid_argument for omega < 0 or non-finite, a tolerance out of range, or
  /// omega != 0 with a loss factor of 0 somewhere (see the file comment)
  ComplianceTable(const LayeredGround& ground, Real omega, Real tolerance)
      : ground_(&ground), omega_(omega), tolerance_(tolerance) {
    if (!std::isfinite(omega) || omega < 0.0)
      throw std::invalid_argument("omega [rad/s] must be finite and >= 0 for a ComplianceTable, got " +
                                  std::to_string(omega));
    if (!(tolerance >= 1e-13 && tolerance <= 1e-2))
      throw std::invalid_argument("table tolerance must be in [1e-13, 1e-2], got " + std::to_string(tolerance));
    scaled_ = ground.halfspace().has_value() && omega == 0.0;
    // the ground at this omega once (its materials' moduli and wavenumbers), not per kappa
    evaluator_.emplace(ground, omega);
    build_(seeds_());
    measure_tail_();
    evaluator_.reset();
    ground_ = nullptr;  // needed only while building
  }

  /// @brief What a built table holds, to be kept (saved to disk) and made into the same table
  /// again by ComplianceTable(Content): its panels' coefficients and bounds, its far-field form
  /// and what was measured while building. A table made from its own content evaluates bit for
  /// bit as the table built from the ground.
  struct Content {
    Real omega = 0.0;            ///< [rad/s], >= 0
    Real tolerance = 0.0;        ///< the panels' relative accuracy it was built to
    bool scaled = false;         ///< kappa G tabulated (static ground on a half-space)
    Real dense_end = 0.0;        ///< [rad/m]
    Real relative_error = 0.0;
    Complex tail_constant = 0.0; ///< C of G = C / kappa beyond the end
    Real tail_error = 0.0;
    std::size_t evaluations = 0;
    std::vector<Real> edges;     ///< panel_count + 1, ascending from 0
    std::vector<std::array<Complex, degree + 1>> coefficients;  ///< per panel
    std::vector<Real> error;     ///< per panel: bound on |F_table - F|
  };

  /// @brief A table from the content of one built before (Content).
  /// @throws std::invalid_argument if the content is not a table's: sizes that disagree, edges
  /// not ascending from 0, values not finite, a tolerance out of range
  explicit ComplianceTable(Content content)
      : ground_(nullptr), omega_(content.omega), tolerance_(content.tolerance), scaled_(content.scaled),
        dense_end_(content.dense_end), edges_(std::move(content.edges)), coefficients_(std::move(content.coefficients)),
        error_(std::move(content.error)), relative_error_(content.relative_error),
        tail_constant_(content.tail_constant), tail_error_(content.tail_error), evaluations_(content.evaluations) {
    const auto finite = [](Complex z) { return std::isfinite(z.real()) && std::isfinite(z.imag()); };
    bool valid = std::isfinite(omega_) && omega_ >= 0.0 && tolerance_ >= 1e-13 && tolerance_ <= 1e-2 &&
                 std::isfinite(dense_end_) && std::isfinite(relative_error_) && std::isfinite(tail_error_) &&
                 finite(tail_constant_) && !coefficients_.empty() && edges_.size() == coefficients_.size() + 1 &&
                 error_.size() == coefficients_.size() && edges_.front() == 0.0;
    for (std::size_t i = 0; valid && i < coefficients_.size(); ++i) {
      valid = edges_[i + 1] > edges_[i] && std::isfinite(edges_[i + 1]) && std::isfinite(error_[i]);
      for (const Complex& c : coefficients_[i]) valid = valid && finite(c);
    }
    if (!valid) throw std::invalid_argument("the content is not a ComplianceTable's");
  }

  /// @brief This table's content (ComplianceTable(Content) makes it again).
  Content content() const {
    return Content{omega_, tolerance_, scaled_, dense_end_, relative_error_, tail_constant_, tail_error_,
                   evaluations_, edges_, coefficients_, error_};
  }

  Real omega() const { return omega_; }
  /// The panels' relative accuracy the table was built to.
  Real tolerance() const { return tolerance_; }
  /// True when the table holds kappa G (static ground on a half-space), else G.
  bool scaled() const { return scaled_; }
  std::size_t panel_count() const { return coefficients_.size(); }
  /// Panel edges, ascending, from 0 to end(): panel i is [edges()[i], edges()[i+1]].
  const std::vector<Real>& edges() const { return edges_; }
  /// kappa_T [rad/m]: beyond it G = tail_constant() / kappa.
  Real end() const { return edges_.back(); }
  Complex tail_constant() const { return tail_constant_; }
  /// kappa [rad/m] above which G has no pole, branch point or other fast feature: where the
  /// ratio-2 panels begin (1.25 omega / min c_R; 0.01 / h_max for the static ground).
  Real dense_end() const { return dense_end_; }
  /// Estimated relative deviation of G from C / kappa beyond end().
  Real tail_relative_error() const { return tail_error_; }
  /// Largest measured relative error of a panel (error bound / max |F| on it).
  Real relative_error() const { return relative_error_; }
  /// How many times G was evaluated to build the table.
  std::size_t evaluations() const { return evaluations_; }

  /// @brief The panel holding kappa (the last one for kappa >= end()).
  std::size_t panel_of(Real kappa) const {
    const auto it = std::upper_bound(edges_.begin(), edges_.end(), kappa);
    const std::ptrdiff_t i = (it - edges_.begin()) - 1;
    return static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(i, 0, std::ptrdiff_t(panel_count()) - 1));
  }

  /// @brief G at kappa in panel i [m^3/N] (kappa > 0 when scaled()).
  Complex compliance_in(std::size_t i, Real kappa) const {
    const Real a = edges_[i], b = edges_[i + 1];
    const Real t = std::clamp((2.0 * kappa - a - b) / (b - a), -1.0, 1.0);
    const Complex f = detail::clenshaw(coefficients_[i], t);
    return scaled_ ? f / kappa : f;
  }

  /// @brief G at N points kappa of panel i at once (real and imaginary parts), by a
  /// vectorised Clenshaw recurrence.
  template <int N>
  void compliance_in(std::size_t i, const Eigen::Array<Real, N, 1>& kappa, Eigen::Array<Real, N, 1>& re,
                     Eigen::Array<Real, N, 1>& im) const {
    using A = Eigen::Array<Real, N, 1>;
    const Real a = edges_[i], b = edges_[i + 1];
    const A t = ((2.0 * kappa - (a + b)) / (b - a)).max(-1.0).min(1.0), t2 = 2.0 * t;
    const auto& c = coefficients_[i];
    A b1r = A::Zero(), b1i = A::Zero(), b2r = A::Zero(), b2i = A::Zero();
    for (int k = degree; k >= 1; --k) {
      const A b0r = c[k].real() + t2 * b1r - b2r;
      const A b0i = c[k].imag() + t2 * b1i - b2i;
      b2r = b1r;
      b2i = b1i;
      b1r = b0r;
      b1i = b0i;
    }
    re = c[0].real() + t * b1r - b2r;
    im = c[0].imag() + t * b1i - b2i;
    if (scaled_) {
      re /= kappa;
      im /= kappa;
    }
  }

  /// @brief Bound on |G_table - G| at kappa in panel i [m^3/N].
  Real error_in(std::size_t i, Real kappa) const { return scaled_ ? error_[i] / kappa : error_[i]; }

  /// @brief G(kappa) [m^3/N] for any kappa >= 0 (> 0 when scaled()), table or far-field form.
  Complex compliance(Real kappa) const {
    if (kappa >= end()) return tail_constant_ / kappa;
    return compliance_in(panel_of(kappa), kappa);
  }

 private:
  // F at n wavenumbers at once (G, or kappa G when scaled), by the batched evaluator.
  void f_(const Real* kappa, std::size_t n, Complex* out) {
    evaluations_ += n;
    evaluator_->evaluate(kappa, n, out);
    if (!scaled_) return;
    const Material& m = *ground_->halfspace();
    for (std::size_t i = 0; i < n; ++i)
      out[i] = kappa[i] == 0.0 ? Complex((1.0 - m.poisson_ratio) / m.shear_modulus()) : kappa[i] * out[i];
  }

  std::vector<Real> seeds_() {
    std::vector<const Material*> materials;
    Real h_min = std::numeric_limits<Real>::infinity(), h_max = 0.0;
    for (const auto& layer : ground_->layers()) {
      materials.push_back(&layer.material);
      h_min = std::min(h_min, layer.thickness);
      h_max = std::max(h_max, layer.thickness);
    }
    if (ground_->halfspace()) materials.push_back(&*ground_->halfspace());
    Real c_p_max = 0.0, c_r_min = std::numeric_limits<Real>::infinity(), eta_min = std::numeric_limits<Real>::infinity();
    for (const Material* m : materials) {
      c_p_max = std::max(c_p_max, m->p_wave_speed());
      c_r_min = std::min(c_r_min, m->shear_wave_speed() * detail::rayleigh_to_shear_speed_ratio(m->poisson_ratio));
      eta_min = std::min(eta_min, m->loss_factor);
    }
    std::vector<Real> s{0.0};
    Real start;  // where the ratio-2 panels begin
    if (omega_ > 0.0) {
      if (!(eta_min > 0.0))
        throw std::invalid_argument(
            "every loss_factor must be > 0 for the strip-load integrals at omega != 0 (undamped poles lie on the real "
            "wavenumber axis)");
      const Real ratio = 1.0 + 2.0 * std::min(eta_min, 0.25);
      const Real k_lo = omega_ / c_p_max, k_hi = 1.25 * omega_ / c_r_min;
      const int n_uniform = static_cast<int>(std::ceil(1.0 / (2.0 * std::min(eta_min, 0.25))));
      for (int j = 1; j <= n_uniform; ++j) s.push_back(k_lo * j / n_uniform);
      for (Real k = k_lo * ratio; k < k_hi; k *= ratio) s.push_back(k);
      // The branch points of the half-space, exactly (harmless where G is smooth).
      if (ground_->halfspace()) {
        s.push_back(omega_ / ground_->halfspace()->p_wave_speed());
        s.push_back(omega_ / ground_->halfspace()->shear_wave_speed());
      }
      start = k_hi;
      dense_end_ = k_hi;
      kappa_end_ = std::max(1e4 * k_hi, h_min < std::numeric_limits<Real>::infinity() ? 1e3 / h_min : 0.0);
    } else {
      // Static: structure only on the scale 1/h of the layers (none for a bare half-space,
      // where kappa G is constant).
      start = h_max > 0.0 ? 0.01 / h_max : 1.0;
      kappa_end_ = h_max > 0.0 ? 1e3 / h_min : 2.0;
      dense_end_ = start;
    }
    for (Real k = start; k < kappa_end_; k *= 2.0) s.push_back(k);
    s.push_back(kappa_end_);
    std::sort(s.begin(), s.end());
    std::vector<Real> out;
    for (Real k : s)
      if (k <= kappa_end_ && (out.empty() || k > out.back() * (1.0 + 1e-12))) out.push_back(k);
    return out;
  }

  void build_(const std::vector<Real>& seeds) {
    edges_.assign(1, 0.0);
    max_panels_ = std::max<std::size_t>(500, 4 * seeds.size());
    for (std::size_t i = 0; i + 1 < seeds.size(); ++i) refine_(seeds[i], seeds[i + 1], 1.0, 0);
    // Exact end point.
    edges_.back() = seeds.back();
  }

  // Left-to-right depth-first refinement, so the edges stay ascending. reference: the relative
  // miss of the last ancestor that improved on its own reference by 4x; stalls: halvings since.
  void refine_(Real a, Real b, Real reference, int stalls) {
    const auto& rule = detail::chebyshev_lobatto();
    constexpr int p = degree;
    const Real mid = 0.5 * (a + b), half = 0.5 * (b - a);
    // The 17 nodes and the 16 check points in one batch: F at [0, p] are the values, at
    // [p + 1, 2p] the checks.
    std::array<Real, 2 * p + 1> kappa;
    std::array<Complex, 2 * p + 1> f;
    for (int j = 0; j <= p; ++j) kappa[j] = j == p ? a : (j == 0 ? b : mid + half * rule.node[j]);
    for (int i = 0; i < p; ++i) kappa[p + 1 + i] = mid + half * rule.midpoint[i];
    f_(kappa.data(), kappa.size(), f.data());
    const Complex* values = f.data();
    const Complex* checks = f.data() + p + 1;
    Real scale = 0.0;
    for (const Complex& v : f) scale = std::max(scale, std::norm(v));  // squared magnitudes: no hypot per sample
    scale = std::sqrt(scale);
    std::array<Complex, p + 1> c;
    for (int k = 0; k <= p; ++k) {
      Complex sum = 0.0;
      for (int j = 0; j <= p; ++j) sum += rule.analysis[k][j] * values[j];
      c[k] = sum;
    }
    Real miss = 0.0;
    for (int i = 0; i < p; ++i) miss = std::max(miss, std::norm(detail::clenshaw(c, rule.midpoint[i]) - checks[i]));
    miss = std::sqrt(miss);
    const Real relative = scale > 0.0 ? miss / scale : 0.0;
    if (relative < 0.25 * reference) {
      reference = relative;
      stalls = 0;
    } else {
      ++stalls;
    }
    const bool noise = stalls >= 3 && relative <= 1e-2;
    const bool narrow = (b - a) <= 1e-11 * b;
    if (miss <= tolerance_ * scale || noise || narrow || coefficients_.size() >= max_panels_) {
      const Real bound = std::max(2.0 * miss, 4.0 * std::numeric_limits<Real>::epsilon() * scale);
      coefficients_.push_back(c);
      error_.push_back(bound);
      relative_error_ = std::max(relative_error_, scale > 0.0 ? bound / scale : 0.0);
      edges_.push_back(b);
      return;
    }
    refine_(a, mid, reference, stalls);
    refine_(mid, b, reference, stalls);
  }

  void measure_tail_() {
    const Real kt = end();
    const Real kappa[2] = {kt, 0.5 * kt};
    Complex g[2];
    evaluator_->evaluate(kappa, 2, g);
    evaluations_ += 2;
    const Complex c_end = kt * g[0], c_half = 0.5 * kt * g[1];
    tail_constant_ = c_end;
    // The deviation falls like kappa^-2 (k_S^2 / kappa^2 terms): d(kappa_T/2) = 4 d(kappa_T),
    // so |c_half - c_end| = 3 d(kappa_T); beyond kappa_T it is smaller still.
    tail_error_ = std::abs(c_half - c_end) / (3.0 * std::abs(c_end)) + 4.0 * std::numeric_limits<Real>::epsilon();
  }

  const LayeredGround* ground_;
  std::optional<BatchedCompliance> evaluator_;  // while building
  Real omega_, tolerance_;
  bool scaled_ = false;
  Real kappa_end_ = 0.0, dense_end_ = 0.0;
  std::size_t max_panels_ = 0;
  std::vector<Real> edges_;
  std::vector<std::array<Complex, degree + 1>> coefficients_;
  std::vector<Real> error_;
  Real relative_error_ = 0.0;
  Complex tail_constant_;
  Real tail_error_ = 0.0;
  std::size_t evaluations_ = 0;
};

}  // namespace railvib::ground
