#pragma once
/// @file dispersion.hpp
/// @brief Dispersion curves of the Rayleigh-type (P-SV) modes of an undamped layered
/// ground: phase velocities of every trapped mode, counted exactly, and cut-on frequencies.
///
/// ## The modes
/// A free mode at (kappa, omega) is a nonzero motion with zero surface traction: the 2x2
/// surface stiffness K_s(kappa, omega) of LayeredGround is singular. Over a half-space only
/// trapped modes are sought (kappa > k_S of the half-space, i.e. phase velocity
/// c = omega/kappa below its shear speed: the half-space field decays with depth); over a
/// rigid base every mode is trapped (kappa > 0). Without damping and for real kappa, omega
/// all stiffness matrices are real symmetric (dofs U = u_x/i, W = u_z).
///
/// ## Why not det K_s
/// det K_s has poles as well as zeros: K_s is a condensation, singular where the structure
/// under the surface, clamped at the surface (or inside a layer), resonates. A sign-change
/// scan of det K_s therefore finds false roots, and a mode close to a pole is easily missed.
///
/// ## The pole-free secular function and the exact mode count (Wittrick-Williams)
/// Split every layer into m_j equal sublayers and assemble the global dynamic stiffness
/// K(kappa, omega) of all the interface dofs (block tridiagonal, 2x2 blocks; the base dofs
/// are fixed over a rigid base; the half-space adds its surface stiffness to the deepest
/// interface). Eliminating the interfaces from the bottom up,
///   P_i = K22(sublayer i) + K_below,   K_below <- K11 - K12 P_i^{-1} K21,
/// is a block LDL^T factorisation; the surface block is K_s itself. Hence
///   det K = prod_i det P_i * det K_s,
/// and, by Sylvester's law of inertia, the number of negative eigenvalues of K is the sum
/// of those of the pivots P_i and of K_s (each 2x2, read off its determinant and trace).
///
/// Wittrick & Williams (1971): for a structure whose members have exact dynamic stiffnesses
/// (decreasing with omega), the number of natural frequencies below omega is
///   N(kappa, omega) = J_0 + s{K(kappa, omega)},
/// s{K} the negative eigenvalue count of K and J_0 the number of natural frequencies of the
/// members with all their faces clamped below omega. For a clamped layer of thickness d the
/// elastic energy obeys int [lambda (div u)^2 + 2 mu eps:eps] = int [(lambda + mu)(div u)^2
/// + mu |grad u|^2] >= mu (kappa^2 + pi^2/d^2) int |u|^2 (u vanishes on both faces), so its
/// natural frequencies satisfy omega^2 >= c_S^2 (kappa^2 + pi^2 / d^2): a sublayer thinner
/// than pi / sqrt(k_S^2 - kappa^2) has none below omega. Choosing m_j so (with a 10 %
/// margin, sublayers()) makes J_0 = 0 (the clamped half-space has no trapped mode), so
///   N(kappa, omega) = s{K},  sign det K = (-1)^N.
/// With these sublayers no member has a resonance below omega, so det K has no pole: it is
/// an analytic function whose zeros are exactly the modes. It is the secular function used
/// here (its magnitude is carried as a logarithm: it grows exponentially with kappa).
/// Sublayering costs little: the sublayers of a layer are identical, so each layer's 4x4
/// stiffness is computed once per evaluation and only the 2x2 condensation is repeated.
///
/// ## From the count to the roots
/// At fixed kappa, N counts the branches omega_n(kappa) below omega. At fixed omega it is an
/// integer step function of kappa that falls by one at each root where the branch has a
/// positive group velocity (d omega_n / d kappa > 0) and rises by one where it is negative.
/// The trapped roots at omega lie in kappa in (kappa_b, infinity), kappa_b = omega/c_S of
/// the half-space (0 over a rigid base), and N = 0 for kappa large enough (found by
/// halving a trial phase velocity until the count is 0). So the number of modes at omega is
/// N(kappa_b, omega) (exact for forward modes; a backward-wave pair, a "zero group velocity"
/// pocket where a branch folds back, adds two roots that cancel in the count: such pairs
/// are not guaranteed), and the n-th mode (0-based, ascending phase velocity = descending
/// kappa) lies where N steps from n + 1 to n. Each root is bracketed by two points with
/// N = n + 1 (smaller kappa) and N = n (larger kappa), isolated by bisection on the count
/// if needed, then refined by Brent's method on det K (opposite signs at the ends) to the
/// requested relative tolerance. Modes are numbered by phase velocity at each frequency, so
/// they cannot swap or be skipped: if N says there are three modes, three are returned.
///
/// ## Continuity, for speed only
/// Frequencies are solved in ascending order. A mode found at the previous frequencies gives
/// a prediction (quadratic extrapolation) and a narrow trial bracket whose counts are
/// checked; a failed check widens it geometrically. The counts, not the prediction, decide
/// what is accepted, so a poor prediction costs evaluations, never correctness.
///
/// ## Cut-on frequencies
/// Over a half-space mode n >= 1 appears at c = c_S of the half-space: N(omega/c_S, omega)
/// steps from n to n + 1 there, so the cut-on is the root in omega of det K along that ray,
/// bracketed by the counts (first frequency of the grid with more than n modes and the one
/// before) and refined by Brent. Over a rigid base every mode (the fundamental included)
/// cuts on at kappa -> 0, c -> infinity: the roots of det K(0, omega), the 1D column
/// resonances (2n-1) c_S / 4h and (2n-1) c_P / 4h for one layer.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "railvib/ground/layered_ground.hpp"
#include "railvib/ground/undamped_stiffness.hpp"
#include "railvib/types.hpp"

