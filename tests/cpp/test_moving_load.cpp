// The track condensation, the moving-load wavenumber integrals and their error estimate:
// direct solves, Fryba's closed form, a log-singular stand-in ground, the FFT line.
#include <atomic>
#include <memory>
#include <stdexcept>
#include <vector>

#include <Eigen/LU>

#include "check.hpp"
#include "railvib/ground/winkler_foundation.hpp"
#include "railvib/moving_load/moving_load_fft.hpp"
#include "railvib/track/track_ground_coupling.hpp"

using namespace railvib;
using namespace railvib::track;
using namespace railvib::moving_load;

namespace {

// Sheng et al. (2004) Table 3, per unit length of track.
TrackStack ballasted() {
  return TrackStack({StackNode{{EulerBeam{1.26e7, 120.0, 0.01}}, 0.0}, StackNode{{}, 490.0}, StackNode{{}, 0.0}},
                    {StackSpring{3.5e8, 0.15, 0.0}, StackSpring{3.15e8, 1.0, 1200.0}});
}

// A floating slab: rail / pad / slab beam + mass / bearing / base slab beam.
TrackStack floating_slab() {
  return TrackStack({StackNode{{EulerBeam{1.26e7, 120.0, 0.01}}, 0.0}, StackNode{{EulerBeam{1.11e8, 1500.0, 0.03}}, 200.0},
                     StackNode{{EulerBeam{5e8, 3000.0, 0.05}}, 0.0}},
                    {StackSpring{2e8, 0.25, 0.0}, StackSpring{5e7, 0.1, 50.0}});
}

std::shared_ptr<const TrackGroundCoupling> on_winkler(TrackStack t, Real k, Real c) {
  return std::make_shared<TrackGroundCoupling>(std::move(t), std::make_shared<ground::WinklerFoundation>(k, c));
}

// The roots of a complex polynomial sum_k a[k] beta^k (a.back() the leading one) by the
// Durand-Kerner iteration (all roots at once; quadratic convergence for simple roots), polished
// by Newton steps; the residual is checked by the callers' comparison.
std::vector<Complex> polynomial_roots(const std::vector<Complex>& a) {
  const std::size_t n = a.size() - 1;
  auto p = [&](Complex x) {
    Complex v = a[n];
    for (std::size_t k = n; k-- > 0;) v = v * x + a[k];
    return v / a[n];
  };
  // Start on a circle of the roots' scale |a0/an|^(1/n), at non-symmetric angles.
  const Real scale = std::pow(std::abs(a[0] / a[n]), 1.0 / static_cast<Real>(n));
  std::vector<Complex> r(n);
  for (std::size_t i = 0; i < n; ++i) r[i] = scale * std::polar(1.0, 0.4 + 2.0 * pi * static_cast<Real>(i) / n);
  for (int it = 0; it < 500; ++it)
    for (std::size_t i = 0; i < n; ++i) {
      Complex d = 1.0;
      for (std::size_t j = 0; j < n; ++j)
        if (j != i) d *= r[i] - r[j];
      r[i] -= p(r[i]) / d;
    }
  return r;
}

// Fryba's beam on a damped Winkler bed under a moving load exp(i Omega t) (moving frame; Omega =
// 0 by default, Fryba's constant load): w(xi) = (1/2pi) int exp(i beta xi) / P(beta) d beta with
// omega = Omega - beta c and P(beta) = EI beta^4 - m omega^2 + i c_d omega + k
//   = EI beta^4 - m c^2 beta^2 + (2 m Omega c - i c_d c) beta + k - m Omega^2 + i c_d Omega.
// Closed by residues: xi >= 0 in the upper half-plane, i sum exp(i r xi)/P'(r); xi < 0 the
// lower, -i sum.
Complex fryba(Real EI, Real m, Real k, Real cd, Real c, Real xi, Real Omega = 0.0) {
  const std::vector<Complex> a{Complex(k - m * Omega * Omega, cd * Omega), Complex(2.0 * m * Omega * c, -cd * c),
                               -m * c * c, 0.0, EI};
  Complex w = 0.0;
  for (const Complex r : polynomial_roots(a)) {
    const Complex dp = 4.0 * EI * r * r * r - 2.0 * m * c * c * r + a[1];
    if (xi >= 0.0 && r.imag() > 0.0) w += I * std::exp(I * r * xi) / dp;
    if (xi < 0.0 && r.imag() < 0.0) w -= I * std::exp(I * r * xi) / dp;
  }
  return w;
}

// A stand-in for a half-space: k_G(beta, omega) = k0 / log(1 + beta0/|beta|) + i omega c0 tends
// to 0 like 1/log(1/|beta|) at beta -> 0, omega = 0, as k_G of a static line load on a
// half-space does. It refuses the singular point itself and counts how often it was asked.
class LogSingularGround final : public ground::GroundUnderTrack {
 public:
  static constexpr Real k0 = 5e7, beta0 = 2.0, c0 = 1e5;
  mutable std::atomic<int> singular_requests{0};
  static Complex k_g(Real beta, Real omega) {
    const Real b = std::abs(beta);
    return Complex(b == 0.0 ? 0.0 : k0 / std::log1p(beta0 / b), omega * c0);
  }
  void stiffness(const Real* beta, const Real* omega, std::size_t n, Complex* out) const override {
    for (std::size_t i = 0; i < n; ++i) {
      if (beta[i] == 0.0 && omega[i] == 0.0) {
        ++singular_requests;
        throw std::logic_error("sampled k_G at beta = 0, omega = 0");
      }
      out[i] = k_g(beta[i], omega[i]);
    }
  }
  void displacement(const Real* beta, const Real* omega, std::size_t n, Real, Complex* out) const override {
    stiffness(beta, omega, n, out);
    for (std::size_t i = 0; i < n; ++i) out[i] = 1.0 / out[i];
  }
};

}  // namespace

