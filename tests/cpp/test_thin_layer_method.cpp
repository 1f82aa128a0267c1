// The thin-layer method: the modal sum against a direct solve of its own matrices, against
// the exact stiffness-matrix method, its convergence rate, the mesher and validation.
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/LU>

#include "check.hpp"
#include "railvib/ground/thin_layer_method.hpp"

using namespace railvib;
using namespace railvib::ground;

namespace {
const Material half{360e6, 0.49, 2000.0, 0.1};
const Material soft{30e6, 0.47, 1550.0, 0.1};

LayeredGround table2() { return LayeredGround({Layer{soft, 2.0}}, half); }
LayeredGround rigid_base() { return LayeredGround({Layer{soft, 2.0}}, std::nullopt); }

// W at the surface for a unit vertical surface load, by a direct solve of K(kappa).
Complex direct_compliance(const ThinLayerModel& model, Real kappa) {
  const Eigen::MatrixXcd K = model.dynamic_stiffness(kappa);
  Eigen::VectorXcd p = Eigen::VectorXcd::Zero(K.rows());
  p(model.nodes()) = 1.0;  // W_0
  return K.partialPivLu().solve(p)(model.nodes());
}

// Least-squares slope of log(y) against log(x).
Real loglog_slope(const std::vector<Real>& x, const std::vector<Real>& y) {
  const std::size_t n = x.size();
  Real sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Real lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}
}  // namespace

TEST(tlm_modal_sum_equals_direct_solve) {
  // The closed-form modal superposition must reproduce K(kappa)^{-1} of the same matrices:
  // this checks the linearisation, the left eigenvectors and the normalisation, not the
  // discretisation. 1e-8: the refined eigen-solution keeps ~1e-10 (modal_error()).
  for (Real f : {5.0, 40.0}) {
    const ThinLayerModel model(table2(), 2 * pi * f);
    for (Real k : {0.0, 0.05, 0.5, 1.05, 3.2, 8.0}) CHECK_NEAR(model.surface_compliance(k), direct_compliance(model, k), 1e-8);
    CHECK(model.modal_error() < 1e-8);
  }
  SublayerRule linear;
  linear.element_order = 1;
  const ThinLayerModel model(rigid_base(), 2 * pi * 20.0, linear);
  for (Real k : {0.0, 0.5, 0.93, 3.0}) CHECK_NEAR(model.surface_compliance(k), direct_compliance(model, k), 1e-8);
  // A mesh graded over four decades still gives the small-kappa G (the eigenpairs are
  // refined by inverse iteration on the sparse pencil).
  SublayerRule wide;
  wide.max_wavenumber = 1000.0;
  const ThinLayerModel graded(table2(), 2 * pi * 10.0, wide);
  CHECK(graded.modal_error() < 1e-7);
  CHECK_NEAR(graded.surface_compliance(0.1), table2().surface_compliance(0.1, 2 * pi * 10.0), 1e-3);
}

TEST(tlm_stiffness_is_symmetric) {
  // Reciprocity survives the discretisation and the complex PML thicknesses.
  const ThinLayerModel model(table2(), 2 * pi * 20.0);
  for (Real k : {0.0, 0.7, 4.0}) {
    const Eigen::MatrixXcd K = model.dynamic_stiffness(k);
    CHECK((K - K.transpose()).norm() <= 1e-12 * K.norm());
  }
}

TEST(tlm_matches_exact_table2_and_rigid_base) {
  // The recommended rule (quadratic, 12 per wavelength, kappa_max = the largest kappa asked
  // for) against the exact stiffness-matrix method, through the Rayleigh-pole peaks
  // (1.05 rad/m at 20 Hz, 3.22 at 40 Hz, 6.55 at 80 Hz): the 1 %. Observed <= 0.2 %.
  for (const auto& ground : {table2(), rigid_base()}) {
    for (Real f : {5.0, 20.0, 40.0, 80.0}) {
      const std::vector<Real> ks{0.0, 0.1, 0.3, 1.05, 2.0, 3.22, 6.55, 8.0};
      SublayerRule rule;
      rule.max_wavenumber = 8.0;
      const ThinLayerModel model(ground, 2 * pi * f, rule);
      for (Real k : ks) CHECK_NEAR(model.surface_compliance(k), ground.surface_compliance(k, 2 * pi * f), 1e-2);
    }
  }
}