namespace railvib::ground {

/// @brief The secular function at one (kappa, omega): the mode count and det K.
struct SecularValue {
  int count = 0;       ///< N: modes at this kappa with frequency below omega (= negative eigenvalues of K)
  int sign = 1;        ///< sign of det K, (-1)^count
  Real log_abs = 0.0;  ///< ln |det K| (det K in the units of the stiffnesses [N/m^3]^dofs)
};

/// @brief The pole-free secular function of an undamped layered ground (see the file comment).
/// Loss factors are ignored: the modes are those of the undamped ground.
class SecularFunction {
 public:
  explicit SecularFunction(const LayeredGround& ground) : layers_(ground.layers()), halfspace_(ground.halfspace()) {}

  bool has_halfspace() const { return halfspace_.has_value(); }
  const std::vector<Layer>& layers() const { return layers_; }
  const std::optional<Material>& halfspace() const { return halfspace_; }

  /// @brief kappa_b: the smallest trapped wavenumber, k_S of the half-space (computed as in
  /// the half-space stiffness, so the two agree to the last bit), or 0 over a rigid base.
  Real trapped_wavenumber_bound(Real omega) const {
    if (!halfspace_) return 0.0;
    return std::sqrt(halfspace_->density * omega * omega / halfspace_->shear_modulus());
  }

  /// @brief Sublayers per layer so that no clamped sublayer resonates below omega for any
  /// kappa >= kappa_min: m_j >= h_j sqrt(k_S^2 - kappa_min^2) / (0.9 pi).
  std::vector<int> sublayers(Real kappa_min, Real omega) const {
    std::vector<int> m(layers_.size(), 1);
    for (std::size_t j = 0; j < layers_.size(); ++j) {
      const Material& mat = layers_[j].material;
      const Real excess = mat.density * omega * omega / mat.shear_modulus() - kappa_min * kappa_min;
      if (excess <= 0.0) continue;
      const Real needed = layers_[j].thickness * std::sqrt(excess) / (0.9 * pi);
      if (!(needed < 1e7)) throw std::invalid_argument("frequency too high for the dispersion analysis of this ground");
      m[j] = std::max(1, static_cast<int>(std::ceil(needed)));
    }
    return m;
  }

  /// @brief N and det K at (kappa, omega) with the given sublayers (see sublayers()).
  /// kappa >= trapped_wavenumber_bound(omega) over a half-space.
  SecularValue operator()(Real kappa, Real omega, const std::vector<int>& sub) const {
    SecularValue v;
    Matrix2r below = Matrix2r::Zero();
    bool rigid_below = !halfspace_;
    if (halfspace_) below = undamped_halfspace_stiffness(*halfspace_, kappa, omega);
    for (std::size_t jj = layers_.size(); jj-- > 0;) {
      const Matrix4r K = undamped_layer_stiffness(layers_[jj].material, layers_[jj].thickness / sub[jj], kappa, omega);
      const Matrix2r K11 = K.topLeftCorner<2, 2>(), K12 = K.topRightCorner<2, 2>();
      const Matrix2r K21 = K.bottomLeftCorner<2, 2>(), K22 = K.bottomRightCorner<2, 2>();
      for (int s = 0; s < sub[jj]; ++s) {
        if (rigid_below) {  // the base dofs are fixed: only the top block remains
          below = K11;
          rigid_below = false;
          continue;
        }
        const Matrix2r P = K22 + below;
        const Real det = accumulate(P, v);
        // below <- K11 - K12 P^{-1} K21 with the explicit 2x2 inverse
        Matrix2r P_inverse;
        P_inverse << P(1, 1), -P(0, 1), -P(1, 0), P(0, 0);
        P_inverse /= det;
        below = K11 - K12 * P_inverse * K21;
      }
    }
    accumulate(below, v);
    return v;
  }