TEST(condensation_matches_direct_solve) {
  // K_R = 1/u_0 and T_G = k_G u_{n-1} of the assembled system A u = e_0. 1e-11: rounding of a
  // small LU solve against the recursion, with the stiffness spread of ~1e4 between levels.
  for (const TrackStack& t : {ballasted(), floating_slab()})
    for (Real beta : {0.0, 0.3, 1.7, 12.0})
      for (Real omega : {-600.0, -31.4, 0.0, 31.4, 150.0, 600.0}) {
        const Complex kg(2e8, 3e7 * (omega > 0 ? 1 : -1));
        const Eigen::MatrixXcd A = t.assemble(beta, omega, kg);
        Eigen::VectorXcd e = Eigen::VectorXcd::Zero(A.rows());
        e(0) = 1.0;
        const Eigen::VectorXcd u = A.partialPivLu().solve(e);
        const CondensedTrack c = t.condense(beta, omega, kg);
        CHECK_NEAR(c.rail_stiffness, 1.0 / u(0), 1e-11);
        CHECK_NEAR(c.ground_force, kg * u(u.size() - 1), 1e-11);
      }
}

TEST(stack_and_winkler_validate) {
  CHECK_THROWS(TrackStack({StackNode{{}, 1.0}}, {}));
  CHECK_THROWS(TrackStack({StackNode{{EulerBeam{-1.0, 1.0, 0.0}}, 0.0}}, {}));
  CHECK_THROWS(TrackStack({StackNode{{EulerBeam{1.0, 1.0, 0.0}}, 0.0}, StackNode{{}, 1.0}}, {StackSpring{0.0, 0.1, 0.0}}));
  CHECK_THROWS(ground::WinklerFoundation(0.0, 1.0));
  CHECK_THROWS(ground::WinklerFoundation(1.0, -1.0));
  const ground::WinklerFoundation w(1e8, 1e4);
  const Real b = 1.0, om = 10.0;
  Complex h;
  CHECK_THROWS(w.displacement(&b, &om, 1, 0.5, &h));
  w.displacement(&b, &om, 1, 0.0, &h);
  CHECK_NEAR(h, 1.0 / Complex(1e8, 1e5), 1e-15);
}

