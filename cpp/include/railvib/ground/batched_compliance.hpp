#pragma once
/// @file batched_compliance.hpp
/// @brief G(kappa, omega) at many wavenumbers of one frequency at once, in lanes of four
/// (structure of arrays, detail/complex_lanes.hpp): the kappa-tables' evaluator.
///
/// The same stiffness-matrix method as LayeredGround::AtFrequency::surface_compliance(), step
/// for step (the half-space's stiffness, then each layer condensed on what lies below it,
/// layer_stiffness_matrix.hpp and layered_ground_stiffness.hpp), with four wavenumbers in
/// every operation. Two things make lanes differ where the scalar code branches:
/// - The layer's basis (centred, travelling or mixed, with the static combination or not; the
///   near or far form of the exponential's divided difference) depends on kappa. Each layer
///   is therefore evaluated in stages: its vertical wavenumbers for all the wavenumbers of the
///   batch, each wavenumber's basis from them, then the wavenumbers grouped by basis and each
///   group in lanes of four (the last lanes of a group repeat its last wavenumber), the
///   stiffness below gathered and the stiffness above scattered by index.
/// - The pivot pair of the condensation is chosen per lane and its columns gathered per lane.
/// Branches of the scalar code inside a formula (series or closed form of sinh(z)/z and of
/// the divided difference of sinh) are computed for all four lanes and selected per lane.
///
/// Accuracy: the arithmetic is the scalar one (complex_lanes.hpp); only exp, sin and cos
/// (polynomials, within an ulp or two of libm's) and sinh(z)/z (its series used up to
/// |z|_1 < 1 instead of 0.25) differ, so G agrees with the scalar path to ~1e-15 relative
/// (tests/cpp/test_batched_compliance.cpp measures it over the kappa-tables' range).
/// kappa = omega = 0 (the static uniform load) is left to the scalar path.

#include <algorithm>
#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

#include "railvib/detail/complex_lanes.hpp"
#include "railvib/ground/layered_ground.hpp"
#include "railvib/ground/vertical_wavenumbers.hpp"
#include "railvib/types.hpp"

