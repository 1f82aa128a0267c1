// The integrals across the track width: closed forms, a brute-force quadrature, the
// kappa-table against G, the spherical Bessel functions, the grounds under a track.
#include <cmath>
#include <limits>
#include <vector>

#include "check.hpp"
#include "railvib/ground/layered_ground_under_track.hpp"
#include "railvib/ground/strip_load_integrals.hpp"
#include "railvib/ground/winkler_foundation.hpp"

using namespace railvib;
using namespace railvib::ground;

namespace {
const Material half{360e6, 0.49, 2000.0, 0.1};
const Material soft{30e6, 0.47, 1550.0, 0.1};
const Real b = 1.35;
LayeredGround table2() { return LayeredGround({Layer{soft, 2.0}}, half); }

// Composite 20-point Gauss-Legendre nodes/weights on [-1, 1] (Newton on P_20).
struct Rule20 {
  Real x[20], w[20];
  Rule20() {
    for (int i = 0; i < 20; ++i) {
      Real t = std::cos(pi * (i + 0.75) / 20.5), d = 0;
      for (int it = 0; it < 100; ++it) {
        Real p0 = 1, p1 = t;
        for (int k = 2; k <= 20; ++k) {
          const Real p2 = ((2 * k - 1) * t * p1 - (k - 1) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        d = 20 * (t * p1 - p0) / (t * t - 1);
        const Real s = p1 / d;
        t -= s;
        if (std::abs(s) < 1e-16) break;
      }
      x[i] = t;
      w[i] = 2 / ((1 - t * t) * d * d);
    }
  }
};

// int_X^inf sin(u)/u^2 du for large X, by repeated integration by parts:
// cos X/X^2 + 2 sin X/X^3 - 6 cos X/X^4 - 24 sin X/X^5 + ...; the next term is ~120/X^6.
Real sine_tail(Real X) {
  return std::cos(X) / (X * X) + 2 * std::sin(X) / (X * X * X) - 6 * std::cos(X) / std::pow(X, 4) -
         24 * std::sin(X) / std::pow(X, 5);
}

// Brute force of (1/pi) int_0^inf G sinc(gamma b) cos(gamma y): panels of 0.002 rad/m up to
// 4 rad/m (the peaks, branch points at 16 Hz), 0.05 up to 200, then G = C / gamma with
// C = kappa G at 200 integrated by parts. Its accuracy is set by that far-field model: a
// relative deviation (k_S / kappa)^2 ~ 4e-5 of a tail that is itself (1 / (b gamma))^2 ~ 1.4e-5
// of H at y = 0, i.e. ~5e-10 of H.
Complex brute_force(const LayeredGround& g, Real beta, Real y, Real omega) {
  static const Rule20 rule;
  Complex sum = 0.0;
  const auto panel = [&](Real lo, Real hi) {
    const Real m = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
    for (int i = 0; i < 20; ++i) {
      const Real gm = m + h * rule.x[i];
      sum += h * rule.w[i] * g.surface_compliance(std::hypot(beta, gm), omega) * std::sin(gm * b) / (gm * b) *
             std::cos(gm * y);
    }
  };
  for (Real lo = 0; lo < 4.0 - 1e-9; lo += 0.002) panel(lo, lo + 0.002);
  for (Real lo = 4.0; lo < 200.0 - 1e-9; lo += 0.05) panel(lo, lo + 0.05);
  const Real g0 = 200.0;
  const Complex C = std::hypot(beta, g0) * g.surface_compliance(std::hypot(beta, g0), omega);
  // C/gamma sinc cos = C/(2 b) [sin((b+y) gamma) + sin((b-y) gamma)] / gamma^2
  Complex tail = 0.0;
  for (const Real lambda : {b + y, b - y})
    if (lambda != 0.0) tail += C / (2 * b) * (lambda > 0 ? 1.0 : -1.0) * std::abs(lambda) * sine_tail(std::abs(lambda) * g0);
  return (sum + tail) / pi;
}
}  // namespace

TEST(spherical_bessel_functions_match_the_standard_library) {
  Real j[16];
  for (Real x : {0.0, 1e-6, 1e-3, 0.3, 1.0, 3.14159, 7.5, 15.9, 16.1, 40.0, 1e3, 2e3}) {  // (std::sph_bessel gives up beyond ~1e4)
    ground::detail::spherical_bessel_j(x, 16, j);
    for (int n = 0; n < 16; ++n) {
      const Real ref = std::sph_bessel(n, x);
      // 1e-13 of the largest of the row: Miller's recurrence and the series are exact to a
      // few ulps; the absolute form covers j_n(x) ~ 0 far below x ~ n.
      CHECK(std::abs(j[n] - ref) <= 1e-13 * std::max(1.0, std::abs(ref)) + 1e-300);
    }
  }
}

TEST(kappa_table_reproduces_G_within_its_measured_error) {
  const LayeredGround g = table2();
  for (Real f : {0.0, 2.0, 16.0, 80.0}) {
    const ComplianceTable table(g, 2 * pi * f, 1e-10);
    CHECK(table.relative_error() <= 2e-10);  // the bound is twice the accepted miss
    for (int i = 1; i < 4000; ++i) {
      const Real kappa = table.end() * std::pow(1e-6, 1.0 - i / 4000.0) * (1.0 + 0.37 * std::sin(i));
      if (kappa >= table.end()) continue;
      const std::size_t p = table.panel_of(kappa);
      const Complex G = g.surface_compliance(kappa, 2 * pi * f);
      // The table's per-panel bound (twice the largest miss at the check points) holds at
      // points it never saw.
      CHECK(std::abs(table.compliance(kappa) - G) <= table.error_in(p, kappa) + 1e-15 * std::abs(G));
    }
  }
}

TEST(narrow_strip_on_static_halfspace_is_line_load_K0) {
  // b -> 0: H = (1 - nu)/(pi mu) K0(beta |y|); with b = 1e-4 the strip average differs by
  // ~ b^2 (beta^2 + 1/y^2)/6 < 2e-9. 1e-7 covers that and the tolerance 1e-9.
  const LayeredGround g({}, half);
  const StripLoadIntegrals s(g, 0.0, 1e-4, 1e-9);
  const Real C = (1 - half.poisson_ratio) / half.shear_modulus();
  const Real y[3] = {1.0, 5.0, 20.0};
  for (Real beta : {0.01, 0.1, 0.5}) {
    Complex H[3];
    s.evaluate(beta, y, 3, H);
    for (int j = 0; j < 3; ++j) CHECK_NEAR(H[j].real(), C / pi * std::cyl_bessel_k(0.0, beta * y[j]), 1e-7);
  }
}

TEST(table2_ground_against_brute_force_at_16_Hz) {
  const LayeredGround g = table2();
  const Real omega = 2 * pi * 16.0;
  const StripLoadIntegrals s(g, omega, b, 1e-9);
  const Real y[2] = {0.0, 5.0};
  for (Real beta : {0.05, 0.6, 1.5}) {
    Complex H[2];
    const StripLoadReport r = s.evaluate(beta, y, 2, H);
    CHECK(r.converged);
    for (int j = 0; j < 2; ++j) {
      const Complex ref = brute_force(g, beta, y[j], omega);
      // The brute force is good to ~5e-10 (its tail model, above); the engine's bound must
      // hold up to twice that, and the relative error be below 1e-8 where |H| is not tiny.
      CHECK(std::abs(H[j] - ref) <= r.error + 1e-9 * std::abs(ref));
      if (std::abs(ref) > 1e-4 * std::abs(H[0])) CHECK_NEAR(H[j], ref, 1e-8);
    }
  }
}

TEST(symmetric_in_beta_and_y_conjugate_in_omega) {
  const LayeredGround g = table2();
  const StripLoadIntegrals plus(g, 2 * pi * 16.0, b, 1e-8), minus(g, -2 * pi * 16.0, b, 1e-8);
  const Real y[2] = {3.0, -3.0};
  Complex a[2], c[2], d[2];
  plus.evaluate(0.7, y, 2, a);
  plus.evaluate(-0.7, y, 2, c);
  minus.evaluate(0.7, y, 2, d);
  CHECK(a[0] == a[1] && a[0] == c[0] && d[0] == std::conj(a[0]));
}

TEST(singular_point_gives_inf_and_zero) {
  const LayeredGround g = table2();
  const StripLoadIntegrals s(g, 0.0, b, 1e-8);
  CHECK(s.is_singular(0.0));
  const Real y = 0.0;
  Complex H;
  s.evaluate(0.0, &y, 1, &H);
  CHECK(std::isinf(H.real()) && H.imag() == 0.0);
  CHECK(s.stiffness(0.0) == Complex(0.0));
  const Complex small = s.stiffness(1e-9);
  CHECK(std::isfinite(small.real()) && small.real() > 0.0 && small.real() < s.stiffness(1e-3).real());
  const LayeredGround rigid({Layer{soft, 2.0}}, std::nullopt);
  CHECK(!StripLoadIntegrals(rigid, 0.0, b, 1e-8).is_singular(0.0));
}

TEST(layered_ground_under_track_groups_pairs_by_frequency) {
  const LayeredGround g = table2();
  const LayeredGroundUnderTrack ground(g, b, 1e-8);
  const std::vector<Real> beta{0.1, 0.7, 0.1, 2.0, 0.0}, omega{100.0, 100.0, -250.0, -100.0, 0.0};
  std::vector<Complex> k(5), H(5);
  ground.stiffness(beta.data(), omega.data(), 5, k.data());
  ground.displacement(beta.data(), omega.data(), 5, 0.0, H.data());
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK_NEAR(k[i], 1.0 / H[i], 1e-14);
    const StripLoadIntegrals s(g, omega[i], b, 1e-8);
    CHECK_NEAR(k[i], s.stiffness(beta[i]), 1e-14);
  }
  CHECK(k[4] == Complex(0.0) && std::isinf(H[4].real()));
  CHECK_THROWS(LayeredGroundUnderTrack(g, 0.0, 1e-8));
  CHECK_THROWS(LayeredGroundUnderTrack(g, b, 0.0));
  const Real nan = std::numeric_limits<Real>::quiet_NaN();
  CHECK_THROWS(ground.displacement(beta.data(), omega.data(), 5, nan, H.data()));
}

TEST(winkler_foundation_values_and_no_offset_response) {
  const WinklerFoundation bed(2.5e8, 3e5);
  const Real beta[2] = {0.0, 3.0}, omega[2] = {0.0, 60.0};
  Complex k[2], H[2];
  bed.stiffness(beta, omega, 2, k);
  bed.displacement(beta, omega, 2, 0.0, H);
  CHECK(k[0] == Complex(2.5e8, 0.0) && k[1] == Complex(2.5e8, 60.0 * 3e5));
  CHECK_NEAR(H[1], 1.0 / k[1], 1e-15);
  CHECK_THROWS(bed.displacement(beta, omega, 2, 1.0, H));
  CHECK_THROWS(WinklerFoundation(0.0, 1.0));
  CHECK_THROWS(WinklerFoundation(1.0, -1.0));
}

TEST(strip_load_rejects_bad_input) {
  const LayeredGround g = table2();
  const Real nan = std::numeric_limits<Real>::quiet_NaN();
  CHECK_THROWS(StripLoadIntegrals(g, 10.0, 0.0, 1e-8));
  CHECK_THROWS(StripLoadIntegrals(g, 10.0, nan, 1e-8));
  CHECK_THROWS(StripLoadIntegrals(g, nan, b, 1e-8));
  CHECK_THROWS(StripLoadIntegrals(g, 10.0, b, 0.5));
  const StripLoadIntegrals s(g, 10.0, b, 1e-8);
  Complex H;
  const Real y = 0.0;
  CHECK_THROWS(s.evaluate(nan, &y, 1, &H));
  CHECK_THROWS(s.evaluate(0.1, &nan, 1, &H));
  const LayeredGround undamped({}, Material{360e6, 0.49, 2000.0, 0.0});
  CHECK_THROWS(StripLoadIntegrals(undamped, 10.0, b, 1e-8));
}
