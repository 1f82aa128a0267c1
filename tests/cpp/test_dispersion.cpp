// Dispersion curves: the real undamped kernels against the complex ones, the exact mode
// count, closed-form limits (Rayleigh speeds, soil-column resonances), validation.
#include <algorithm>
#include <vector>

#include <Eigen/SVD>

#include "check.hpp"
#include "railvib/ground/dispersion.hpp"

using namespace railvib;
using namespace railvib::ground;

namespace {
const Material half{360e6, 0.49, 2000.0, 0.1};
const Material soft{30e6, 0.47, 1550.0, 0.1};
const Material medium{100e6, 0.25, 1800.0, 0.0};
const Real two_pi = 2.0 * pi;

Material undamped(Material m) {
  m.loss_factor = 0.0;
  return m;
}
}  // namespace

TEST(undamped_layer_stiffness_matches_complex_kernel) {
  // Same basis, real instead of complex arithmetic. 1e-10: rounding amplified by the
  // conditioning of the face solves, which grows with the number of wavelengths across the
  // layer (up to ~25 here at h = 50 m, 400 Hz; 1e-11 observed there, 1e-15 for thin layers).
  for (const Material* m : {&soft, &half, &medium})
    for (Real h : {0.01, 0.2, 0.4, 2.0, 10.0, 50.0})
      for (Real k : {0.0, 1e-4, 0.05, 0.5, 1.0, 2.5, 3.0, 7.7, 8.0, 20.0, 300.0, 3e3})
        for (Real f : {0.0, 0.3, 1.0, 13.0, 50.0, 100.0, 400.0}) {
          if (k == 0.0 && f == 0.0) continue;
          const Matrix4c Kc = layer_stiffness(Layer{undamped(*m), h}, k, two_pi * f);
          const Matrix4r Kr = undamped_layer_stiffness(*m, h, k, two_pi * f);
          CHECK((Kc.real() - Kr).norm() <= 1e-10 * Kr.norm());
          CHECK(Kc.imag().norm() <= 1e-12 * Kr.norm());  // the undamped stiffness is real
          CHECK((Kr - Kr.transpose()).norm() <= 1e-10 * Kr.norm());  // reciprocity
        }
}

TEST(undamped_halfspace_stiffness_matches_complex_kernel) {
  // 1e-13: a 2x2 solve of well-separated solutions, rounding only (1e-15 observed).
  const Material hs = undamped(half);
  for (Real f : {0.3, 1.0, 13.0, 50.0, 100.0})
    for (Real factor : {1.0, 1.001, 1.5, 3.0, 30.0, 300.0}) {
      const Real w = two_pi * f, k = factor * w / hs.shear_wave_speed();
      const Matrix2c Kc = halfspace_stiffness(hs, k, w);
      const Matrix2r Kr = undamped_halfspace_stiffness(hs, k, w);
      CHECK((Kc.real() - Kr).norm() <= 1e-13 * Kr.norm());
    }
  CHECK_THROWS(undamped_halfspace_stiffness(hs, 0.5 * two_pi / hs.shear_wave_speed(), two_pi));
}

TEST(homogeneous_halfspace_count_steps_at_the_rayleigh_speed) {
  // One branch omega = c_R kappa: N(kappa, omega) = 1 exactly when c = omega/kappa > c_R.
  const LayeredGround ground({}, half);
  const SecularFunction secular(ground);
  const Real cR = rayleigh_wave_speed(half), cS = half.shear_wave_speed();
  for (Real f : {0.5, 10.0, 200.0}) {
    const Real w = two_pi * f;
    for (Real c : {0.3 * cR, 0.9 * cR, 0.999 * cR}) CHECK(secular(w / c, w).count == 0);
    for (Real c : {1.001 * cR, 0.5 * (cR + cS), cS}) CHECK(secular(w / c, w).count == 1);
    for (Real c : {0.5 * cR, 1.01 * cR}) {
      const auto v = secular(w / c, w);
      CHECK(v.sign == (v.count % 2 ? -1 : 1));
    }
  }
}

TEST(homogeneous_halfspace_has_one_mode_at_the_rayleigh_speed) {
  const LayeredGround ground({}, half);
  std::vector<Real> omega;
  for (Real f : {0.0, 0.1, 1.0, 10.0, 100.0, 1000.0}) omega.push_back(two_pi * f);
  const auto curves = dispersion_curves(ground, omega, 3);
  const Real cR = rayleigh_wave_speed(half);
  for (std::size_t i = 0; i < omega.size(); ++i) {
    CHECK(curves.mode_count[i] == 1);
    // 1e-9: the root tolerance 1e-10 plus the bisection of rayleigh_wave_speed (~1e-16)
    CHECK_NEAR(curves.phase_velocity(i, 0), cR, 1e-9);
    CHECK(std::isnan(curves.phase_velocity(i, 1)) && std::isnan(curves.phase_velocity(i, 2)));
  }
  CHECK(curves.cut_on[0] == 0.0 && std::isnan(curves.cut_on[1]));
}

