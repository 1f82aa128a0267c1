// The batched Green's function (lanes of four) against the scalar stiffness-matrix method,
// and the lanes' exp, sin, cos against libm's.
#include <algorithm>
#include <cstdio>
#include <limits>
#include <vector>

#include "check.hpp"
#include "railvib/ground/batched_compliance.hpp"

using namespace railvib;
using namespace railvib::ground;

namespace {
const Material half{360e6, 0.49, 2000.0, 0.1};   // Table 2 half-space
const Material soft{30e6, 0.47, 1550.0, 0.1};    // Table 2 layer
const Material stiff{200e6, 0.3, 1900.0, 0.04};

// Wavenumbers over [0, 50] rad/m: a dense sweep, kappa = 0, and each material's branch points
// omega / c_P, omega / c_S (undamped: the damped ones sit eta kappa / 2 off the axis) with
// neighbours a few ulp and 1e-6 away on either side.
std::vector<Real> wavenumbers(const LayeredGround& ground, Real omega) {
  std::vector<Real> k{0.0};
  for (int i = 1; i <= 2000; ++i) k.push_back(50.0 * i / 2000.0);
  std::vector<const Material*> materials;
  for (const auto& layer : ground.layers()) materials.push_back(&layer.material);
  if (ground.halfspace()) materials.push_back(&*ground.halfspace());
  for (const Material* m : materials)
    for (Real c : {m->p_wave_speed(), m->shear_wave_speed()}) {
      const Real branch = std::abs(omega) / c;
      for (Real d : {0.0, 4e-16, -4e-16, 1e-6, -1e-6, 1e-3, -1e-3}) k.push_back(std::max(0.0, branch * (1.0 + d)));
    }
  return k;
}

// The rounding noise of G itself at (kappa, omega): how far the scalar G moves when kappa or
// omega moves by one or two ulp. Near a sharp pole (an undamped layer, a lightly damped
// stiff layer at 400 Hz) that is up to 1e-11: there no two roundings of the method agree
// better, and the batch is measured against it.
Real rounding_noise(const LayeredGround& ground, Real omega, Real kappa) {
  const Complex g = ground.surface_compliance(kappa, omega);
  Real noise = 0.0;
  for (Real d : {1.1e-16, 2.2e-16, -1.1e-16, -2.2e-16}) {
    noise = std::max(noise, std::abs(ground.surface_compliance(kappa * (1.0 + d), omega) - g));
    noise = std::max(noise, std::abs(ground.surface_compliance(kappa, omega * (1.0 + d)) - g));
  }
  return noise / std::abs(g);
}

struct Difference {
  Real relative = 0.0;         // largest |batch - scalar| / |scalar|
  Real beyond_noise = 0.0;     // largest |batch - scalar| / (|scalar| max(1e-14, noise))
};

// The batch against the scalar G of `ground` at omega.
Difference difference(const LayeredGround& ground, Real omega, const std::vector<Real>& k) {
  std::vector<Complex> batch(k.size());
  BatchedCompliance(ground, omega).evaluate(k.data(), k.size(), batch.data());
  const auto scalar = ground.at_frequency(omega);
  Difference out;
  for (std::size_t i = 0; i < k.size(); ++i) {
    const Complex g = scalar.surface_compliance(k[i]);
    if (std::isinf(g.real())) {
      CHECK(std::isinf(batch[i].real()));
      continue;
    }
    const Real d = std::abs(batch[i] - g) / std::abs(g);
    out.relative = std::max(out.relative, d);
    out.beyond_noise = std::max(out.beyond_noise, d > 1e-14 ? d / std::max(1e-14, rounding_noise(ground, omega, k[i])) : d / 1e-14);
  }
  return out;
}
}  // namespace

TEST(batched_compliance_equals_the_scalar_method) {
  const std::vector<LayeredGround> grounds{
      LayeredGround({Layer{soft, 2.0}}, half),                                         // Table 2
      LayeredGround({}, half),                                                         // bare half-space
      LayeredGround({Layer{soft, 2.0}}, std::nullopt),                                 // rigid base
      LayeredGround({Layer{soft, 0.3}, Layer{stiff, 5.0}, Layer{soft, 1.0}}, half),    // three layers
      LayeredGround({Layer{Material{30e6, 0.47, 1550.0, 0.0}, 2.0}}, half),            // undamped layer
  };
  for (std::size_t which = 0; which < grounds.size(); ++which) {
    Difference worst;
    for (Real f : {0.0, 0.5, 1.0, 3.15, 10.0, 31.5, 63.0, 100.0, 200.0, 400.0})
      for (Real sign : {1.0, -1.0}) {
        const Real omega = sign * 2 * pi * f;
        const Difference d = difference(grounds[which], omega, wavenumbers(grounds[which], omega));
        worst.relative = std::max(worst.relative, d.relative);
        worst.beyond_noise = std::max(worst.beyond_noise, d.beyond_noise);
      }
    std::printf("    ground %zu: batched vs scalar G, kappa in [0, 50] rad/m, f in [0, 400] Hz: max relative "
                "difference %.2e, %.2f of max(1e-14, G's rounding noise)\n",
                which, worst.relative, worst.beyond_noise);
    // The lanes' arithmetic is the scalar one; exp, sin and cos (1-2 ulp from libm's) and
    // sinh(z)/z (its series taken further) differ by a few 1e-16, which the condensations
    // amplify as they amplify any rounding. So: within 1e-14 where G is well conditioned
    // (the Table 2 ground, the bare half-space, the rigid base; measured below 5e-15 here,
    // 6e-15 on a sweep of 800 frequencies), and within four times G's own rounding noise
    // (measured: 1.5 times) near sharp poles (three layers with a lightly damped stiff one at
    // 200-400 Hz; an undamped layer), where the scalar G moves by up to 1e-11 for an ulp of
    // kappa.
    CHECK(worst.beyond_noise <= 4.0);
    if (which < 3) CHECK(worst.relative <= 1e-14);
  }
}