TEST(fryba_beam_on_damped_winkler_bed) {
  // Beam and bed with 5% of critical viscous damping: the closed form is the residue sum, the
  // engine's integral agrees to its own estimate (1e-7 here); the issue asks for 1e-4.
  const Real EI = 6.4e6, m = 60.0, k = 1e8, cd = 2.0 * 0.05 * std::sqrt(k * m);
  const Real critical = std::pow(4.0 * k * EI / (m * m), 0.25);
  const MovingLoad ml(std::make_shared<TrackGroundCoupling>(
      TrackStack({StackNode{{EulerBeam{EI, m, 0.0}}, 0.0}}, {}), std::make_shared<ground::WinklerFoundation>(k, cd)));
  IntegrationOptions o;
  o.tolerance = 1e-7;
  for (Real ratio : {0.5, 0.9}) {
    const Real c = ratio * critical;
    const Real xi[3] = {0.0, 1.5, -1.5};
    Complex w[3];
    Real err[3];
    const auto report = ml.rail_receptance(0.0, c, xi, 3, w, err, o);
    CHECK(report.converged);
    // With the modelled 1/(EI beta^4) tail the range stops at ~30 rad/m: N = 2048 here, where
    // truncating with a tail estimate alone needed 16384.
    CHECK(report.grid.size <= 4096);
    for (int i = 0; i < 3; ++i) {
      const Complex ref = fryba(EI, m, k, cd, c, xi[i]);
      CHECK_NEAR(w[i], ref, 1e-4);
      CHECK(std::abs(w[i] - ref) <= err[i]);
    }
  }
  // The undamped quartic EI b^4 - m c^2 b^2 + k has a double real root at the critical speed.
  const Real disc = std::pow(m * critical * critical, 2) - 4.0 * EI * k;
  CHECK(std::abs(disc) <= 1e-12 * std::pow(m * critical * critical, 2));
}

TEST(log_singular_ground_is_never_sampled_at_the_singular_point) {
  // Rail beam straight on the stand-in: F = 1/(EI b^4 - m (b c)^2 + k_G(b, -b c)) ~ log(1/|b|)
  // at b -> 0 for Omega = 0. Reference: (1/2pi) int F, with beta = beta0 exp(-t) (d beta = beta
  // dt), which turns the log singularity into exponential decay; trapezoid in t (step 2e-3 over
  // t in [-10, 45]) is then exact to rounding for this analytic, exponentially decaying integrand.
  const Real EI = 1.26e7, m = 120.0;
  auto g = std::make_shared<LogSingularGround>();
  const MovingLoad ml(std::make_shared<TrackGroundCoupling>(TrackStack({StackNode{{EulerBeam{EI, m, 0.0}}, 0.0}}, {}), g));
  for (Real c : {0.0, 5.0}) {
    auto F = [&](Real b) { return 1.0 / (EI * b * b * b * b - m * b * b * c * c + LogSingularGround::k_g(b, -b * c)); };
    Complex ref = 0.0;
    const Real dt = 2e-3;
    for (Real t = -10.0; t <= 45.0; t += dt) {
      const Real b = LogSingularGround::beta0 * std::exp(-t);
      ref += dt * b * (F(b) + F(-b));
    }
    ref /= 2.0 * pi;
    IntegrationOptions o;
    o.tolerance = 1e-4;
    const Real xi = 0.0;
    Complex w;
    Real err;
    const auto report = ml.rail_receptance(0.0, c, &xi, 1, &w, &err, o);
    CHECK(g->singular_requests == 0);
    CHECK(report.grid.size <= 8192);  // the log correction at work: the O(h) rule needed 524288
    CHECK(std::isfinite(w.real()) && std::isfinite(w.imag()));
    CHECK(report.converged);
    // With the log correction the rule is O(h^2 log h) (O(h) without, which needed 128 times
    // more points for the same 1e-4); its error is inside the estimate |w_h - w_2h|.
    CHECK(std::abs(w - ref) <= err);
    CHECK_NEAR(w, ref, 1e-4);
  }
}

