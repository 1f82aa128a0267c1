#pragma once
/// @file thin_layer_method.hpp
/// @brief The thin-layer method (TLM) of Kausel for P-SV (generalised Rayleigh) waves: a
/// second, independent route to the surface compliance G(kappa, omega) of a layered ground.
///
/// References: E. Kausel & J. M. Roesset (1981), BSSA 71; E. Kausel & R. Peek (1982),
/// BSSA 72 ("Dynamic loads in the interior of a layered stratum: an explicit solution");
/// E. Kausel (2006), "Fundamental solutions in elastodynamics", CUP; E. Kausel &
/// J. M. de Oliveira Barbosa (2012), "PMLs: a direct approach", IJNME 90, 343-352.
///
/// ## Discretisation
/// Each layer is cut into sublayers in which the displacement varies polynomially in z
/// (linear elements, 2 nodes, or quadratic, 3 nodes) and exactly as exp(i omega t +
/// i kappa x) in x (the conventions of conventions.hpp and layer_stiffness_matrix.hpp). With
/// u_x = i U, u_z = W, T_x = sigma_xz / i = mu (U' + kappa W), T_z = sigma_zz =
/// (lambda + 2 mu) W' - lambda kappa U, the equations of motion are
///   T_x' - (lambda + 2 mu) kappa^2 U + lambda kappa W' + rho omega^2 U = 0,
///   T_z' - mu kappa (U' + kappa W) + rho omega^2 W = 0.
/// Multiplying by virtual displacements (dU, dW), integrating over a sublayer and by parts
/// (the boundary terms are the nodal forces, positive along +x/i and +z) gives
///   (A kappa^2 + B kappa + G - omega^2 M) u = p,
/// with, for shape functions N(z) and the integrals [NN] = int N N^T, [NdN] = int N N'^T,
/// [dNdN] = int N' N'^T over the sublayer,
///   A = diag(lambda + 2 mu, mu) [NN],   G = diag(mu, lambda + 2 mu) [dNdN],
///   M = rho [NN],   B_{U_i W_j} = B_{W_j U_i} = mu [NdN]_ji - lambda [NdN]_ij.
/// Thanks to the scaling u_x = i U all four matrices are symmetric (complex symmetric with
/// damping), and B couples U with W only.
///
/// ## Modes (the eigenproblem) and G by modal superposition
/// Write u = (U; W) by blocks of n nodal dofs each. The ansatz psi = (U; W / kappa) turns
/// the quadratic eigenproblem (A k^2 + B k + C) u = 0, C = G - omega^2 M, into Kausel's
/// linear eigenproblem in lambda = k^2 of size 2n (not 4n):
///   (Q + lambda P) psi = 0,  P = [A_xx  B_xz; 0  A_zz],  Q = [C_xx  0; B_zx  C_zz].
/// Its 2n eigenvalues lambda_j give the 4n modal wavenumbers +-k_j (a mode at -k_j is the
/// mirror image of the one at k_j, W flipped). If psi_j = (a_j; b_j) is a right
/// eigenvector, chi_j = (a_j; lambda_j b_j) is a left one (chi_j^T (Q + lambda_j P) = 0,
/// checked by transposing with A, B, C symmetric), so the modes are P-orthogonal:
/// chi_i^T P psi_j = m_j delta_ij, m_j = a^T A_xx a + a^T B_xz b + lambda_j b^T A_zz b
/// (= phi^T (2 k_j A + B) phi / (2 k_j) for the mode shape phi = (a; k_j b)). For a load p
/// at wavenumber kappa the same substitution gives (Q + kappa^2 P) psi = (p_x; p_z/kappa),
/// and expanding (Q + kappa^2 P)^{-1} = sum_j psi_j chi_j^T / (m_j (kappa^2 - lambda_j))
/// yields, for the surface node 0 (dofs U_0 = u_x / i, W_0 = u_z):
///   G_WW(kappa) = sum_j lambda_j b_j0^2 / (m_j (kappa^2 - lambda_j))   (= G(kappa, omega)),
///   G_UU(kappa) = sum_j a_j0^2 / (m_j (kappa^2 - lambda_j)),
///   G_UW(kappa) = G_WU = kappa sum_j a_j0 b_j0 / (m_j (kappa^2 - lambda_j)).
/// The first is Kausel's closed form for a vertical surface point load in the wavenumber
/// domain (for the 3D ground, kappa = sqrt(beta^2 + gamma^2): the vertical response
/// decouples from SH). Each +-k_j pair enters once, through k_j^2, so no branch has to be
/// chosen for G; the branch of k_j matters only for reporting modes (see
/// ThinLayerModel::modal_wavenumbers). The eigen-decomposition is done once per frequency;
/// each G(kappa) is then a sum of 2n terms. G_UW is written in the form stable at
/// kappa -> 0 (the load-on-U, response-on-W route; K^{-1} is symmetric).
///
/// ## The half-space: a buffer and perfectly matched layers (PML)
/// A rigid base needs nothing: the bottom node is fixed. A half-space is represented by
/// (1) a buffer of ordinary sublayers of the half-space material, a quarter of its shear
/// wavelength deep, and (2) below it a PML in the "direct" form of Kausel & Barbosa
/// (2012): sublayers of the same material whose thicknesses are complex,
/// h_j = l_j (1 - i s sgn omega), on a fixed bottom. A complex thickness is a
/// complex-stretched coordinate z~ = z (1 - i s sgn omega) inside the element (A and M
/// scale with h, G with 1/h, B not at all), so the element matrices are those of ordinary
/// sublayers evaluated at a complex h. A wave exp(-alpha z) of the half-space
/// (Re alpha >= 0; for omega > 0 the outgoing root has Im alpha >= 0) becomes
/// exp(-alpha z~), whose modulus decays at the rate Re(alpha) + s Im(alpha):
/// propagating waves (alpha = i k_z) are attenuated by the imaginary stretch, evanescent
/// ones keep their own decay, and the continuous PML reflects nothing at any angle or
/// kappa. What is left comes from
/// (a) the fixed bottom: a round trip exp(-2 (Re alpha + s Im alpha) L) through a PML of
///     real depth L. The worst case is the grazing P wave, kappa ~ Re k_P, where
///     alpha ~ sqrt(eta) k_P e^{i pi/4} for a loss factor eta; L = 2 P wavelengths (the
///     default `pml_depth`) leaves exp(-2 sqrt(2 eta) 4 pi) ~ 1e-5 for eta = 0.1;
/// (b) the discretisation of the PML. It follows the same rule as the ordinary sublayers
///     (below) in the stretched coordinate, so the PML converges with the sublayer size
///     like the rest (a PML whose sublayers are fixed fractions of the wavelength left an
///     h-independent floor of ~1e-2 with linear elements, and the observed rate fell to
///     1-1.5): a wave of vertical wavenumber |alpha| <= kappa_r (kappa_r at the top of the
///     PML) has |alpha| |1 - i s| in stretched coordinates and has decayed, at real depth d
///     into the PML, by at least exp(-|alpha| d / max(1, 1/s)); below d only
///     |alpha| < max(1, 1/s) `pml_reach` / d (reach 2) needs resolving, with
///     `pml_density` (0.7) times n sublayers per stretched wavelength. The sublayers thus
///     start at the size of the last buffer sublayer and grow linearly with d, 20 to 25 of
///     them at the recommended size, whatever the frequency.
/// s = 1 (`pml_stretch`) minimises the count, sqrt(1 + s^2) max(1, 1/s). Measured for the
/// Table 2 ground and its half-space at n = 12: the PML's own error on G is about 1e-4 or
/// less over kappa in [0, 2 k_S], well under the discretisation error of the ordinary
/// sublayers (1e-3). Without damping (eta = 0) grazing waves (kappa -> k_P, k_S of the
/// half-space) are not absorbed and G is wrong in narrow bands around those wavenumbers.
///
/// ## Sublayer size (the rule)
/// In every material a sublayer is at most lambda / n thick, n = sublayers_per_wavelength
/// and lambda = 2 pi / kappa_r the shortest wavelength to resolve there:
/// kappa_r(z) = max(k_S, kappa_need(z)), with k_S = |omega| / c_S of the local material
/// (undamped; P waves are longer) and kappa_need(z) the largest wavenumber
/// <= kappa_max that still reaches depth z. A wave of horizontal wavenumber kappa is
/// evanescent in every material with k_S < kappa and at z has decayed by exp(-I),
/// I(kappa, z) = int_0^z sqrt(kappa^2 - k_S(z')^2)_+ dz'; kappa_need(z) solves
/// I = `evanescent_reach` (4: e^-4 in amplitude, e^-8 in its effect back at the surface).
/// So kappa_max is resolved only near the surface and the mesh grows geometrically below.
/// kappa_max = max(max_wavenumber, 1.1 max k_R), k_R = |omega| / c_R the Rayleigh
/// wavenumber of each material: the surface waves of a layered ground are not slower
/// than the slowest of those (the fundamental mode tends to the top layer's c_R, interface
/// waves travel between c_R and c_S of the softer side), and the poles are where G is
/// most sensitive. A stratum of constant kappa_r gets ceil(H n kappa_r / 2 pi) equal
/// sublayers; a graded one, sublayers holding equal shares of int n kappa_r / (2 pi) dz.
/// Recommended: quadratic elements and n = 12 (24 nodal intervals per wavelength).
/// Measured against the exact stiffness-matrix method (LayeredGround) for the Table 2
/// ground, a layer on a rigid base and a homogeneous half-space, 2 to 80 Hz: G within
/// 0.5 % (typically 0.05 %, worst at kappa = kappa_max or at a Rayleigh-pole peak of a
/// half-space; a five-layer profile 0.2 %). The error falls as h^4 (observed log-log
/// slopes 3.6 to 4.1) with quadratic and as h^2 (1.8 to 2.0) with linear elements;
/// linear ones need n ~ 80 for 1 % at a pole.
///
/// ## Cost
/// The eigen-solve (Eigen's ComplexEigenSolver on the balanced 2n x 2n matrix -P^{-1} Q,
/// each pair then refined by inverse iteration on the sparse pencil, see refine()) is
/// O((2n)^3) and dominates: for the Table 2 ground at the recommended size, 78 nodes
/// and ~0.13 s at 20 Hz, 118 nodes and ~0.4 s at 80 Hz (2-core machine); each G(kappa)
/// afterwards costs 2n complex divisions, 1.5 to 3 microseconds, as much as one exact
/// stiffness-matrix evaluation. The exact method remains the production route; this one
/// is the independent check, and gives the modes.

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include "railvib/conventions.hpp"
#include "railvib/ground/layered_ground.hpp"
#include "railvib/ground/soil_layer.hpp"
#include "railvib/types.hpp"