TEST(tlm_halfspace_through_pml_matches_lamb) {
  // A homogeneous half-space is all buffer and PML: the exact G (the engine's, itself
  // checked against Lamb's closed form) over kappa in [0, 2 k_S], Rayleigh pole included.
  const LayeredGround ground({}, half);
  for (Real f : {2.0, 30.0}) {
    const Real w = 2 * pi * f, kS = w / half.shear_wave_speed();
    SublayerRule rule;
    rule.max_wavenumber = 2 * kS;
    const ThinLayerModel model(ground, w, rule);
    for (Real r : {0.0, 0.1, 0.5, 0.9, 1.0, 1.045, 1.1, 1.5, 2.0})
      CHECK_NEAR(model.surface_compliance(r * kS), ground.surface_compliance(r * kS, w), 1e-2);
  }
}

TEST(tlm_flexibility_matches_exact) {
  // The full 2x2 surface flexibility, including the coupling term written in its kappa -> 0
  // stable form, against the inverse of the exact surface stiffness.
  const auto ground = table2();
  const Real w = 2 * pi * 20.0;
  SublayerRule rule;
  rule.max_wavenumber = 3.0;
  const ThinLayerModel model(ground, w, rule);
  for (Real k : {0.05, 0.6, 1.5, 3.0}) {
    const Matrix2c F = model.surface_flexibility(k);
    const Matrix2c exact = ground.surface_stiffness(k, w).inverse();
    CHECK((F - exact).norm() <= 1e-2 * exact.norm());
    CHECK_NEAR(F(1, 1), model.surface_compliance(k), 1e-13);
    CHECK_NEAR(F(0, 1), F(1, 0), 1e-15);
  }
  CHECK(std::abs(model.surface_flexibility(0.0)(0, 1)) == 0.0);
}

TEST(tlm_linear_elements_converge_at_rate_two) {
  // Layer on a rigid base (no PML), 20 Hz, near the peak: linear sublayers h = 2 m / N.
  // Asymptotically the error of a linear FE eigen-solution is c h^2 (1 + O((k h)^2));
  // at 16 to 64 sublayers per wavelength (k h <= 0.4) the slope lies within 2 +- 0.2.
  const auto ground = rigid_base();
  const Real w = 2 * pi * 20.0;
  std::vector<Real> h, error;
  for (Real n : {16.0, 24.0, 32.0, 48.0, 64.0}) {
    SublayerRule rule;
    rule.element_order = 1;
    rule.sublayers_per_wavelength = n;
    rule.max_wavenumber = 1.0;
    const ThinLayerModel model(ground, w, rule);
    Real worst = 0.0;
    for (Real k : {0.3, 0.93}) worst = std::max(worst, check::relative_error(model.surface_compliance(k), ground.surface_compliance(k, w)));
    h.push_back(model.sublayers().front().thickness.real());
    error.push_back(worst);
  }
  const Real slope = loglog_slope(h, error);
  CHECK(slope > 1.8 && slope < 2.2);
  if (!(slope > 1.8 && slope < 2.2)) std::printf("  linear slope %g\n", slope);
}

TEST(tlm_mesh_follows_the_rule) {
  const auto ground = table2();
  const Real w = 2 * pi * 40.0;
  SublayerRule rule;
  const auto subs = discretise(ground, w, rule);
  const Real n = rule.sublayers_per_wavelength;
  const Real ks_soft = w / soft.shear_wave_speed();
  Real depth = 0.0;
  bool seen_pml = false;
  for (const auto& s : subs) {
    CHECK(std::abs(s.top_depth - depth) <= 1e-9 * (1 + depth));
    if (s.pml) {
      seen_pml = true;
      CHECK(s.thickness.imag() < 0.0);                                         // l (1 - i s) for omega > 0
      CHECK(std::abs(s.thickness.imag() + s.thickness.real()) <= 1e-12 * s.thickness.real());  // s = 1
    } else {
      CHECK(!seen_pml);  // the PML is at the bottom
      CHECK(s.thickness.imag() == 0.0);
      // never coarser than the local shear wavelength / n
      const Real ks = w / s.material.shear_wave_speed();
      CHECK(s.thickness.real() <= 2 * pi / (n * ks) * (1 + 1e-9));
    }
    depth += s.thickness.real();
  }
  CHECK(seen_pml);
  // In the soft layer kappa_max = 1.1 k_R(soft): ceil(2 m * n * 1.1 k_R / 2 pi) equal sublayers.
  const Real kr_soft = railvib::ground::detail::rayleigh_wavenumber(soft, w);
  CHECK(kr_soft > ks_soft);
  const int expected = static_cast<int>(std::ceil(2.0 * n * 1.1 * kr_soft / (2 * pi)));
  int in_layer = 0;
  for (const auto& s : subs) in_layer += s.top_depth < 2.0 - 1e-9 ? 1 : 0;
  CHECK(in_layer == expected);
  // The PML reaches 2 P wavelengths of the half-space.
  const Real lambda_p = 2 * pi * half.p_wave_speed() / w;
  Real pml_depth = 0.0;
  for (const auto& s : subs) pml_depth += s.pml ? s.thickness.real() : 0.0;
  CHECK_NEAR(pml_depth, rule.pml_depth * lambda_p, 1e-9);
  // A rigid base: no PML, the bottom node fixed.
  for (const auto& s : discretise(rigid_base(), w, rule)) CHECK(!s.pml);
}