TEST(fft_line_equals_direct_sums_on_its_grid) {
  // The FFT's phase bookkeeping (offset grid, centred indices) against the plain sums on the
  // same rule; the jump correction included. 1e-12 of the largest value: FFT rounding.
  const MovingLoad ml(on_winkler(ballasted(), 1e8, 1e5));
  const Real Omega = 2 * pi * 20.0, c = 30.0;
  IntegrationOptions o;
  o.grid = WavenumberGrid{0.02, 4096};
  const ResponseLine line = ml.rail_line(Omega, c, 15.0, 0.5, o);  // tail model and jump correction included
  std::vector<Complex> w(line.xi.size());
  ml.rail_receptance(Omega, c, line.xi.data(), line.xi.size(), w.data(), nullptr, o);
  Real top = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    top = std::max(top, std::abs(w[i]));
    worst = std::max(worst, std::abs(w[i] - line.values[i]));
  }
  CHECK(line.xi.size() > 50);
  CHECK(worst <= 1e-12 * top);
}

TEST(jump_correction_raises_the_order) {
  // Hysteretic track, c > 0: the integrand jumps at beta = Omega/c. With the boundary there and
  // the Euler-Maclaurin correction the step error falls like h^4: halving h divides it by ~16
  // (asserted > 8, allowing for the next term), where the uncorrected rule would give 4.
  const MovingLoad ml(on_winkler(ballasted(), 1e8, 1e5));
  const Real Omega = 2 * pi * 5.0, c = 30.0, xi = 0.0;
  auto value = [&](Real step, std::size_t size) {
    IntegrationOptions o;
    o.grid = WavenumberGrid{step, size};
    Complex w;
    ml.rail_receptance(Omega, c, &xi, 1, &w, nullptr, o);
    return w;
  };
  const Real h = 0.08;
  const std::size_t n = 8192;  // range 328 rad/m: truncation ~1e-9 of w
  const Complex w1 = value(h, n), w2 = value(h / 2, 2 * n), w3 = value(h / 4, 4 * n), w4 = value(h / 8, 8 * n);
  const Real ratio = std::abs(w1 - w2) / std::abs(w2 - w3);
  CHECK(ratio > 8.0);
  CHECK(std::abs(w3 - w4) < std::abs(w2 - w3));
}

TEST(power_law_tail_integral) {
  // J(p, v) = int_1^inf t^-p exp(i v t) dt, the modelled tail beyond the range, on all four
  // branches and both sides of their switches (|v| = 4, 40), against composite Simpson on
  // [1, T] (T >= 40/|v|, 2e5 panels) plus the three-term integration-by-parts remainder from T,
  // exp(i v T)(i/v) T^-p (1 + p/(i v T) + p(p+1)/(i v T)^2), whose error
  // p(p+1)(p+2)/(vT)^3 T^-p/|v| is < 2e-7 of J. 1e-6: the branch accuracy (Gauss-Laguerre at
  // |v| = 4 and p = 5.5 is the worst, ~3e-7).
  for (Real p : {1.8, 4.0, 5.5})
    for (Real v : {0.0, 0.3, -0.3, 3.9, -3.9, 4.1, 12.0, -39.0, 41.0, -200.0}) {
      Complex ref;
      if (v == 0.0) {
        ref = 1.0 / (p - 1.0);
      } else {
        const Real T = std::max(50.0, 40.0 / std::abs(v));
        const int panels = 200000;
        const Real dt = (T - 1.0) / panels;
        auto f = [&](Real t) { return std::pow(t, -p) * std::polar(1.0, v * t); };
        Complex sum = f(1.0) + f(T);
        for (int k = 1; k < panels; ++k) sum += (k % 2 ? 4.0 : 2.0) * f(1.0 + k * dt);
        ref = sum * dt / 3.0 + std::polar(1.0, v * T) * Complex(0.0, 1.0 / v) * std::pow(T, -p) *
                                    (1.0 + p / Complex(0.0, v * T) + p * (p + 1.0) / std::pow(Complex(0.0, v * T), 2));
      }
      CHECK_NEAR(moving_load::detail::power_tail(p, v), ref, 1e-6);
    }
}