namespace railvib::ground {

/// @brief How the ground is cut into sublayers and how the half-space is represented.
struct SublayerRule {
  int element_order = 2;                  ///< 1: linear sublayers (2 nodes), 2: quadratic (3 nodes)
  Real sublayers_per_wavelength = 12.0;   ///< n: a sublayer is at most lambda / n thick, > 0
  Real max_wavenumber = 0.0;              ///< kappa_max [rad/m] to resolve (at least 1.1 max k_R is)
  Real evanescent_reach = 4.0;            ///< decay exponent beyond which kappa_max is no longer resolved, > 0
  Real halfspace_buffer = 0.25;           ///< ordinary half-space sublayers above the PML [shear wavelengths], >= 0
  Real pml_depth = 2.0;                   ///< real depth of the PML [P wavelengths of the half-space], > 0
  Real pml_stretch = 1.0;                 ///< s: PML thickness l (1 - i s sgn omega), > 0
  Real pml_reach = 2.0;                   ///< decay exponent in the PML beyond which short waves are not resolved
  Real pml_density = 0.7;                 ///< sublayers per wavelength in the PML, as a fraction of n
  int max_sublayers = 4000;               ///< guard against runaway meshes (the eigenproblem is O(n^3))
};

/// @brief One sublayer: its material, its (complex in the PML) thickness and its depth.
struct Sublayer {
  Material material;
  Complex thickness;    ///< [m]; complex in the PML
  Real top_depth = 0.0; ///< real depth of its top [m] (the PML counted by its real thickness)
  bool pml = false;
};

namespace detail {

[[noreturn]] inline void reject_rule(const std::string& name, Real value, const std::string& range) {
  std::ostringstream message;
  message.precision(17);
  message << name << " must be " << range << ", got " << value;
  throw std::invalid_argument(message.str());
}

inline void validate(const SublayerRule& rule) {
  const auto bad = [](Real v) { return !std::isfinite(v); };
  if (rule.element_order != 1 && rule.element_order != 2)
    reject_rule("element_order", rule.element_order, "1 (linear) or 2 (quadratic)");
  if (bad(rule.sublayers_per_wavelength) || rule.sublayers_per_wavelength <= 0.0)
    reject_rule("sublayers_per_wavelength", rule.sublayers_per_wavelength, "finite and > 0");
  if (bad(rule.max_wavenumber) || rule.max_wavenumber < 0.0)
    reject_rule("max_wavenumber", rule.max_wavenumber, "finite and >= 0 rad/m");
  if (bad(rule.evanescent_reach) || rule.evanescent_reach <= 0.0)
    reject_rule("evanescent_reach", rule.evanescent_reach, "finite and > 0");
  if (bad(rule.halfspace_buffer) || rule.halfspace_buffer < 0.0)
    reject_rule("halfspace_buffer", rule.halfspace_buffer, "finite and >= 0 shear wavelengths");
  if (bad(rule.pml_depth) || rule.pml_depth <= 0.0)
    reject_rule("pml_depth", rule.pml_depth, "finite and > 0 P wavelengths");
  if (bad(rule.pml_stretch) || rule.pml_stretch <= 0.0)
    reject_rule("pml_stretch", rule.pml_stretch, "finite and > 0");
  if (bad(rule.pml_reach) || rule.pml_reach <= 0.0) reject_rule("pml_reach", rule.pml_reach, "finite and > 0");
  if (bad(rule.pml_density) || rule.pml_density <= 0.0)
    reject_rule("pml_density", rule.pml_density, "finite and > 0");
  if (rule.max_sublayers < 1) reject_rule("max_sublayers", rule.max_sublayers, ">= 1");
}

/// Integrals over a sublayer of unit thickness of N N^T, N N'^T and N' N'^T (exact), for
/// nodes at the top, (middle,) bottom.
struct ReferenceElement {
  Eigen::MatrixXd NN, NdN, dNdN;
  explicit ReferenceElement(int order) {
    if (order == 1) {
      NN.resize(2, 2);
      NN << 2, 1, 1, 2;
      NN /= 6.0;
      NdN.resize(2, 2);
      NdN << -1, 1, -1, 1;
      NdN /= 2.0;
      dNdN.resize(2, 2);
      dNdN << 1, -1, -1, 1;
    } else {
      NN.resize(3, 3);
      NN << 4, 2, -1, 2, 16, 2, -1, 2, 4;
      NN /= 30.0;
      NdN.resize(3, 3);
      NdN << -15, 20, -5, -20, 0, 20, 5, -20, 15;
      NdN /= 30.0;
      dNdN.resize(3, 3);
      dNdN << 7, -8, 1, -8, 16, -8, 1, -8, 7;
      dNdN /= 3.0;
    }
  }
};

/// Undamped shear wavenumber |omega| / c_S.
inline Real shear_wavenumber(const Material& m, Real omega) { return std::abs(omega) / m.shear_wave_speed(); }

/// Undamped Rayleigh wavenumber |omega| / c_R: x = (c_R / c_S)^2 is the root in (0, 1) of
/// (2 - x)^2 - 4 sqrt(1 - q x) sqrt(1 - x), q = (c_S / c_P)^2, found by bisection (the
/// function is negative just above the trivial root x = 0 and equals 1 at x = 1).
inline Real rayleigh_wavenumber(const Material& m, Real omega) {
  const Real q = m.shear_to_p_modulus_ratio();
  const auto f = [q](Real x) { return (2.0 - x) * (2.0 - x) - 4.0 * std::sqrt(1.0 - q * x) * std::sqrt(1.0 - x); };
  Real lo = 1e-6, hi = 1.0;
  for (int it = 0; it < 100; ++it) {
    const Real mid = 0.5 * (lo + hi);
    (f(mid) > 0.0 ? hi : lo) = mid;
  }
  return shear_wavenumber(m, omega) / std::sqrt(0.5 * (lo + hi));
}

/// The mesher of the file comment ("Sublayer size").
class Mesher {
 public:
  Mesher(const SublayerRule& rule, Real omega, Real kappa_max) : rule_(rule), omega_(omega), kappa_max_(kappa_max) {}