TEST(batched_compliance_holds_over_the_tables_range) {
  // The kappa-tables reach kappa_T = 1e4 k_hi: up to ~1e6 rad/m at 400 Hz.
  const LayeredGround ground({Layer{soft, 2.0}}, half);
  std::vector<Real> k;
  for (int i = 0; i <= 900; ++i) k.push_back(std::pow(10.0, -3.0 + 9.0 * i / 900.0));
  Real worst = 0.0;
  for (Real f : {0.0, 0.5, 16.0, 400.0}) worst = std::max(worst, difference(ground, 2 * pi * f, k).relative);
  // 1e-14 as above (the Table 2 ground).
  CHECK(worst <= 1e-14);
}

TEST(batched_compliance_keeps_the_static_point) {
  // kappa = omega = 0: +inf over a half-space, the static column over a rigid base, from any
  // position in the batch.
  const LayeredGround over_halfspace({Layer{soft, 2.0}}, half), on_rock({Layer{soft, 2.0}}, std::nullopt);
  const std::vector<Real> k{1.0, 0.0, 2.0, 3.0, 0.0};
  std::vector<Complex> g(k.size());
  BatchedCompliance(over_halfspace, 0.0).evaluate(k.data(), k.size(), g.data());
  CHECK(std::isinf(g[1].real()) && std::isinf(g[4].real()));
  CHECK(std::isfinite(g[0].real()) && std::isfinite(g[3].real()));
  BatchedCompliance(on_rock, 0.0).evaluate(k.data(), k.size(), g.data());
  // the static column: W = 2 m / (lambda + 2 mu)
  CHECK_NEAR(g[1], Complex(2.0 * soft.shear_to_p_modulus_ratio() / soft.shear_modulus()), 1e-14);
  CHECK_NEAR(g[4], g[1], 0.0);
}

TEST(lane_exponential_matches_libm) {
  // exp(x + iy) over the ranges the ground kernel meets and beyond: |x| to 700 (and the
  // underflow to 0 below -745), |y| to 1e5, and the lanes' std::exp fallback beyond 2^19.
  using railvib::detail::CL;
  Real worst = 0.0;
  int count = 0;
  for (int i = 0; i <= 4000; ++i) {
    CL z;
    for (int l = 0; l < railvib::detail::lanes; ++l, ++count) {
      const Real x = -700.0 + 1400.0 * ((count * 7919) % 4001) / 4000.0;
      const Real y = (count % 3 == 0 ? 1e5 : 20.0) * std::sin(0.37 * count);
      z.set(l, Complex(count % 2 ? x : x / 700.0, y));  // large and order-one real parts
    }
    const CL e = railvib::detail::exp(z);
    for (int l = 0; l < railvib::detail::lanes; ++l) {
      const Complex ref = std::exp(z.at(l));
      worst = std::max(worst, std::abs(e.at(l) - ref) / std::abs(ref));
    }
  }
  // 1e-15: the Taylor remainders are below 1e-17; what is left is rounding, a few ulp (the
  // argument reduction's error grows with |y|: about 4 ulp of y at 1e5).
  CHECK(worst <= 1e-15);
  CL z = CL::all(Complex(-800.0, 1.0));
  z.set(1, Complex(0.0, 1e7));     // beyond the exact reduction: libm's value
  z.set(2, Complex(710.0, 0.0));   // overflow
  z.set(3, Complex(-1e4, 0.5));    // underflow
  const CL e = railvib::detail::exp(z);
  CHECK(e.at(0) == Complex(0.0, 0.0));
  CHECK(e.at(1) == std::exp(Complex(0.0, 1e7)));
  CHECK(std::isinf(e.re[2]));
  CHECK(e.at(3) == Complex(0.0, 0.0));
}
