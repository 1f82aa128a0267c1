// The type-2 non-uniform FFT (detail/nonuniform_fft.hpp) against the direct sums: alone, in
// long double, and inside the moving-load rule (its sums at many outputs, add_sums).
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "check.hpp"
#include "railvib/detail/nonuniform_fft.hpp"
#include "railvib/ground/winkler_foundation.hpp"
#include "railvib/moving_load/moving_load_fft.hpp"
#include "railvib/track/track_ground_coupling.hpp"

using namespace railvib;

namespace {

constexpr Real eps = std::numeric_limits<Real>::epsilon();

// sum_q c_q exp(i (k0 + q) t) in long double (the phase (k0 + q) t exact to ~1e-19 of it) and
// in double the plain way (one rounded phase per term): the reference and the yardstick of
// what rounding alone does to the same terms.
void reference_sums(const std::vector<Complex>& c, std::ptrdiff_t k0, Real t, Complex& exact, Complex& plain) {
  long double re = 0.0L, im = 0.0L;
  Complex sum = 0.0;
  for (std::size_t q = 0; q < c.size(); ++q) {
    const std::ptrdiff_t k = k0 + static_cast<std::ptrdiff_t>(q);
    const long double phase = static_cast<long double>(k) * static_cast<long double>(t);
    re += c[q].real() * cosl(phase) - c[q].imag() * sinl(phase);
    im += c[q].real() * sinl(phase) + c[q].imag() * cosl(phase);
    sum += c[q] * std::polar(1.0, static_cast<Real>(k) * t);
  }
  exact = Complex(static_cast<Real>(re), static_cast<Real>(im));
  plain = sum;
}

}  // namespace

TEST(nonuniform_fft_is_the_trigonometric_sum) {
  // Random coefficients (a flat spectrum: the worst case for the deconvolution's amplification)
  // and ones that decay away from the centre like the moving-load integrand, n even and odd,
  // not powers of two, modes offset from the centre, points on and between lattice points, at
  // +-pi and beyond 2 pi (the lattice wraps), against the sum in long double. The bound: the
  // aliasing and truncation error derived in the header, 4.1e-15 of sum |c|, plus the
  // rounding of the transform amplified by at most exp(u/16) = 66 (the deconvolution
  // weights), 66 eps of sum |c|. A wrong weight, sign, index or kernel width gives errors of
  // order sum |c| (or 1e-10 and up for a kernel a few points too narrow). The plain double
  // sum of the same terms, whose every phase is rounded, is no more accurate: checked too
  // (the transform's lattice positions are formed to ~eps, not eps |t/Delta|).
  std::mt19937_64 rng(7);
  std::normal_distribution<Real> normal;
  std::uniform_real_distribution<Real> uniform(-3.2, 3.2);
  for (const std::size_t n : {1ul, 2ul, 17ul, 100ul, 1000ul, 4096ul, 5001ul}) {
    for (const bool decaying : {false, true}) {
      std::vector<Complex> c(n);
      Real l1 = 0.0;
      for (std::size_t q = 0; q < n; ++q) {
        const Real k = static_cast<Real>(q) - 0.5 * static_cast<Real>(n);
        const Real size = decaying ? 1.0 / (1.0 + std::pow(k / (0.05 * static_cast<Real>(n) + 1.0), 4)) : 1.0;
        c[q] = size * Complex(normal(rng), normal(rng));
        l1 += std::abs(c[q]);
      }
      std::vector<Real> t(60);
      for (auto& x : t) x = uniform(rng);
      t[0] = 0.0;
      t[1] = -1e-300;
      t[2] = pi;
      t[3] = -pi;
      t[4] = 2.0 * pi * 3.0 / 128.0;  // a lattice point of M = 128
      t[5] = 9.0;                     // beyond 2 pi
      t[6] = -20.5;
      const std::ptrdiff_t k0 = -static_cast<std::ptrdiff_t>(n / 2) + 3;
      std::vector<Complex> out(t.size());
      detail::NonuniformFft::evaluate(c.data(), n, k0, t.data(), t.size(), out.data());
      Real worst = 0.0, rounding = 0.0;
      for (std::size_t p = 0; p < t.size(); ++p) {
        Complex exact, plain;
        reference_sums(c, k0, t[p], exact, plain);
        worst = std::max(worst, std::abs(out[p] - exact));
        rounding = std::max(rounding, std::abs(plain - exact));
      }
      CHECK(worst <= (4.1e-15 + 66.0 * eps) * l1);
      CHECK(worst <= rounding + 10.0 * eps * l1);
    }
  }
}