  /// Appends the sublayers of a stratum of thickness H [m] of one material. The local
  /// density of sublayers is rho(z) = n kappa_r(z) / (2 pi) (sublayers per metre); its
  /// integral Phi over the stratum, rounded up, is the number of sublayers, and the nodes
  /// sit where Phi reaches equal fractions of its total. So a stratum where kappa_r is
  /// constant gets ceil(H / (lambda / n)) equal sublayers, and a graded one sublayers
  /// that each hold the same share of Phi.
  void fill(const Material& material, Real H, std::vector<Sublayer>& out) {
    const Real k_local = shear_wavenumber(material, omega_);
    const Real top = depth_, bottom = depth_ + H;
    strata_.push_back({top, bottom, k_local});
    const auto nodes = place(top, bottom, [&](Real z) { return density(z, k_local); });
    for (std::size_t j = 1; j < nodes.size(); ++j)
      out.push_back(Sublayer{material, Complex(nodes[j] - nodes[j - 1], 0.0), nodes[j - 1], false});
    if (static_cast<int>(out.size()) > rule_.max_sublayers) too_many();
    depth_ = bottom;
  }

  /// Appends a PML of real depth L [m] (see the file comment, "The half-space"): in
  /// stretched coordinates a wave of vertical wavenumber alpha has modulus |alpha| |1 - i s|
  /// and, at real depth d into the PML, has decayed by exp(-Re(alpha (1 - i s)) d) <=
  /// exp(-|alpha| d / max(1, 1/s)); so below d only |alpha| < max(1, 1/s) reach / d is
  /// left to resolve, besides the cap |alpha| <= kappa_r at the top of the PML.
  void fill_pml(const Material& material, Real L, std::vector<Sublayer>& out) {
    const Real s = rule_.pml_stretch;
    const Real k_top = resolved_wavenumber(depth_, shear_wavenumber(material, omega_));
    const Real reach = std::max(1.0, 1.0 / s) * rule_.pml_reach;
    const Real modulus = std::sqrt(1.0 + s * s);
    const Real top = depth_;
    const auto nodes = place(top, top + L, [&](Real z) {
      const Real d = z - top;
      const Real alpha = d > 0.0 ? std::min(k_top, reach / d) : k_top;
      return rule_.pml_density * rule_.sublayers_per_wavelength * modulus * alpha / (2.0 * pi);
    });
    const Complex stretch(1.0, -s * sign_of(omega_));
    for (std::size_t j = 1; j < nodes.size(); ++j)
      out.push_back(Sublayer{material, (nodes[j] - nodes[j - 1]) * stretch, nodes[j - 1], true});
    if (static_cast<int>(out.size()) > rule_.max_sublayers) too_many();
    depth_ = top + L;
  }