TEST(pole_alias_is_the_alias_sum) {
  // The closed form of a pole's aliases (moving_load_fft.hpp, pole_alias) against the sum it
  // stands for, sum_{n != 0} (-1)^n exp(i 2pi n o/h) s(xi - nL), summed term by term: decay
  // |Im beta_p| L = 0.5 leaves exp(-0.5 * 200) of it beyond |n| = 200. Both signs of Im beta_p,
  // outputs on both sides of the load up to |xi| = L/2, and a large phase (o - beta_p)/h ~ 1e4.
  // The sum's phases exp(i 2pi n (o - beta_p)/h) are taken with (o - beta_p)/h reduced mod 1
  // (beta_p n L itself reaches 1e7 rad, ~1e-9 in double). 1e-12: rounding in the sum of ~200
  // terms of size ~|R|.
  moving_load::detail::Rule r;
  r.step = 0.01;
  r.offset = 0.0037;
  const Real L = 2.0 * pi / r.step;
  for (Real sign : {1.0, -1.0})
    for (Real beta : {0.123, -98.765}) {
      const moving_load::detail::Pole p{Complex(beta, sign * 0.5 / L), Complex(2.0, -1.0)};
      const Real t = (r.offset - beta) / r.step, frac = t - std::round(t);
      for (Real xi : {0.0, 3.0, -17.0, 0.49 * L, -0.49 * L}) {
        // term n: (-1)^n exp(i 2pi n o/h) s(xi - nL), s(x) = sign i R exp(i beta_p x) where sign x > 0
        Complex sum = 0.0;
        for (int n = -200; n <= 200; ++n)
          if (n != 0 && sign * (xi - n * L) > 0.0)
            sum += (n % 2 ? -1.0 : 1.0) * std::polar(std::exp(n * p.location.imag() * L), 2.0 * pi * n * frac) *
                   sign * I * p.residue * std::exp(I * p.location * xi);
        CHECK(std::abs(moving_load::detail::pole_alias(r, p, xi) - sum) <= 1e-12 * std::abs(p.residue));
      }
    }
  // On the axis, the principal value: the mean of the limits from either side.
  const moving_load::detail::Pole on{Complex(0.5, 0.0), Complex(1.0, 0.5)};
  const moving_load::detail::Pole above{Complex(0.5, 1e-12), on.residue}, below{Complex(0.5, -1e-12), on.residue};
  const Complex mean = 0.5 * (moving_load::detail::pole_alias(r, above, 2.0) + moving_load::detail::pole_alias(r, below, 2.0));
  CHECK(std::abs(moving_load::detail::pole_alias(r, on, 2.0) - mean) <= 1e-9 * std::abs(on.residue));
}

TEST(near_real_poles_converge_on_a_small_grid) {
  // Fryba's beam at 1.5 times the critical speed with very light viscous damping (zeta from
  // 1e-3 to 1e-9 of critical): the four roots of EI b^4 - m c^2 b^2 - i c_d c b + k lie within
  // ~zeta b of the real axis, and the trailing waves hardly decay. A plain rule needs h << zeta b
  // (at zeta = 1e-4 it stopped unconverged at N = 4194304); with the poles' aliases removed in
  // closed form the grid is the one the rest of the integrand needs. 1e-6 of the largest |w|:
  // the requested tolerance (the errors are ~3e-9 of the largest |w|, inside the estimate).
  const Real EI = 6.4e6, m = 60.0, k = 1e8;
  const Real critical = std::pow(4.0 * k * EI / (m * m), 0.25), c = 1.5 * critical;
  for (Real zeta : {1e-3, 1e-5, 1e-7, 1e-9}) {
    const Real cd = 2.0 * zeta * std::sqrt(k * m);
    const MovingLoad ml(std::make_shared<TrackGroundCoupling>(
        TrackStack({StackNode{{EulerBeam{EI, m, 0.0}}, 0.0}}, {}), std::make_shared<ground::WinklerFoundation>(k, cd)));
    IntegrationOptions o;
    o.tolerance = 1e-6;
    const Real xi[5] = {0.0, 1.5, -1.5, -20.0, 20.0};
    Complex w[5], ref[5];
    Real err[5], top = 0.0;
    const auto report = ml.rail_receptance(0.0, c, xi, 5, w, err, o);
    CHECK(report.converged);
    CHECK(report.grid.size <= 8192);
    for (int i = 0; i < 5; ++i) top = std::max(top, std::abs(ref[i] = fryba(EI, m, k, cd, c, xi[i])));
    for (int i = 0; i < 5; ++i) {
      CHECK(std::abs(w[i] - ref[i]) <= 1e-6 * top);
      CHECK(std::abs(w[i] - ref[i]) <= err[i]);
    }
    // A whole line: the same aliases removed on the FFT's grid.
    const ResponseLine line = ml.rail_line(0.0, c, 20.0, 0.5, o);
    CHECK(line.report.converged);
    Real worst = 0.0;
    for (std::size_t i = 0; i < line.xi.size(); ++i)
      worst = std::max(worst, std::abs(line.values[i] - fryba(EI, m, k, cd, c, line.xi[i])));
    CHECK(worst <= 1e-6 * top);
  }
}