TEST(tlm_rayleigh_wavenumber) {
  // c_R of the Table 2 half-space (nu = 0.49): 234.48 m/s (railvib.rayleigh_wave_speed,
  // and Table 2's 233 m/s after rounding); nu = 0.25: c_R = 0.9194 c_S (textbook).
  CHECK_NEAR(2 * pi * 10.0 / railvib::ground::detail::rayleigh_wavenumber(half, 2 * pi * 10.0), 234.4824, 1e-5);
  const Material poisson{2.5e8, 0.25, 2000.0, 0.0};
  CHECK_NEAR(railvib::ground::detail::shear_wavenumber(poisson, 3.0) / railvib::ground::detail::rayleigh_wavenumber(poisson, 3.0), 0.919402, 1e-5);
}

TEST(tlm_negative_frequency_is_conjugate) {
  const auto ground = table2();
  const ThinLayerModel plus(ground, 2 * pi * 15.0), minus(ground, -2 * pi * 15.0);
  for (Real k : {0.0, 0.4, 1.0, 2.5}) CHECK_NEAR(minus.surface_compliance(k), std::conj(plus.surface_compliance(k)), 1e-9);
}

TEST(tlm_undamped_surface_waves_are_poles_of_the_exact_compliance) {
  // Undamped Table 2 ground at 40 Hz: the TLM modes slower than the half-space shear wave
  // are real, and the exact G has a pole within 0.1 % of each: |G| there exceeds |G| 1 %
  // away tenfold (a residue over 2 kappa dkappa: an error of 1e-3 would give a ratio of 10).
  Material soft0 = soft, half0 = half;
  soft0.loss_factor = half0.loss_factor = 0.0;
  const LayeredGround ground({Layer{soft0, 2.0}}, half0);
  const Real w = 2 * pi * 40.0;
  const ThinLayerModel model(ground, w);
  const Eigen::VectorXcd k = model.modal_wavenumbers();
  const Real k_half = w / half0.shear_wave_speed();
  int found = 0;
  for (Eigen::Index j = 0; j < k.size(); ++j) {
    if (!(k(j).real() > 1.001 * k_half) || std::abs(k(j).imag()) > 1e-3 * k(j).real() || model.pml_fraction()(j) > 0.5)
      continue;
    ++found;
    const Real kr = k(j).real();
    const Real at = std::abs(ground.surface_compliance(kr, w));
    const Real aside = std::max(std::abs(ground.surface_compliance(0.99 * kr, w)), std::abs(ground.surface_compliance(1.01 * kr, w)));
    CHECK(at > 10.0 * aside);
  }
  CHECK(found == 3);  // c = 78, 146, 220 m/s
}

TEST(tlm_invalid_input_throws) {
  const auto ground = table2();
  CHECK_THROWS(ThinLayerModel(ground, 0.0));  // a half-space needs omega != 0
  CHECK(std::isfinite(ThinLayerModel(rigid_base(), 0.0).surface_compliance(1.0).real()));
  SublayerRule bad;
  bad.element_order = 3;
  CHECK_THROWS(ThinLayerModel(ground, 1.0, bad));
  bad = SublayerRule{};
  bad.sublayers_per_wavelength = 0.0;
  CHECK_THROWS(ThinLayerModel(ground, 1.0, bad));
  bad = SublayerRule{};
  bad.max_wavenumber = -1.0;
  CHECK_THROWS(ThinLayerModel(ground, 1.0, bad));
  bad = SublayerRule{};
  bad.max_sublayers = 10;  // the rule needs more
  CHECK_THROWS(ThinLayerModel(ground, 1.0, bad));
  bad = SublayerRule{};
  bad.pml_stretch = 0.0;
  CHECK_THROWS(ThinLayerModel(ground, 1.0, bad));
}