  Real depth() const { return depth_; }

  [[noreturn]] void too_many() const {
    std::ostringstream message;
    message << "the sublayer rule needs more than max_sublayers = " << rule_.max_sublayers
            << " sublayers; lower sublayers_per_wavelength or max_wavenumber, or raise max_sublayers";
    throw std::invalid_argument(message.str());
  }

 private:
  struct Stratum {
    Real top, bottom, k_shear;
  };

  /// I(kappa, z) of the file comment: the decay exponent of wavenumber kappa down to z.
  Real decay_exponent(Real kappa, Real z) const {
    Real sum = 0.0;
    for (const auto& s : strata_) {
      const Real dz = std::min(z, s.bottom) - s.top;
      if (dz <= 0.0) continue;
      if (kappa > s.k_shear) sum += std::sqrt((kappa - s.k_shear) * (kappa + s.k_shear)) * dz;
    }
    return sum;
  }

  /// kappa_r(z) of the file comment: the largest wavenumber to resolve at depth z.
  Real resolved_wavenumber(Real z, Real k_local) const {
    Real kappa_need = kappa_max_;
    if (z > 0.0 && decay_exponent(kappa_max_, z) > rule_.evanescent_reach) {
      Real lo = 0.0, hi = kappa_max_;  // I(lo) <= reach < I(hi); I increases with kappa
      for (int it = 0; it < 60 && hi - lo > 1e-10 * hi; ++it) {
        const Real mid = 0.5 * (lo + hi);
        (decay_exponent(mid, z) > rule_.evanescent_reach ? hi : lo) = mid;
      }
      kappa_need = lo;
    }
    return std::max(k_local, kappa_need);
  }

  /// Sublayers per metre wanted at depth z: n kappa_r(z) / (2 pi).
  Real density(Real z, Real k_local) const {
    return rule_.sublayers_per_wavelength * resolved_wavenumber(z, k_local) / (2.0 * pi);
  }

