// The exact stiffness-matrix method: closed forms, symmetry, continuity across the basis
// switches, validation.
#include "check.hpp"
#include "railvib/ground/layered_ground.hpp"

using namespace railvib;
using namespace railvib::ground;

namespace {
const Material half{360e6, 0.49, 2000.0, 0.1};
const Material soft{30e6, 0.47, 1550.0, 0.1};

// Lamb's compliance rewritten without cancellation and evaluated in long double:
// G = alpha (4 kappa^2 alpha nu + zeta^2) / (mu N), N = 16 kappa^6 (1 - q) + 16 kappa^4 kP^2
//     - 24 kappa^4 kS^2 + 8 kappa^2 kS^4 - kS^6 (the Rayleigh function times its conjugate
//     partner, divided by kS^2).
std::complex<long double> lamb(const Material& m, long double k, long double w) {
  using C = std::complex<long double>;
  const C mu = C(m.shear_modulus(), m.shear_modulus() * m.loss_factor * (w > 0 ? 1 : -1));
  const long double q = m.shear_to_p_modulus_ratio();
  const C ks2 = (long double)m.density * w * w / mu, kp2 = q * ks2;
  C a = std::sqrt(k * k - kp2), n = std::sqrt(k * k - ks2);
  if (a.real() < 0) a = -a;
  if (n.real() < 0) n = -n;
  const C zeta = 2.0L * k * k - ks2;
  const C N = 16.0L * k * k * k * k * k * k * (1.0L - q) + 16.0L * k * k * k * k * kp2 - 24.0L * k * k * k * k * ks2 +
              8.0L * k * k * ks2 * ks2 - ks2 * ks2 * ks2;
  return a * (4.0L * k * k * a * n + zeta * zeta) / (mu * N);
}
}  // namespace

TEST(halfspace_matches_lamb) {
  const LayeredGround ground({}, half);
  for (Real k : {1e-3, 0.1, 1.0, 5.0, 30.0, 1e2, 1e3, 1e4})
    for (Real f : {0.5, 1.0, 10.0, 100.0, 500.0}) {
      const auto ref = lamb(half, k, 2 * pi * f);
      // 1e-10: rounding of the double-precision 2x2 solve, with margin.
      CHECK_NEAR(ground.surface_compliance(k, 2 * pi * f), Complex(ref.real(), ref.imag()), 1e-10);
    }
}

TEST(static_halfspace_is_boussinesq) {
  const LayeredGround ground({}, half);
  for (Real k : {1e-6, 1e-2, 1.0, 1e4})
    CHECK_NEAR(ground.surface_compliance(k, 0.0), (1 - half.poisson_ratio) / (half.shear_modulus() * k), 1e-12);
  CHECK(std::isinf(ground.surface_compliance(0.0, 0.0).real()));
}

TEST(layer_stiffness_is_symmetric) {
  // Reciprocity: with the (u_x/i, u_z) scaling the P-SV stiffness is complex symmetric.
  for (Real h : {0.01, 0.2, 2.0, 50.0})
    for (Real k : {0.0, 0.05, 0.9, 3.0, 40.0, 3e3})
      for (Real f : {0.0, 1.0, 13.0, 200.0}) {
        if (k == 0 && f == 0) continue;
        const Matrix4c K = layer_stiffness(Layer{soft, h}, k, 2 * pi * f);
        CHECK((K - K.transpose()).norm() <= 1e-9 * K.norm());
      }
}

TEST(compliance_is_continuous_across_basis_switches) {
  // The basis changes where Re(alpha h) or Re(nu h) crosses 0.5 or 2, and where |k_S|
  // crosses kappa; on both sides of each the compliance of one layer on a half-space must
  // agree with a layer split in two (which sits on the other side of the switch).
  for (Real k : {0.24, 0.25, 0.26, 0.99, 1.0, 1.01, 5.0})
    for (Real f : {0.0, 3.0, 12.0, 40.0}) {
      const Real w = 2 * pi * f;
      const LayeredGround one({Layer{soft, 2.0}}, half);
      const LayeredGround two({Layer{soft, 0.7}, Layer{soft, 1.3}}, half);
      CHECK_NEAR(two.surface_compliance(k, w), one.surface_compliance(k, w), 1e-11);
    }
}

TEST(invalid_material_throws) {
  CHECK_THROWS(LayeredGround({Layer{Material{30e6, 0.5, 1550, 0.1}, 2.0}}, half));
  CHECK_THROWS(LayeredGround({Layer{soft, 0.0}}, half));
  CHECK_THROWS(LayeredGround({}, std::nullopt));
  CHECK_THROWS(LayeredGround({}, Material{360e6, 0.3, -1.0, 0.1}));
  CHECK_THROWS(LayeredGround({}, Material{360e6, 0.3, 2000.0, -0.1}));
}