TEST(table2_fundamental_mode_limits) {
  const LayeredGround ground({Layer{soft, 2.0}}, half);
  const auto curves = dispersion_curves(ground, {two_pi * 0.01, two_pi * 0.05, two_pi * 200.0}, 1);
  // High frequency: the mode lives in the layer; the half-space's influence decays like
  // exp(-2 sqrt(1 - (c_R/c_S)^2) kappa h) ~ exp(-20) at 200 Hz: 1e-7 is generous.
  CHECK_NEAR(curves.phase_velocity(2, 0), rayleigh_wave_speed(soft), 1e-7);
  // Low frequency: the layer is a first-order perturbation in kappa h (2.7e-3 at 0.05 Hz):
  // the deviation from the half-space's c_R is below kappa h and falls in proportion to f.
  const Real cR = rayleigh_wave_speed(half);
  const Real d1 = std::abs(curves.phase_velocity(0, 0) / cR - 1.0), d5 = std::abs(curves.phase_velocity(1, 0) / cR - 1.0);
  CHECK(d5 < 2.7e-3);
  CHECK_NEAR(d5 / d1, 5.0, 0.01);
}

TEST(layer_on_rigid_base_cuts_on_at_column_resonances) {
  // kappa -> 0: shear and compression columns, clamped below and free on top, resonate at
  // (2n - 1) c / 4h. 1e-9: the root tolerance 1e-10 in omega, with margin.
  const Real h = 2.0;
  const LayeredGround ground({Layer{soft, h}}, std::nullopt);
  std::vector<Real> expected;
  for (int n = 1; n <= 6; ++n) {
    expected.push_back((2 * n - 1) * soft.shear_wave_speed() / (4 * h));
    expected.push_back((2 * n - 1) * soft.p_wave_speed() / (4 * h));
  }
  std::sort(expected.begin(), expected.end());
  std::vector<Real> omega;
  for (Real f = 1.0; f <= 120.0; f += 1.0) omega.push_back(two_pi * f);
  const int n_modes = 6;
  const auto curves = dispersion_curves(ground, omega, n_modes);
  for (int n = 0; n < n_modes; ++n) CHECK_NEAR(curves.cut_on[n] / two_pi, expected[n], 1e-9);
  for (std::size_t i = 0; i < omega.size(); ++i) {
    const int below = static_cast<int>(std::count_if(expected.begin(), expected.end(),
                                                      [&](Real fc) { return fc < omega[i] / two_pi; }));
    CHECK(curves.mode_count[i] == below);
  }
}

TEST(roots_are_singular_points_of_the_surface_stiffness) {
  // At each root the 2x2 surface stiffness (the complex kernel, undamped) is singular:
  // sigma_min / sigma_max <= 1e-8 (root tolerance 1e-10 times the sensitivity
  // kappa |dK/dkappa| / sigma_max, at most ~100 here; 3e-11 observed), while 1e-4 away it is
  // at least 1e-6 (a genuine, simple singularity).
  const LayeredGround ground({Layer{undamped(soft), 2.0}}, undamped(half));
  std::vector<Real> omega;
  for (Real f : {5.0, 13.0, 30.0, 60.0, 100.0}) omega.push_back(two_pi * f);
  const auto curves = dispersion_curves(ground, omega, 4);
  const auto ratio = [&](Real kappa, Real w) {
    const Eigen::JacobiSVD<Matrix2c> svd(ground.surface_stiffness(kappa, w));
    return svd.singularValues()(1) / svd.singularValues()(0);
  };
  for (std::size_t i = 0; i < omega.size(); ++i)
    for (int n = 0; n < 4; ++n) {
      const Real c = curves.phase_velocity(i, n);
      if (std::isnan(c)) continue;
      CHECK(ratio(omega[i] / c, omega[i]) <= 1e-8);
      CHECK(ratio(omega[i] / (c * (1 + 1e-4)), omega[i]) >= 1e-6);
    }
}

TEST(modes_are_ordered_and_counted) {
  const LayeredGround ground({Layer{soft, 1.5}, Layer{medium, 2.0}, Layer{soft, 1.0}}, half);
  std::vector<Real> omega;
  for (Real f = 0.5; f <= 150.0; f += 0.5) omega.push_back(two_pi * f);
  const int n_modes = 5;
  const auto curves = dispersion_curves(ground, omega, n_modes);
  for (std::size_t i = 0; i < omega.size(); ++i) {
    const int present = std::min(curves.mode_count[i], n_modes);
    for (int n = 0; n < n_modes; ++n) CHECK(std::isnan(curves.phase_velocity(i, n)) == (n >= present));
    for (int n = 1; n < present; ++n) CHECK(curves.phase_velocity(i, n) > curves.phase_velocity(i, n - 1));
    for (int n = 0; n < present; ++n) CHECK(curves.phase_velocity(i, n) <= half.shear_wave_speed());
  }
}

TEST(dispersion_rejects_bad_input) {
  const LayeredGround ground({Layer{soft, 2.0}}, half);
  CHECK_THROWS(dispersion_curves(ground, {1.0}, 0));
  CHECK_THROWS(dispersion_curves(ground, {-1.0}, 1));
  CHECK_THROWS(dispersion_curves(ground, {std::nan("")}, 1));
  CHECK_THROWS(dispersion_curves(ground, {1.0}, 1, 0.0));
  CHECK_THROWS(dispersion_curves(ground, {1.0}, 1, 0.1));
}