  /// Nodes from top to bottom for a density rho(z) [sublayers per metre], rho
  /// non-increasing with z: ceil(Phi) sublayers, Phi = int rho dz, each holding Phi / count.
  template <class Density>
  std::vector<Real> place(Real top, Real bottom, Density rho) const {
    // Phi by the midpoint rule on steps of at most 1/32 of the local sublayer.
    std::vector<Real> z{top}, phi{0.0};
    const Real H = bottom - top;
    while (z.back() < bottom) {
      const Real zc = z.back();
      const Real probe = rho(zc);
      Real dz = probe > 0.0 ? 1.0 / (32.0 * probe) : H;
      dz = std::min(dz, bottom - zc);
      const Real next = (zc + dz >= bottom - 1e-15 * std::abs(bottom)) ? bottom : zc + dz;
      phi.push_back(phi.back() + rho(0.5 * (zc + next)) * (next - zc));
      z.push_back(next);
      if (z.size() > static_cast<std::size_t>(64) * static_cast<std::size_t>(rule_.max_sublayers) + 64) too_many();
    }
    const Real total = phi.back();
    const int count = std::max(1, static_cast<int>(std::ceil(total * (1.0 - 1e-9))));
    if (count > rule_.max_sublayers) too_many();
    std::vector<Real> nodes{top};
    std::size_t cursor = 1;
    for (int j = 1; j < count; ++j) {
      const Real level = total * j / count;
      while (phi[cursor] < level) ++cursor;
      const Real t = (level - phi[cursor - 1]) / (phi[cursor] - phi[cursor - 1]);
      nodes.push_back(z[cursor - 1] + t * (z[cursor] - z[cursor - 1]));
    }
    nodes.push_back(bottom);
    return nodes;
  }

  const SublayerRule& rule_;
  Real omega_, kappa_max_;
  Real depth_ = 0.0;
  std::vector<Stratum> strata_;
};

}  // namespace detail

/// @brief The sublayers of a ground at omega [rad/s] under a rule (see the file comment).
/// @throws std::invalid_argument for a bad rule, omega = 0 over a half-space, or a mesh
/// of more than rule.max_sublayers sublayers.
inline std::vector<Sublayer> discretise(const LayeredGround& ground, Real omega, const SublayerRule& rule) {
  detail::validate(rule);
  if (!std::isfinite(omega)) detail::reject_rule("omega", omega, "finite [rad/s]");
  if (ground.halfspace() && omega == 0.0)
    throw std::invalid_argument(
        "omega must be nonzero for a ground over a half-space (the thin-layer half-space is a PML, which "
        "needs waves; a static half-space has no finite-depth model)");
  // Resolve at least 10 % past the slowest Rayleigh wave of the ground's materials (see
  // the file comment): the surface-wave poles are where G is most sensitive.
  Real k_rayleigh_max = 0.0;
  for (const auto& layer : ground.layers()) k_rayleigh_max = std::max(k_rayleigh_max, detail::rayleigh_wavenumber(layer.material, omega));
  if (ground.halfspace()) k_rayleigh_max = std::max(k_rayleigh_max, detail::rayleigh_wavenumber(*ground.halfspace(), omega));
  const Real kappa_max = std::max(rule.max_wavenumber, 1.1 * k_rayleigh_max);
  std::vector<Sublayer> out;
  detail::Mesher mesher(rule, omega, kappa_max);
  for (const auto& layer : ground.layers()) mesher.fill(layer.material, layer.thickness, out);
  if (ground.halfspace()) {
    const Material& half = *ground.halfspace();
    const Real k_shear = detail::shear_wavenumber(half, omega);
    const Real lambda_s = 2.0 * pi / k_shear;
    const Real lambda_p = lambda_s * half.p_wave_speed() / half.shear_wave_speed();
    if (rule.halfspace_buffer > 0.0) mesher.fill(half, rule.halfspace_buffer * lambda_s, out);
    mesher.fill_pml(half, rule.pml_depth * lambda_p, out);
  }
  return out;
}

/// @brief The thin-layer model of a ground at one frequency: its modes, and G by modal
/// superposition for any kappa.
class ThinLayerModel {
 public:
  /// @param omega angular frequency [rad/s]; nonzero over a half-space
  /// @throws std::invalid_argument (see discretise())
  ThinLayerModel(const LayeredGround& ground, Real omega, const SublayerRule& rule = {})
      : omega_(omega), rule_(rule), sublayers_(discretise(ground, omega, rule)) {
    assemble();
    solve();
    check_against_direct_solves();
  }

  /// @brief The largest relative difference between the modal G and a direct solve of
  /// the same matrices, at kappa = 0 and at kappa = 2 pi n / h_min (the shortest wave the
  /// mesh resolves): the round-off of the eigen-solution, ~1e-10 normally. It grows when
  /// the sublayers span many decades (max_wavenumber beyond ~1e3 shear wavenumbers), which
  /// the caller should treat as a failure (the Python layer raises a warning above 1e-6).
  Real modal_error() const { return modal_error_; }

  Real omega() const { return omega_; }
  const SublayerRule& rule() const { return rule_; }
  const std::vector<Sublayer>& sublayers() const { return sublayers_; }
  /// Number of free nodes (the bottom node is fixed); the model has 2 n dofs and 2 n modes.
  int nodes() const { return n_; }

  /// @brief Squared modal wavenumbers lambda_j = k_j^2, all 2n of them [rad^2/m^2].
  const Eigen::VectorXcd& squared_wavenumbers() const { return lambda_; }