namespace railvib::ground {

namespace batched {

using railvib::detail::CL;
using railvib::detail::lanes;
using railvib::detail::RL;

/// The state (U, W, T_x, T_z) at one face, in lanes.
struct State {
  CL u, w, tx, tz;
};
inline State mirror(const State& s) { return {s.u, -s.w, -s.tx, s.tz}; }
inline State operator*(const State& s, const CL& f) { return {s.u * f, s.w * f, s.tx * f, s.tz * f}; }
inline State operator+(const State& a, const State& b) { return {a.u + b.u, a.w + b.w, a.tx + b.tx, a.tz + b.tz}; }
struct Solution {
  State top, bottom;
};

/// decaying_root() in lanes: sqrt((kappa - k)(kappa + k)) on Re >= 0, the imaginary axis
/// taken with the sign of omega.
inline CL decaying_root(const RL& kappa, Complex k, Real omega) {
  CL o;
  const Real kr = k.real(), ki = k.imag(), sign = omega < 0.0 ? -1.0 : 1.0;
  for (int l = 0; l < lanes; ++l) {
    const Real x1 = kappa.v[l] - kr, y1 = -ki, x2 = kappa.v[l] + kr, y2 = ki;
    const Real x = x1 * x2 - y1 * y2, y = x1 * y2 + y1 * x2;
    // principal_sqrt(), without its branches
    const Real r = std::sqrt(x * x + y * y);
    const Real t = std::sqrt(0.5 * (r + std::abs(x)));
    const bool right = x >= 0.0;
    const Real other = (right ? y : std::abs(y)) / (2.0 * t);
    // r = 0: the root 0 (t = 0 made `other` 0/0). Re >= 0 by construction, so the scalar
    // code's flip of a negative real part never applies.
    const Real re = r == 0.0 ? 0.0 : (right ? t : other);
    const Real im = r == 0.0 ? 0.0 : (right ? other : std::copysign(t, y));
    o.re[l] = re;
    o.im[l] = re == 0.0 ? std::abs(im) * sign : im;
  }
  return o;
}

/// The layer's basis (layer_solutions()), one per lane group.
enum class Basis : unsigned char {
  centred,                  ///< both waves centred
  centred_static,           ///< both centred, with the static combination (k_S < kappa)
  travelling_near,          ///< both travelling, exp's divided difference in its near form
  travelling_far,           ///< both travelling, the plain quotient
  travelling_p_centred_s,   ///< mixed
  centred_p_travelling_s,   ///< mixed
};
inline constexpr int basis_count = 6;

/// layer_solutions()'s choice of basis for one wavenumber.
inline Basis basis_of(Real h, Real kappa, Complex a, Complex b, Real ks2_modulus) {
  const Real reach_p = a.real() * h, reach_s = b.real() * h;
  if (reach_p <= 2.0 && reach_s <= 2.0) return ks2_modulus < kappa * kappa ? Basis::centred_static : Basis::centred;
  if (reach_p >= 0.5 && reach_s >= 0.5)
    return railvib::detail::magnitude_l1(0.5 * (a - b) * h) < 0.5 ? Basis::travelling_near : Basis::travelling_far;
  return reach_p > reach_s ? Basis::travelling_p_centred_s : Basis::centred_p_travelling_s;
}

/// What a layer's basis needs of its material at this frequency.
struct LayerWaves {
  RL k;      // kappa
  CL a, b;   // alpha, nu
  CL zeta;   // 2 kappa^2 - k_S^2
  Complex mu, ks2;
  Real q;
};

/// cosh(x) and s sinh(x)/x (CentredValues::hyperbolic(); |Re x| <= 1 here): the series of
/// sinh(x)/x where |x|_1 < 1, each form computed only if a lane needs it.
inline void hyperbolic(const CL& x, Real s, CL& cosh_x, CL& sinh_x_over) {
  CL e, inverse;
  railvib::detail::exp_pair(x, e, inverse);
  cosh_x = 0.5 * (e + inverse);
  bool small[lanes];
  bool any_small = false, all_small = true;
  const RL size = railvib::detail::magnitude_l1(x);
  for (int l = 0; l < lanes; ++l) {
    small[l] = size.v[l] < 1.0;
    any_small = any_small || small[l];
    all_small = all_small && small[l];
  }
  if (all_small) {
    sinh_x_over = s * railvib::detail::sinhc_series(x);
    return;
  }
  const CL closed = s * ((0.5 * (e - inverse)) / x);
  sinh_x_over = any_small ? railvib::detail::select(small, s * railvib::detail::sinhc_series(x), closed) : closed;
}

/// (sinh(a s)/a - sinh(b s)/b) / (a^2 - b^2) (sinh_over_divided_difference()); Na, Nb are
/// s sinh(a s)/(a s) and s sinh(b s)/(b s).
inline CL sinh_over_divided_difference(const CL& a, const CL& b, Real s, const CL& Na, const CL& Nb) {
  const RL ma = railvib::detail::modulus(a), mb = railvib::detail::modulus(b);
  bool series[lanes], active[lanes];
  bool any = false;
  for (int l = 0; l < lanes; ++l) {
    series[l] = active[l] = std::max(ma.v[l], mb.v[l]) * std::abs(s) <= 3.0;
    any = any || series[l];
  }
  const CL direct = (Na - Nb) / ((a - b) * (a + b));
  if (!any) return direct;
  const CL x1 = a * a, x2 = b * b;
  const Real s2 = s * s;
  CL h = CL::all(1.0), x2_power = CL::all(1.0);
  Real coefficient = s * s2 / 6.0;
  CL sum = coefficient * h;
  for (int n = 2; n < 40 && any; ++n) {
    x2_power = x2_power * x2;
    h = x1 * h + x2_power;
    coefficient *= s2 / (Real(2 * n) * Real(2 * n + 1));
    const CL term = coefficient * h;
    const CL next = sum + term;
    sum = railvib::detail::select(active, next, sum);
    const RL t = railvib::detail::magnitude_l1(term), m = railvib::detail::magnitude_l1(sum);
    any = false;
    for (int l = 0; l < lanes; ++l) {
      active[l] = active[l] && !(t.v[l] < 1e-17 * m.v[l]);
      any = any || active[l];
    }
  }
  return railvib::detail::select(series, sum, direct);
}

/// layer_solutions() in lanes, every lane with the basis `basis`.
inline std::array<Solution, 4> layer_solutions(Basis basis, Real h, const LayerWaves& w) {
  const RL& k = w.k;
  const CL &a = w.a, &b = w.b, &zeta = w.zeta;
  const Complex mu = w.mu;
  const Real q = w.q, s = 0.5 * h;
  const CL kc = CL::real(k);
  std::array<Solution, 4> out;

  const auto vP = [&] { return State{kc, -a, (-2.0 * mu * k) * a, mu * zeta}; };
  const auto vS = [&] { return State{b, CL::real(-k), -mu * zeta, (2.0 * mu * k) * b}; };
  // The centred columns (layer_stiffness_matrix.hpp), at the top (odd parts negated) and bottom.
  const auto P_even = [&](const CL& Ca, const CL& Na) {
    return State{k * Ca, (a * a) * Na, ((((2.0 * mu * k) * a) * a) * Na), (mu * zeta) * Ca};
  };
  const auto P_odd = [&](const CL& Ca, const CL& Na) {
    return State{k * Na, Ca, (2.0 * mu * k) * Ca, (mu * zeta) * Na};
  };
  const auto S_even = [&](const CL& Cb, const CL& Nb) {
    return State{(b * b) * Nb, k * Cb, (mu * zeta) * Cb, ((((2.0 * mu * k) * b) * b) * Nb)};
  };
  const auto S_odd = [&](const CL& Cb, const CL& Nb) {
    return State{Cb, k * Nb, (mu * zeta) * Nb, (2.0 * mu * k) * Cb};
  };
  const auto travelling = [&](const State& v, const CL& E) {
    const State bottom = v * E;
    return std::array<Solution, 2>{Solution{v, bottom}, Solution{mirror(bottom), mirror(v)}};
  };

  switch (basis) {
    case Basis::centred:
    case Basis::centred_static: {
      CL Ca, Na, Cb, Nb;
      hyperbolic(a * s, s, Ca, Na);
      hyperbolic(b * s, s, Cb, Nb);
      out[0] = {P_even(Ca, -Na), P_even(Ca, Na)};
      out[1] = {P_odd(Ca, -Na), P_odd(Ca, Na)};
      if (basis == Basis::centred) {
        out[2] = {S_even(Cb, -Nb), S_even(Cb, Nb)};
        out[3] = {S_odd(Cb, -Nb), S_odd(Cb, Nb)};
        break;
      }
      const CL dC = ((0.5 * s * s) * railvib::detail::sinhc(0.5 * (a + b) * s)) *
                    railvib::detail::sinhc(0.5 * (a - b) * s);
      const CL dN = sinh_over_divided_difference(a, b, s, Na, Nb);
      const Real r = 1.0 - q;
      const RL krr = (2.0 * k * k) * RL::all(r);
      // (P_even - kappa S_odd) / k_S^2 and (S_even - kappa P_odd) / k_S^2
      const auto static_p = [&](const CL& Nb_, const CL& dN_) {
        const CL X = ((a * a) * r) * dN_ - q * Nb_;
        return State{(r * k) * dC, X, (mu * k) * (2.0 * X + Nb_), mu * (krr * dC - Ca)};
      };
      const auto static_s = [&](const CL& Na_, const CL& dN_) {
        const CL Y = (((-b) * b) * r) * dN_ - Na_;
        return State{Y, (-r * k) * dC, mu * ((-krr) * dC - Cb), (mu * k) * (2.0 * Y + Na_)};
      };
      out[2] = {static_p(-Nb, -dN), static_p(Nb, dN)};
      out[3] = {static_s(-Na, -dN), static_s(Na, dN)};
      break;
    }
    case Basis::travelling_near:
    case Basis::travelling_far: {
      const CL Ea = railvib::detail::exp((-a) * h);
      const CL kb = k + b, ka = k + a;
      // (P - S) / k_S^2 at z = 0 (layer_stiffness_matrix.hpp)
      const State dPS{1.0 / kb, q / ka, mu * (CL::real(2.0 * q * k) / ka - 1.0), (mu * w.ks2) / (kb * kb)};
      CL difference;  // exp_divided_difference(a, b, h)
      if (basis == Basis::travelling_near)
        difference = ((-h) * railvib::detail::exp((-0.5 * (a + b)) * h)) * railvib::detail::sinhc(0.5 * (a - b) * h);
      else
        difference = (Ea - railvib::detail::exp((-b) * h)) / (a - b);
      const State Q_bottom = dPS * Ea + vS() * (((1.0 - q) / (a + b)) * difference);
      const auto p = travelling(vP(), Ea);
      out[0] = p[0];
      out[1] = p[1];
      out[2] = {dPS, Q_bottom};
      out[3] = {mirror(Q_bottom), mirror(dPS)};
      break;
    }
    case Basis::travelling_p_centred_s: {
      CL Cb, Nb;
      hyperbolic(b * s, s, Cb, Nb);
      const auto p = travelling(vP(), railvib::detail::exp((-a) * h));
      out[0] = p[0];
      out[1] = p[1];
      out[2] = {S_even(Cb, -Nb), S_even(Cb, Nb)};
      out[3] = {S_odd(Cb, -Nb), S_odd(Cb, Nb)};
      break;
    }
    case Basis::centred_p_travelling_s: {
      CL Ca, Na;
      hyperbolic(a * s, s, Ca, Na);
      out[0] = {P_even(Ca, -Na), P_even(Ca, Na)};
      out[1] = {P_odd(Ca, -Na), P_odd(Ca, Na)};
      const auto v = travelling(vS(), railvib::detail::exp((-b) * h));
      out[2] = v[0];
      out[3] = v[1];
      break;
    }
  }
  return out;
}

/// A 2x2 stiffness in lanes, entries K00, K01, K10, K11.
using Stiffness = std::array<CL, 4>;

/// K = F D^{-1} from D^T K^T = F^T by the explicit inverse (railvib::detail::solve for 2x2).
inline Stiffness force_over_displacement(const CL (&D)[2][2], const CL (&F)[2][2]) {
  const CL inverse_det = 1.0 / (D[0][0] * D[1][1] - D[1][0] * D[0][1]);
  Stiffness K;
  for (int c = 0; c < 2; ++c) {
    K[2 * c] = (D[1][1] * F[c][0] - D[1][0] * F[c][1]) * inverse_det;
    K[2 * c + 1] = (D[0][0] * F[c][1] - D[0][1] * F[c][0]) * inverse_det;
  }
  return K;
}

/// halfspace_stiffness() in lanes.
inline Stiffness halfspace_stiffness(const LayerWaves& w) {
  const RL& k = w.k;
  const Complex mu = w.mu;
  const CL ka = k + w.a, kb = k + w.b;
  const CL D[2][2] = {{CL::real(k), 1.0 / kb}, {-w.a, w.q / ka}};
  const CL T[2][2] = {{(-2.0 * mu * k) * w.a, mu * (CL::real(2.0 * w.q * k) / ka - 1.0)},
                      {mu * w.zeta, (mu * w.ks2) / (kb * kb)}};
  Stiffness K = force_over_displacement(D, T);
  for (CL& entry : K) entry = -entry;
  return K;
}

/// stiffness_through_layer() in lanes: the layer's basis condensed on the stiffness below
/// (null: a rigid base).
inline Stiffness stiffness_through_layer(const std::array<Solution, 4>& basis, const Stiffness* below) {
  CL E[2][4], top_displacement[2][4], top_force[2][4];
  for (int j = 0; j < 4; ++j) {
    const State& b = basis[j].bottom;
    const State& t = basis[j].top;
    if (below) {
      const Stiffness& K = *below;
      E[0][j] = b.tx + (K[0] * b.u + K[1] * b.w);
      E[1][j] = b.tz + (K[2] * b.u + K[3] * b.w);
    } else {
      E[0][j] = b.u;
      E[1][j] = b.w;
    }
    top_displacement[0][j] = t.u;
    top_displacement[1][j] = t.w;
    top_force[0][j] = -t.tx;
    top_force[1][j] = -t.tz;
  }
  static constexpr int pairs[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                      {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
  int best[lanes] = {};
  Real largest[lanes];
  for (int l = 0; l < lanes; ++l) largest[l] = -1.0;
  for (int p = 0; p < 6; ++p) {
    const int i = pairs[p][0], j = pairs[p][1];
    const RL size = railvib::detail::magnitude_l1(E[0][i] * E[1][j] - E[0][j] * E[1][i]);
    for (int l = 0; l < lanes; ++l)
      if (size.v[l] > largest[l]) {
        largest[l] = size.v[l];
        best[l] = p;
      }
  }
  // The columns (i, j, k, l) of the pivot pair and the rest, gathered per lane.
  CL e[2][4], d[2][4], f[2][4];
  for (int l = 0; l < lanes; ++l)
    for (int slot = 0; slot < 4; ++slot) {
      const int column = pairs[best[l]][slot];
      for (int row = 0; row < 2; ++row) {
        e[row][slot].re[l] = E[row][column].re[l];
        e[row][slot].im[l] = E[row][column].im[l];
        d[row][slot].re[l] = top_displacement[row][column].re[l];
        d[row][slot].im[l] = top_displacement[row][column].im[l];
        f[row][slot].re[l] = top_force[row][column].re[l];
        f[row][slot].im[l] = top_force[row][column].im[l];
      }
    }
  // coefficients (c_i, c_j) = -X (c_k, c_l), X = pivot^{-1} rest
  const CL inverse_det = 1.0 / (e[0][0] * e[1][1] - e[0][1] * e[1][0]);
  CL X[2][2];
  for (int c = 0; c < 2; ++c) {
    X[0][c] = (e[1][1] * e[0][2 + c] - e[0][1] * e[1][2 + c]) * inverse_det;
    X[1][c] = (e[0][0] * e[1][2 + c] - e[1][0] * e[0][2 + c]) * inverse_det;
  }
  CL D[2][2], F[2][2];
  for (int row = 0; row < 2; ++row)
    for (int c = 0; c < 2; ++c) {
      D[row][c] = d[row][2 + c] - d[row][0] * X[0][c] - d[row][1] * X[1][c];
      F[row][c] = f[row][2 + c] - f[row][0] * X[0][c] - f[row][1] * X[1][c];
    }
  return force_over_displacement(D, F);
}

}  // namespace batched

/// @brief G(kappa, omega) of a layered ground at one omega for a batch of wavenumbers (the
/// file comment). Holds scratch space reused between calls: one evaluator per thread.
class BatchedCompliance {
 public:
  BatchedCompliance(const LayeredGround& ground, Real omega) : ground_(&ground), scalar_(ground, omega) {
    for (const auto& layer : ground.layers()) layers_.emplace_back(layer.material, omega);
    if (ground.halfspace()) halfspace_.emplace(*ground.halfspace(), omega);
  }
  Real omega() const { return scalar_.omega(); }

  /// @brief out[i] = G(kappa[i], omega) [m^3/N] for i < n, kappa [rad/m] >= 0; +inf at the
  /// singular point and on an exact pole, as surface_compliance().
  void evaluate(const Real* kappa, std::size_t n, Complex* out) {
    using namespace batched;
    if (n == 0) return;
    const Real omega = scalar_.omega();
    const std::size_t blocks = (n + lanes - 1) / lanes, padded = blocks * lanes;
    kappa_.assign(padded, kappa[n - 1]);
    std::copy(kappa, kappa + n, kappa_.begin());
    stiffness_.resize(blocks);
    const auto load_kappa = [&](const std::size_t* index) {
      RL k;
      for (int l = 0; l < lanes; ++l) k.v[l] = kappa_[index[l]];
      return k;
    };
    const auto waves = [&](const MaterialAtFrequency& m, const RL& k) {
      LayerWaves w;
      w.k = k;
      w.a = decaying_root(k, m.kp, omega);
      w.b = decaying_root(k, m.ks, omega);
      w.zeta = CL::real(2.0 * k * k) - CL::all(m.ks2);
      w.mu = m.mu;
      w.ks2 = m.ks2;
      w.q = m.q;
      return w;
    };
    // Stiffness below each wavenumber, stored in blocks of lanes by wavenumber index.
    std::size_t index[lanes];
    bool have_below = false;
    if (halfspace_) {
      for (std::size_t block = 0; block < blocks; ++block) {
        for (int l = 0; l < lanes; ++l) index[l] = block * lanes + l;
        stiffness_[block] = halfspace_stiffness(waves(*halfspace_, load_kappa(index)));
      }
      have_below = true;
    }
    for (std::size_t j = layers_.size(); j-- > 0;) {
      const MaterialAtFrequency& m = layers_[j];
      const Real h = ground_->layers()[j].thickness;
      // each wavenumber's basis, then the wavenumbers grouped by basis (a counting sort)
      const Real ks2_modulus = std::abs(m.ks2);
      basis_.resize(n);
      std::array<std::size_t, basis_count + 1> start{};
      for (std::size_t block = 0; block < blocks; ++block) {
        for (int l = 0; l < lanes; ++l) index[l] = block * lanes + l;
        const RL k = load_kappa(index);
        const CL a = decaying_root(k, m.kp, omega), b = decaying_root(k, m.ks, omega);
        for (int l = 0; l < lanes && block * lanes + l < n; ++l) {
          const Basis basis = basis_of(h, k.v[l], a.at(l), b.at(l), ks2_modulus);
          basis_[block * lanes + l] = basis;
          ++start[static_cast<int>(basis) + 1];
        }
      }
      for (int g = 0; g < basis_count; ++g) start[g + 1] += start[g];
      order_.resize(n);
      std::array<std::size_t, basis_count> fill{};
      for (int g = 0; g < basis_count; ++g) fill[g] = start[g];
      for (std::size_t i = 0; i < n; ++i) order_[fill[static_cast<int>(basis_[i])]++] = i;
      above_.resize(blocks);
      for (int g = 0; g < basis_count; ++g) {
        for (std::size_t first = start[g]; first < start[g + 1]; first += lanes) {
          for (int l = 0; l < lanes; ++l) index[l] = order_[std::min(first + l, start[g + 1] - 1)];
          const LayerWaves w = waves(m, load_kappa(index));
          const auto basis = layer_solutions(static_cast<Basis>(g), h, w);
          Stiffness below;
          if (have_below) gather_(stiffness_, index, below);
          const Stiffness K = stiffness_through_layer(basis, have_below ? &below : nullptr);
          scatter_(K, index, above_);
        }
      }
      std::swap(stiffness_, above_);
      have_below = true;
    }
    // G = K_UU / det K
    for (std::size_t block = 0; block < blocks; ++block) {
      const Stiffness& K = stiffness_[block];
      const CL det = K[0] * K[3] - K[1] * K[2];
      const CL G = K[0] / det;
      for (int l = 0; l < lanes; ++l) {
        const std::size_t i = block * lanes + l;
        if (i >= n) break;
        if (kappa_[i] == 0.0 && omega == 0.0)
          out[i] = scalar_.surface_compliance(0.0);
        else if (det.re[l] == 0.0 && det.im[l] == 0.0)
          out[i] = Complex(std::numeric_limits<Real>::infinity(), 0.0);
        else
          out[i] = G.at(l);
      }
    }
  }

 private:
  using Blocks = std::vector<batched::Stiffness>;
  static void gather_(const Blocks& from, const std::size_t* index, batched::Stiffness& K) {
    for (int e = 0; e < 4; ++e)
      for (int l = 0; l < batched::lanes; ++l) {
        const auto& block = from[index[l] / batched::lanes][e];
        K[e].re[l] = block.re[index[l] % batched::lanes];
        K[e].im[l] = block.im[index[l] % batched::lanes];
      }
  }
  static void scatter_(const batched::Stiffness& K, const std::size_t* index, Blocks& to) {
    for (int e = 0; e < 4; ++e)
      for (int l = 0; l < batched::lanes; ++l) {
        auto& block = to[index[l] / batched::lanes][e];
        block.re[index[l] % batched::lanes] = K[e].re[l];
        block.im[index[l] % batched::lanes] = K[e].im[l];
      }
  }

  const LayeredGround* ground_;
  LayeredGround::AtFrequency scalar_;  // the static point kappa = omega = 0
  std::vector<MaterialAtFrequency> layers_;
  std::optional<MaterialAtFrequency> halfspace_;
  // scratch
  std::vector<Real> kappa_;
  Blocks stiffness_, above_;
  std::vector<batched::Basis> basis_;
  std::vector<std::size_t> order_;
};

}  // namespace railvib::ground