TEST(two_level_rule_at_a_trains_distances) {
  // A beam on a soft bed (k = 1e7 N/m^2, 2 % of critical damping, cut-on at 65 Hz) under a
  // load at 70 Hz moving at 60 m/s, at the distinct distances of ten 4-axle coaches 23 m apart
  // (out to 226 m, where the beam's waves still carry ~1e-2 of w(0)): the engine takes the
  // two-level rule (an outer part, a reach), every value is within its estimate of the
  // closed form, and the estimate within the tolerance asked; the plain rule (two_level off)
  // agrees within the sum of the two estimates.
  const Real EI = 6.4e6, m = 60.0, k = 1e7, cd = 2.0 * 0.02 * std::sqrt(k * m), c = 60.0, Omega = 2.0 * pi * 70.0;
  const MovingLoad ml(std::make_shared<TrackGroundCoupling>(
      TrackStack({StackNode{{EulerBeam{EI, m, 0.0}}, 0.0}}, {}), std::make_shared<ground::WinklerFoundation>(k, cd)));
  std::vector<Real> axles, xi;
  for (int coach = 0; coach < 10; ++coach)
    for (Real a : {9.3, 6.7, -6.7, -9.3}) axles.push_back(a - 23.0 * coach);
  for (Real a : axles)
    for (Real b : axles) xi.push_back(a - b);
  const std::size_t n = xi.size();
  std::vector<Complex> w(n), plain(n);
  std::vector<Real> err(n), plain_err(n);
  IntegrationOptions o;
  const auto report = ml.rail_receptance(Omega, c, xi.data(), n, w.data(), err.data(), o);
  CHECK(report.converged && report.outer.size > 0 && report.reach > 0.0);
  Real top = 0.0;
  for (std::size_t i = 0; i < n; ++i) top = std::max(top, std::abs(fryba(EI, m, k, cd, c, xi[i], Omega)));
  for (std::size_t i = 0; i < n; ++i) CHECK(std::abs(w[i] - fryba(EI, m, k, cd, c, xi[i], Omega)) <= err[i]);
  CHECK(report.error() <= o.tolerance * top);
  o.two_level = false;
  const auto single = ml.rail_receptance(Omega, c, xi.data(), n, plain.data(), plain_err.data(), o);
  CHECK(single.outer.size == 0);
  for (std::size_t i = 0; i < n; ++i) CHECK(std::abs(w[i] - plain[i]) <= err[i] + plain_err[i]);
}

TEST(bad_load_input_throws) {
  const MovingLoad ml(on_winkler(ballasted(), 1e8, 1e5));
  const Real xi = 0.0, bad = std::nan("");
  Complex w;
  CHECK_THROWS(ml.rail_receptance(-1.0, 10.0, &xi, 1, &w, nullptr));
  CHECK_THROWS(ml.rail_receptance(1.0, -10.0, &xi, 1, &w, nullptr));
  CHECK_THROWS(ml.rail_receptance(1.0, 10.0, &bad, 1, &w, nullptr));
  CHECK_THROWS(ml.ground_receptance(1.0, 10.0, 2.0, &xi, 1, &w, nullptr));  // Winkler: y != 0
  IntegrationOptions o;
  o.grid = WavenumberGrid{0.1, 100};  // not a power of two
  CHECK_THROWS(ml.rail_receptance(1.0, 10.0, &xi, 1, &w, nullptr, o));
}