  /// @brief Modal wavenumbers k_j = sqrt(lambda_j) on the branch of waves that travel and
  /// decay away from a source towards +x, i.e. exp(i (omega t - k_j x)) with
  /// sgn(omega) Im k_j <= 0 [rad/m]. A mode with |Im lambda_j| <= 1e-4 |lambda_j| (less
  /// than 5e-5 nepers per radian: an undamped mode, whose tiny imaginary part is the
  /// PML's) is taken as non-attenuated and given Re k_j >= 0, whatever the sign of that
  /// imaginary part.
  Eigen::VectorXcd modal_wavenumbers() const {
    Eigen::VectorXcd k(lambda_.size());
    const Real s = omega_ < 0.0 ? -1.0 : 1.0;
    for (Eigen::Index j = 0; j < k.size(); ++j) {
      Complex r = std::sqrt(lambda_(j));  // Re >= 0
      const bool undamped = std::abs(lambda_(j).imag()) <= 1e-4 * std::abs(lambda_(j)) && lambda_(j).real() > 0.0;
      if (!undamped && s * r.imag() > 0.0) r = -r;
      k(j) = r;
    }
    return k;
  }

  /// @brief Modal contributions to G: G(kappa) = sum_j residues_j / (kappa^2 - lambda_j).
  const Eigen::VectorXcd& surface_residues() const { return residue_ww_; }

  /// @brief Share of each mode's |displacement|^2 that lies in the PML (0 over a rigid
  /// base): near 1 for the PML's own (non-physical) modes.
  const Eigen::VectorXd& pml_fraction() const { return pml_fraction_; }

  /// @brief |phi(surface)|^2 / max_z |phi(z)|^2 of each mode shape phi = (U; W): of order
  /// 1 for the surface waves of the ground, tiny for modes that live at depth (the PML's,
  /// the discretised continuum of the half-space, the evanescent modes of deep sublayers).
  const Eigen::VectorXd& surface_share() const { return surface_share_; }

  /// @brief G(kappa, omega) [m^3/N]: vertical surface displacement per unit vertical
  /// surface point load in the 2D wavenumber domain, by modal superposition.
  /// @param kappa horizontal wavenumber [rad/m] (G is even in kappa)
  Complex surface_compliance(Real kappa) const {
    const Complex k2 = kappa * kappa;
    Complex sum = 0.0;
    for (Eigen::Index j = 0; j < lambda_.size(); ++j) sum += residue_ww_(j) / (k2 - lambda_(j));
    return sum;
  }

  /// @brief 2x2 surface flexibility (inverse of LayeredGround::surface_stiffness), dofs
  /// (U, W) = (u_x / i, u_z) [m^3/N].
  Matrix2c surface_flexibility(Real kappa) const {
    const Complex k2 = kappa * kappa;
    Complex uu = 0.0, uw = 0.0, ww = 0.0;
    for (Eigen::Index j = 0; j < lambda_.size(); ++j) {
      const Complex d = 1.0 / (k2 - lambda_(j));
      uu += residue_uu_(j) * d;
      uw += residue_uw_(j) * d;
      ww += residue_ww_(j) * d;
    }
    Matrix2c F;
    F << uu, kappa * uw, kappa * uw, ww;
    return F;
  }

  /// @brief The assembled dynamic stiffness A kappa^2 + B kappa + G - omega^2 M, dofs
  /// ordered (U_0..U_{n-1}, W_0..W_{n-1}) from the surface down (for checks: solving it
  /// directly must give the modal result).
  Eigen::MatrixXcd dynamic_stiffness(Real kappa) const {
    const Eigen::Index n = n_;
    Eigen::MatrixXcd K(2 * n, 2 * n);
    const Real k2 = kappa * kappa;
    K.topLeftCorner(n, n) = k2 * Axx_ + Cxx_;
    K.bottomRightCorner(n, n) = k2 * Azz_ + Czz_;
    K.topRightCorner(n, n) = kappa * Bxz_;
    K.bottomLeftCorner(n, n) = kappa * Bxz_.transpose();
    return K;
  }

 private:
  void assemble() {
    const int order = rule_.element_order;
    const detail::ReferenceElement ref(order);
    const int total_nodes = order * static_cast<int>(sublayers_.size()) + 1;
    n_ = total_nodes - 1;  // the bottom node is fixed (rigid base, or the bottom of the PML)
    const Eigen::Index n = n_;
    Axx_ = Eigen::MatrixXcd::Zero(n, n);
    Azz_ = Axx_;
    Bxz_ = Axx_;
    Cxx_ = Axx_;
    Czz_ = Axx_;
    pml_node_.assign(n, false);
    const Real w2 = omega_ * omega_;
    for (std::size_t e = 0; e < sublayers_.size(); ++e) {
      const Sublayer& s = sublayers_[e];
      const Complex mu = s.material.complex_shear_modulus(omega_);
      const Complex m_p = mu / s.material.shear_to_p_modulus_ratio();  // lambda + 2 mu
      const Complex lam = m_p - 2.0 * mu;
      const Complex h = s.thickness;
      const Real rho = s.material.density;
      const int first = order * static_cast<int>(e);
      for (int a = 0; a <= order; ++a) {
        const int i = first + a;
        if (i >= n) continue;
        if (s.pml && a > 0) pml_node_[i] = true;
        for (int b = 0; b <= order; ++b) {
          const int j = first + b;
          if (j >= n) continue;
          const Real nn = ref.NN(a, b), dd = ref.dNdN(a, b);
          Axx_(i, j) += m_p * nn * h;
          Azz_(i, j) += mu * nn * h;
          Cxx_(i, j) += mu * dd / h - w2 * rho * nn * h;
          Czz_(i, j) += m_p * dd / h - w2 * rho * nn * h;
          Bxz_(i, j) += mu * ref.NdN(b, a) - lam * ref.NdN(a, b);  // B_{U_i W_j}
        }
      }
    }
  }