TEST(nonuniform_fft_pays_only_for_many_outputs) {
  // The direct sums stay for a handful of points (up to 30: contacts, receivers) and so for
  // the rule's 24 probes of its step error, at every grid size the adaptation may reach, with
  // or without AVX: the step error, and with it the choice of the grid, is the direct sums'
  // bit for bit; the transform only enters the values at all outputs (and max |w|, to
  // rounding). It takes over for the hundreds of distances of a long train.
  for (std::size_t n = 16; n <= (std::size_t(1) << 22); n <<= 1) CHECK(!detail::NonuniformFft::pays(n, 30));
  CHECK(detail::NonuniformFft::pays(65536, 531));
  CHECK(detail::NonuniformFft::pays(8192, 171));
  CHECK(!detail::NonuniformFft::pays(0, 1000));
  // Beyond 2^17 samples (a lattice of more than 2^18 points) the direct sums stay at any
  // number of outputs: as fast there, and interruptible.
  CHECK(detail::NonuniformFft::pays(std::size_t(1) << 17, 1000));
  CHECK(!detail::NonuniformFft::pays((std::size_t(1) << 17) + 1, 100000));
}

TEST(moving_load_sums_by_fft_equal_the_direct_sums) {
  // The rule's running sums at 531 outputs (a 30-coach train's number of distances), over the
  // whole range and over the blocks a range doubling leaves pending, by both paths. The rail
  // integrand of a ballasted track on a damped Winkler bed at 60 m/s, 40 Hz, on a grid whose
  // period L = 2pi/h exceeds 4 max |xi|, as the adaptation keeps it. The direct sums' own
  // worst-case rounding is ~256 eps sum |F| (a Horner block), the transform's error 4.1e-15 +
  // ~66 eps of sum |F| (the header): both below 1e-12 max |w| when (h/2pi) sum |F| < 8 max |w|,
  // which is checked too (this integrand: ~1.2).
  const auto coupling = std::make_shared<track::TrackGroundCoupling>(
      track::TrackStack({track::StackNode{{track::EulerBeam{1.26e7, 120.0, 0.01}}, 0.0},
                         track::StackNode{{}, 490.0}, track::StackNode{{}, 0.0}},
                        {track::StackSpring{3.5e8, 0.15, 0.0}, track::StackSpring{3.15e8, 1.0, 1200.0}}),
      std::make_shared<ground::WinklerFoundation>(1e8, 2e5));
  const Real Omega = 2 * pi * 40.0, c = 60.0, reach = 686.0;
  const moving_load::Integrand F = [&](const Real* beta, std::size_t n, Complex* out) {
    std::vector<Real> omega(n);
    for (std::size_t i = 0; i < n; ++i) omega[i] = Omega - beta[i] * c;
    coupling->condense(beta, omega.data(), n, out, nullptr);
    for (std::size_t i = 0; i < n; ++i) out[i] = 1.0 / out[i];
  };
  moving_load::detail::Features features;
  features.beta_jump = Omega / c;
  features.jump = true;
  const Real step = 2.0 * pi / (4.2 * reach);
  const std::size_t size = 16384;  // range 31 rad/m, ~8 times the bending wavenumber
  const moving_load::detail::Rule rule = moving_load::detail::make_rule(F, step, size, features);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<Real> uniform(-reach, reach);
  std::vector<Real> xi(531);
  for (auto& x : xi) x = uniform(rng);
  xi[0] = 0.0;
  xi[1] = reach;
  xi[2] = -reach;
  CHECK(railvib::detail::NonuniformFft::pays(size, xi.size()));
  const Real weight = step / (2.0 * pi);
  Real l1 = 0.0;
  for (const Complex& f : rule.samples) l1 += std::abs(f);
  const std::pair<std::size_t, std::size_t> ranges[] = {{0, size}, {0, size / 4}, {3 * size / 4, size}, {size / 4, 3 * size / 4}};
  for (const auto& [first, last] : ranges) {
    std::vector<Complex> direct(xi.size(), Complex(0.0)), transform(xi.size(), Complex(0.0));
    moving_load::detail::direct_sums(rule, first, last, xi.data(), xi.size(), direct.data());
    moving_load::detail::nonuniform_sums(rule, first, last, xi.data(), xi.size(), transform.data());
    Real top = 0.0, worst = 0.0;
    for (std::size_t i = 0; i < xi.size(); ++i) {
      top = std::max(top, weight * std::abs(direct[i]));
      worst = std::max(worst, weight * std::abs(direct[i] - transform[i]));
    }
    if (first == 0 && last == size) {
      CHECK(weight * l1 < 8.0 * top);
      CHECK(worst <= 1e-12 * top);
    }
    CHECK(worst <= (4.1e-15 + 66.0 * eps + 256.0 * eps) * weight * l1);
  }
}