  /// @brief Same with the sublayers for kappa_min = kappa.
  SecularValue operator()(Real kappa, Real omega) const { return (*this)(kappa, omega, sublayers(kappa, omega)); }

 private:
  /// Adds a symmetric 2x2 pivot to the count and the determinant; returns its determinant
  /// (an exactly zero pivot, a measure-zero event, is nudged to the smallest normal number so
  /// that the elimination continues with the right sign pattern).
  static Real accumulate(const Matrix2r& P, SecularValue& v) {
    const Real off = 0.5 * (P(0, 1) + P(1, 0));
    Real det = P(0, 0) * P(1, 1) - off * off;
    if (det == 0.0) det = std::numeric_limits<Real>::min();
    if (det < 0.0) {
      v.count += 1;  // one negative eigenvalue
      v.sign = -v.sign;
    } else if (P(0, 0) + P(1, 1) < 0.0) {
      v.count += 2;  // both negative (the sign of det is unchanged)
    }
    v.log_abs += std::log(std::abs(det));
    return det;
  }

  std::vector<Layer> layers_;
  std::optional<Material> halfspace_;
};

/// @brief Rayleigh-wave speed [m/s] of a homogeneous half-space: the root x = (c/c_S)^2 in
/// (0, 1) of (2 - x)^2 - 4 sqrt(1 - q x) sqrt(1 - x), q = (c_S/c_P)^2, by bisection (the
/// function is negative just above the trivial root x = 0 and equals 1 at x = 1).
inline Real rayleigh_wave_speed(const Material& m) {
  const Real q = m.shear_to_p_modulus_ratio();
  const auto f = [q](Real x) { return (2.0 - x) * (2.0 - x) - 4.0 * std::sqrt(1.0 - q * x) * std::sqrt(1.0 - x); };
  Real lo = 1e-6, hi = 1.0 - 1e-15;
  for (int i = 0; i < 200 && hi - lo > 1e-17; ++i) {
    const Real mid = 0.5 * (lo + hi);
    (f(mid) > 0.0 ? hi : lo) = mid;
  }
  return m.shear_wave_speed() * std::sqrt(0.5 * (lo + hi));
}

/// @brief The result of dispersion_curves().
struct DispersionCurves {
  std::vector<Real> omega;         ///< angular frequencies as given [rad/s]
  Eigen::MatrixXd phase_velocity;  ///< (n_omega, n_modes) [m/s]; NaN where the mode does not exist
  std::vector<int> mode_count;     ///< number of trapped modes at each omega (may exceed n_modes)
  /// Cut-on angular frequency of each mode [rad/s]: 0 for the fundamental over a half-space;
  /// NaN if the mode does not cut on at or below the largest omega given.
  std::vector<Real> cut_on;
  long evaluations = 0;            ///< secular-function evaluations used (diagnostics)
};

namespace detail {

/// Brent's method (Brent 1973, "zero") for f(a), f(b) of opposite signs; stops when the
/// bracket is below 2 eps |x| + rel_tol |x|. f returns a finite real. Ends of equal sign
/// (only after a failed isolation, i.e. a multiple root where the ends meet) give the midpoint.
template <class F>
Real brent_root(F&& f, Real a, Real fa, Real b, Real fb, Real rel_tol) {
  constexpr Real eps = std::numeric_limits<Real>::epsilon();
  if (fa == 0.0) return a;
  if ((fa > 0.0) == (fb > 0.0)) return 0.5 * (a + b);
  Real c = a, fc = fa, d = b - a, e = d;
  for (int iteration = 0; iteration < 300; ++iteration) {
    if ((fb > 0.0) == (fc > 0.0)) {
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {
      a = b;
      b = c;
      c = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const Real tol = 2.0 * eps * std::abs(b) + 0.5 * rel_tol * std::abs(b);
    const Real m = 0.5 * (c - b);
    if (std::abs(m) <= tol || fb == 0.0) return b;
    if (std::abs(e) < tol || std::abs(fa) <= std::abs(fb)) {
      d = e = m;
    } else {
      Real p, qq;
      const Real s = fb / fa;
      if (a == c) {  // secant
        p = 2.0 * m * s;
        qq = 1.0 - s;
      } else {  // inverse quadratic interpolation
        const Real t = fa / fc, r = fb / fc;
        p = s * (2.0 * m * t * (t - r) - (b - a) * (r - 1.0));
        qq = (t - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0.0) qq = -qq; else p = -p;
      if (2.0 * p < std::min(3.0 * m * qq - std::abs(tol * qq), std::abs(e * qq))) {
        e = d;
        d = p / qq;
      } else {
        d = e = m;
      }
    }
    a = b;
    fa = fb;
    b += std::abs(d) > tol ? d : (m > 0.0 ? tol : -tol);
    fb = f(b);
  }
  return b;
}

/// A point of a bracket: kappa (or omega) and the secular value there.
struct Sample {
  Real x = 0.0;
  SecularValue v;
};

/// sign(det) * exp(ln|det| - reference), the exponent clamped so that it stays finite
/// (only the sign matters far from the root; near it the exponent is moderate).
inline Real scaled_value(const SecularValue& v, Real reference) {
  const Real exponent = std::clamp(v.log_abs - reference, -700.0, 700.0);
  return v.sign * std::exp(exponent);
}

class DispersionSolver {
 public:
  DispersionSolver(const LayeredGround& ground, int n_modes, Real tolerance)
      : secular_(ground), n_modes_(n_modes), tolerance_(tolerance), history_(n_modes) {
    Real slowest = std::numeric_limits<Real>::infinity();
    for (const auto& layer : secular_.layers()) slowest = std::min(slowest, layer.material.shear_wave_speed());
    if (secular_.halfspace()) slowest = std::min(slowest, secular_.halfspace()->shear_wave_speed());
    c_floor_ = 0.5 * slowest;
  }

  long evaluations() const { return evaluations_; }

  /// Phase velocities of the first n_modes modes at omega > 0 (NaN where absent); returns
  /// the number of trapped modes. Call with ascending omega (continuity is then exploited).
  int solve(Real omega, Real* phase_velocity) {
    const Real kb = secular_.trapped_wavenumber_bound(omega);
    const std::vector<int> sub = secular_.sublayers(kb, omega);
    const auto eval = [&](Real kappa) {
      ++evaluations_;
      return Sample{kappa, secular_(kappa, omega, sub)};
    };
    const Sample boundary = eval(kb);
    const int total = boundary.v.count;
    const int found = std::min(total, n_modes_);
    std::optional<Sample> upper;  // a point with count == n (mode n lies below it in kappa)
    for (int n = 0; n < found; ++n) {
      Sample lo = boundary;  // count >= n + 1
      std::optional<Sample> hi = upper;  // count <= n
      const auto consider = [&](Real kappa) {
        if (!(kappa > lo.x) || (hi && !(kappa < hi->x))) return;
        const Sample s = eval(kappa);
        if (s.v.count >= n + 1) lo = s; else hi = s;
      };
      Real predicted = 0.0, width = 0.0;
      if (predict(n, omega, predicted, width)) {
        const Real kp = omega / predicted;
        consider(kp / (1.0 + width));
        consider(kp * (1.0 + width));
        // Widen geometrically around the prediction until the root is bracketed (a side is
        // settled once a point of the right count lies within the window, or the window
        // passes the hard limit: kappa_b below, the previous mode's bracket above).
        for (Real step = width; step < 1e12; step *= 4.0) {
          const bool need_lo = lo.x < kp / (1.0 + step);
          const bool need_hi = !hi || hi->x > kp * (1.0 + step);
          if (!need_lo && !need_hi) break;
          if (need_lo) consider(kp / (1.0 + step));
          if (need_hi) consider(kp * (1.0 + step));
        }
      }
      if (!hi) hi = lowest_phase_velocity_sample(omega, sub, n, lo.x);
      // Isolate: counts exactly n + 1 and n at the ends (bisection on the count).
      while (!(lo.v.count == n + 1 && hi->v.count == n)) {
        const Real mid = 0.5 * (lo.x + hi->x);
        if (!(mid > lo.x && mid < hi->x)) break;  // a multiple root: the ends coincide
        const Sample s = eval(mid);
        if (s.v.count >= n + 1) lo = s; else hi = s;
      }
      const Real reference = std::max(lo.v.log_abs, hi->v.log_abs);
      Sample best_lo = lo;  // the largest kappa seen with count n + 1
      const auto f = [&](Real kappa) {
        const Sample s = eval(kappa);
        if (s.v.count == n + 1 && kappa > best_lo.x) best_lo = s;
        return scaled_value(s.v, reference);
      };
      const Real root = brent_root(f, lo.x, scaled_value(lo.v, reference), hi->x, scaled_value(hi->v, reference),
                                   tolerance_);
      phase_velocity[n] = omega / root;
      record(n, omega, phase_velocity[n]);
      upper = best_lo;
    }
    for (int n = found; n < n_modes_; ++n) {
      phase_velocity[n] = std::numeric_limits<Real>::quiet_NaN();
      history_[n].clear();
    }
    return total;
  }

  /// N along the cut-on line: kappa = kappa_b(omega) (c = c_S of the half-space), or
  /// kappa = 0 over a rigid base; `sub` must be valid at the largest omega used.
  Sample ray(Real omega, const std::vector<int>& sub) {
    ++evaluations_;
    return Sample{omega, secular_(secular_.trapped_wavenumber_bound(omega), omega, sub)};
  }

  /// Cut-on of mode n between omega_lo (count <= n) and omega_hi (count >= n + 1).
  Real cut_on(int n, Real omega_lo, Real omega_hi) {
    // Along the ray k_S^2 - kappa_b^2 grows with omega: sublayers valid at omega_hi are valid below.
    const std::vector<int> sub = secular_.sublayers(secular_.trapped_wavenumber_bound(omega_hi), omega_hi);
    Sample lo = ray(omega_lo, sub), hi = ray(omega_hi, sub);
    for (int i = 0; i < 2000 && lo.v.count > n; ++i) lo = ray(lo.x * 0.5, sub);
    while (!(lo.v.count == n && hi.v.count == n + 1)) {
      const Real mid = 0.5 * (lo.x + hi.x);
      if (!(mid > lo.x && mid < hi.x)) break;
      const Sample s = ray(mid, sub);
      if (s.v.count >= n + 1) hi = s; else lo = s;
    }
    const Real reference = std::max(lo.v.log_abs, hi.v.log_abs);
    const auto f = [&](Real omega) { return scaled_value(ray(omega, sub).v, reference); };
    return brent_root(f, lo.x, scaled_value(lo.v, reference), hi.x, scaled_value(hi.v, reference), tolerance_);
  }

  /// A point beyond min_kappa with count <= n: the trial lowest phase velocity c_floor
  /// (half the slowest shear speed to start with), halved until the count allows.
  Sample lowest_phase_velocity_sample(Real omega, const std::vector<int>& sub, int n, Real min_kappa) {
    for (int i = 0; i < 200; ++i) {
      ++evaluations_;
      const Real kappa = omega / c_floor_;
      const SecularValue v = secular_(kappa, omega, sub);
      if (v.count <= n && kappa > min_kappa) return Sample{kappa, v};
      c_floor_ *= 0.5;
    }
    throw std::runtime_error("dispersion: no lower bound of the phase velocities found");
  }

 private:
  struct Point {
    Real omega, c;
  };

  /// Prediction of mode n's phase velocity at omega from the previous frequencies, and a
  /// relative half-width of the trial bracket (in kappa).
  bool predict(int n, Real omega, Real& c, Real& width) const {
    const auto& h = history_[n];
    if (h.empty()) return false;
    const Real floor_width = std::max(50.0 * tolerance_, 1e-9);
    if (h.size() == 1) {
      c = h[0].c;
      width = 0.02;
      return true;
    }
    const Point& p1 = h[h.size() - 1];
    const Point& p0 = h[h.size() - 2];
    const Real linear = p1.c + (p1.c - p0.c) * (omega - p1.omega) / (p1.omega - p0.omega);
    if (h.size() == 2) {
      c = linear;
      width = std::max(2.0 * std::abs(linear - p1.c) / p1.c, floor_width);
    } else {
      const Point& pm = h[h.size() - 3];
      // Lagrange interpolation through the last three points, evaluated at omega
      const Real l0 = (omega - p0.omega) * (omega - p1.omega) / ((pm.omega - p0.omega) * (pm.omega - p1.omega));
      const Real l1 = (omega - pm.omega) * (omega - p1.omega) / ((p0.omega - pm.omega) * (p0.omega - p1.omega));
      const Real l2 = (omega - pm.omega) * (omega - p0.omega) / ((p1.omega - pm.omega) * (p1.omega - p0.omega));
      const Real quadratic = l0 * pm.c + l1 * p0.c + l2 * p1.c;
      c = quadratic;
      width = std::max(2.0 * std::abs(quadratic - linear) / p1.c, floor_width);
    }
    width = std::min(width, 0.5);
    if (!(c > 0.0) || !std::isfinite(c)) return false;
    return true;
  }

  void record(int n, Real omega, Real c) {
    auto& h = history_[n];
    if (!h.empty() && h.back().omega == omega) return;
    if (h.size() == 3) h.erase(h.begin());
    h.push_back({omega, c});
  }

  SecularFunction secular_;
  int n_modes_;
  Real tolerance_;
  std::vector<std::vector<Point>> history_;
  Real c_floor_;
  long evaluations_ = 0;
};

}  // namespace detail

/// @brief Phase velocities of the first n_modes Rayleigh-type modes of the undamped ground
/// at each omega (see the file comment), and the cut-on frequency of each mode.
/// @param omega angular frequencies [rad/s], finite and >= 0, any order. At omega = 0 the
/// low-frequency limit is returned: over a half-space one mode at its Rayleigh speed, over
/// a rigid base none.
/// @param n_modes >= 1
/// @param tolerance relative accuracy of each root, in (0, 1e-3]
/// @throws std::invalid_argument naming the offending argument
inline DispersionCurves dispersion_curves(const LayeredGround& ground, const std::vector<Real>& omega, int n_modes,
                                          Real tolerance = 1e-10) {
  if (n_modes < 1) throw std::invalid_argument("n_modes must be >= 1, got " + std::to_string(n_modes));
  if (!(tolerance > 0.0 && tolerance <= 1e-3))
    throw std::invalid_argument("tolerance must be in (0, 1e-3], got " + std::to_string(tolerance));
  for (Real w : omega)
    if (!std::isfinite(w) || w < 0.0)
      throw std::invalid_argument("frequency must be finite and >= 0 everywhere, got " + std::to_string(w));

  DispersionCurves out;
  out.omega = omega;
  const std::size_t count = omega.size();
  out.phase_velocity = Eigen::MatrixXd::Constant(count, n_modes, std::numeric_limits<Real>::quiet_NaN());
  out.mode_count.assign(count, 0);
  out.cut_on.assign(n_modes, std::numeric_limits<Real>::quiet_NaN());

  std::vector<std::size_t> order(count);
  for (std::size_t i = 0; i < count; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return omega[a] < omega[b]; });

  detail::DispersionSolver solver(ground, n_modes, tolerance);
  const bool half = ground.halfspace().has_value();
  std::vector<Real> row(n_modes);
  for (std::size_t r = 0; r < count; ++r) {
    const std::size_t i = order[r];
    if (r > 0 && omega[order[r - 1]] == omega[i]) {  // a repeated frequency: copy
      out.phase_velocity.row(i) = out.phase_velocity.row(order[r - 1]);
      out.mode_count[i] = out.mode_count[order[r - 1]];
      continue;
    }
    if (omega[i] == 0.0) {
      if (half) {
        out.mode_count[i] = 1;
        out.phase_velocity(i, 0) = rayleigh_wave_speed(*ground.halfspace());
      }
      continue;
    }
    out.mode_count[i] = solver.solve(omega[i], row.data());
    for (int n = 0; n < n_modes; ++n) out.phase_velocity(i, n) = row[n];
  }

  // Cut-on frequencies, bracketed by the mode counts on the (sorted) grid.
  for (int n = 0; n < n_modes; ++n) {
    if (n == 0 && half) {
      out.cut_on[0] = 0.0;
      continue;
    }
    Real previous = 0.0;  // the last positive frequency with at most n modes (0: none yet)
    for (std::size_t r = 0; r < count; ++r) {
      const std::size_t i = order[r];
      if (omega[i] == 0.0) continue;
      if (out.mode_count[i] > n) {
        out.cut_on[n] = solver.cut_on(n, previous > 0.0 ? previous : 0.5 * omega[i], omega[i]);
        break;
      }
      previous = omega[i];
    }
  }
  out.evaluations = solver.evaluations();
  return out;
}

}  // namespace railvib::ground