  void solve() {
    const Eigen::Index n = n_;
    // -P^{-1} Q by blocks: P is block upper triangular.
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu_xx(Axx_), lu_zz(Azz_);
    Eigen::MatrixXcd X(2 * n, 2 * n);
    // Azz X2 = -(Bzx, Czz)
    Eigen::MatrixXcd X2(n, 2 * n);
    X2.leftCols(n) = -lu_zz.solve(Eigen::MatrixXcd(Bxz_.transpose()));
    X2.rightCols(n) = -lu_zz.solve(Czz_);
    // Axx X1 = -(Cxx, 0) - Bxz X2
    Eigen::MatrixXcd rhs = -Bxz_ * X2;
    rhs.leftCols(n) -= Cxx_;
    X.topRows(n) = lu_xx.solve(rhs);
    X.bottomRows(n) = X2;

    // Order the dofs node by node (U_0, W_0, U_1, W_1, ...): the matrix is then graded
    // from large (thin sublayers at the surface) to small entries down its diagonal.
    Eigen::MatrixXcd Y(2 * n, 2 * n);
    const auto dof = [n](Eigen::Index r) { return (r % 2 == 0) ? r / 2 : n + r / 2; };
    for (Eigen::Index c = 0; c < 2 * n; ++c)
      for (Eigen::Index r = 0; r < 2 * n; ++r) Y(r, c) = X(dof(r), dof(c));

    // Balance the matrix (diagonal similarity, powers of 2: exact) before the QR
    // iterations: the nodal dofs of thin and thick sublayers differ in scale by (h1/h2)^2.
    Eigen::VectorXd scale = Eigen::VectorXd::Ones(2 * n);
    balance(Y, scale);

    const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> eig(Y, true);
    if (eig.info() != Eigen::Success) throw std::runtime_error("thin-layer eigenproblem did not converge");
    lambda_ = eig.eigenvalues();
    Eigen::MatrixXcd V = scale.asDiagonal() * eig.eigenvectors();
    refine(V);
    Eigen::MatrixXcd psi(2 * n, 2 * n);
    for (Eigen::Index r = 0; r < 2 * n; ++r) psi.row(dof(r)) = V.row(r);

    const Eigen::Index m = 2 * n;
    residue_ww_.resize(m);
    residue_uu_.resize(m);
    residue_uw_.resize(m);
    pml_fraction_.resize(m);
    surface_share_.resize(m);
    for (Eigen::Index j = 0; j < m; ++j) {
      const auto a = psi.col(j).head(n);
      const auto b = psi.col(j).tail(n);
      const Complex lam = lambda_(j);
      const Complex norm = (a.transpose() * (Axx_ * a)).value() + (a.transpose() * (Bxz_ * b)).value() +
                           lam * (b.transpose() * (Azz_ * b)).value();
      residue_ww_(j) = lam * b(0) * b(0) / norm;
      residue_uu_(j) = a(0) * a(0) / norm;
      residue_uw_(j) = a(0) * b(0) / norm;
      // Mode shape phi = (a; k b): its share in the PML.
      const Real k2abs = std::abs(lam);
      Real total = 0.0, in_pml = 0.0, peak = 0.0;
      for (Eigen::Index i = 0; i < n; ++i) {
        const Real e = std::norm(a(i)) + k2abs * std::norm(b(i));
        total += e;
        peak = std::max(peak, e);
        if (pml_node_[i]) in_pml += e;
      }
      pml_fraction_(j) = total > 0.0 ? in_pml / total : 0.0;
      surface_share_(j) = peak > 0.0 ? (std::norm(a(0)) + k2abs * std::norm(b(0))) / peak : 0.0;
    }
  }

  Complex direct_compliance(Real kappa) const {
    const Eigen::MatrixXcd K = dynamic_stiffness(kappa);
    Eigen::VectorXcd p = Eigen::VectorXcd::Zero(K.rows());
    p(n_) = 1.0;  // W_0
    return K.partialPivLu().solve(p)(n_);
  }

  void check_against_direct_solves() {
    Real h_min = std::numeric_limits<Real>::infinity();
    for (const auto& s : sublayers_) h_min = std::min(h_min, std::abs(s.thickness));
    const Real kappa_top = 2.0 * pi / (rule_.sublayers_per_wavelength * h_min);
    modal_error_ = 0.0;
    for (Real kappa : {0.0, kappa_top}) {
      const Complex direct = direct_compliance(kappa);
      modal_error_ = std::max(modal_error_, std::abs(surface_compliance(kappa) - direct) / std::abs(direct));
    }
  }

  /// Refines every eigenpair (lambda_j, column j of V, node-by-node dof order) by inverse
  /// iteration on the sparse, well-scaled pencil Q + sigma P itself, and the eigenvalue by
  /// the two-sided Rayleigh quotient with the left vector chi = (a; lambda b). The dense
  /// eigen-solve of -P^{-1} Q has absolute errors ~ eps ||P^{-1} Q|| ~ eps / h_min^2, which
  /// on a mesh graded over decades (a large max_wavenumber) ruin the small eigenvalues and
  /// their vectors, and with them G at small kappa (30 % at kappa = 0 for kappa_max / k_S
  /// = 1e4). A refined pair is kept only if its residual is smaller and its eigenvalue did
  /// not jump to a neighbour.
  void refine(Eigen::MatrixXcd& V) {
    const Eigen::Index n = n_, m = 2 * n;
    using Sparse = Eigen::SparseMatrix<Complex>;
    std::vector<Eigen::Triplet<Complex>> tp, tq;
    // inverse of dof(): position in the node-by-node order of a block-ordered dof
    const auto pos = [n](Eigen::Index d) { return d < n ? 2 * d : 2 * (d - n) + 1; };
    const Eigen::Index band = 2 * (rule_.element_order + 1);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = std::max<Eigen::Index>(0, i - band); j < std::min(n, i + band + 1); ++j) {
        const auto add = [](std::vector<Eigen::Triplet<Complex>>& t, Eigen::Index r, Eigen::Index c, Complex v) {
          if (v != Complex(0.0)) t.emplace_back(static_cast<int>(r), static_cast<int>(c), v);
        };
        add(tp, pos(i), pos(j), Axx_(i, j));
        add(tp, pos(i), pos(n + j), Bxz_(i, j));
        add(tp, pos(n + i), pos(n + j), Azz_(i, j));
        add(tq, pos(i), pos(j), Cxx_(i, j));
        add(tq, pos(n + i), pos(j), Bxz_(j, i));
        add(tq, pos(n + i), pos(n + j), Czz_(i, j));
      }
    Sparse P(m, m), Q(m, m);
    P.setFromTriplets(tp.begin(), tp.end());
    Q.setFromTriplets(tq.begin(), tq.end());
    const Real normP = P.norm(), normQ = Q.norm();
    // D(lambda) psi: the left vector of a right one (W rows, the odd positions, times lambda)
    const auto left = [m](const Eigen::VectorXcd& v, Complex lam) {
      Eigen::VectorXcd c = v;
      for (Eigen::Index r = 1; r < m; r += 2) c(r) *= lam;
      return c;
    };
    const auto residual = [&](const Eigen::VectorXcd& v, Complex lam) {
      return (Q * v + lam * (P * v)).norm() / ((normQ + std::abs(lam) * normP) * v.norm());
    };
    Eigen::SparseLU<Sparse> lu;
    Sparse S = Q + P;
    lu.analyzePattern(S);
    for (Eigen::Index j = 0; j < m; ++j) {
      Complex lam = lambda_(j);
      Eigen::VectorXcd v = V.col(j);
      Real res = residual(v, lam);
      const Real initial = res;
      for (int step = 0; step < 2 && res > 1e-15; ++step) {
        S = Q + lam * P;
        lu.factorize(S);
        if (lu.info() != Eigen::Success) break;
        Eigen::VectorXcd x = lu.solve(Eigen::VectorXcd(P * v));
        if (!x.allFinite() || x.norm() == 0.0) break;
        x /= x.norm();
        const Eigen::VectorXcd c = left(x, lam);
        const Complex denom = c.transpose() * (P * x);
        if (denom == Complex(0.0)) break;
        const Complex lam_new = -Complex(c.transpose() * (Q * x)) / denom;
        const Real res_new = residual(x, lam_new);
        if (!(res_new < res) || std::abs(lam_new - lambda_(j)) > 1e-3 * std::abs(lambda_(j)) + 1e-300) break;
        v = x;
        lam = lam_new;
        res = res_new;
      }
      if (res < initial) {
        V.col(j) = v;
        lambda_(j) = lam;
      }
    }
  }

  /// Parlett & Reinsch (1969) balancing by powers of 2: X <- D^{-1} X D, scale <- D.
  static void balance(Eigen::MatrixXcd& X, Eigen::VectorXd& scale) {
    const Eigen::Index m = X.rows();
    const Real radix = 2.0;
    bool converged = false;
    for (int sweep = 0; sweep < 100 && !converged; ++sweep) {
      converged = true;
      for (Eigen::Index i = 0; i < m; ++i) {
        Real c = 0.0, r = 0.0;
        for (Eigen::Index k = 0; k < m; ++k) {
          if (k == i) continue;
          c += std::abs(X(k, i));
          r += std::abs(X(i, k));
        }
        if (c == 0.0 || r == 0.0) continue;
        Real f = 1.0;
        const Real s = c + r;
        Real cc = c, rr = r;
        while (cc < rr / radix) {
          cc *= radix;
          rr /= radix;
          f *= radix;
        }
        while (cc >= rr * radix) {
          cc /= radix;
          rr *= radix;
          f /= radix;
        }
        if ((cc + rr) < 0.95 * s) {
          converged = false;
          scale(i) *= f;
          X.col(i) *= f;
          X.row(i) /= f;
        }
      }
    }
  }

  Real omega_;
  SublayerRule rule_;
  std::vector<Sublayer> sublayers_;
  int n_ = 0;
  Eigen::MatrixXcd Axx_, Azz_, Bxz_, Cxx_, Czz_;
  std::vector<bool> pml_node_;
  Eigen::VectorXcd lambda_, residue_ww_, residue_uu_, residue_uw_;
  Eigen::VectorXd pml_fraction_, surface_share_;
  Real modal_error_ = 0.0;
};

}  // namespace railvib::ground
