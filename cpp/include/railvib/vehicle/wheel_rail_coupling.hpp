#pragma once
/// @file wheel_rail_coupling.hpp
/// @brief The coupling matrices of a train for a unit roughness harmonic (paper Eq. 22) at
/// many excitation frequencies (docs/model.md, 'Hertz contact and the wheel-rail forces'),
/// the reduced forces solved node by node from them (reduced_forces below; the caller,
/// python/railvib/vehicle/train_model.py, batches the dense solves of long trains in LAPACK
/// instead), and the observation forces of the spectra at a node from interpolated inverses
/// of C (interpolated_observation_forces below).
///
/// A roughness harmonic exp(i beta x) at Omega = c beta reaches axle l (at x = a_l + c t) with
/// the phase e_l^* = exp(i beta a_l). With C = Sigma_T + Sigma_R + diag(1/k_H) (train
/// receptance, rail receptance in the moving frame, Hertz compliance; all at Omega) the forces
/// solve C P = -conj(e) (Eq. 22). The spectra use the reduced forces Q_l = P_l e_l, from which
/// the fast phase of the roughness along the train has dropped out
/// (python/railvib/prediction/spectra.py):
///   Q = -e o C^-1 conj(e),   e_l = exp(-i Omega a_l / c).
/// Sigma_R(Omega)_lk = w_R(a_l - a_k) is read from a table of the rail receptance at the
/// distinct axle distances on positive frequencies, interpolated by 4-point Lagrange
/// polynomials in ln f (conjugated for Omega < 0); Sigma_T is block diagonal (one block per
/// vehicle, given at every Omega by the caller, which owns the vehicle models).
/// The table may be cut into pieces at breaks: excitation frequencies where w_R jumps (an
/// undamped track-ground wave met by the moving-load line, docs/model.md, section 10). On
/// either side of a break w_R is analytic (the pole's residue wave is there or it is not), so
/// the stencil of a frequency takes its rows from its own piece only, extrapolating over the
/// small gap between the piece's last row and the break, and never straddles the jump.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "railvib/detail/lagrange_interpolation.hpp"
#include "railvib/detail/small_linear_solve.hpp"
#include "railvib/types.hpp"

namespace railvib::vehicle {

/// @brief The train's layout for the coupling: M axles, their blocks and contacts.
struct TrainLayout {
  std::vector<Real> positions;              ///< a_l [m], M of them
  std::vector<std::size_t> distance_index;  ///< M x M, row-major: column of w_R(a_l - a_k) in the table
  std::vector<Real> contact_compliance;     ///< 1/k_H [m/N] per axle (0 for a rigid contact)
  /// A vehicle's wheelsets: axles start .. start + size - 1, its Sigma_W at every Omega from
  /// `receptance` (n x size x size, row-major), which several blocks may share.
  struct Block {
    std::size_t start, size;
    const Complex* receptance;
  };
  std::vector<Block> blocks;

  std::size_t axles() const { return positions.size(); }

  /// @throws std::invalid_argument if the pieces do not fit together
  void validate(std::size_t distances) const {
    const std::size_t M = axles();
    if (M == 0) throw std::invalid_argument("a train needs at least one axle");
    if (distance_index.size() != M * M) throw std::invalid_argument("distance_index must be M x M");
    if (contact_compliance.size() != M) throw std::invalid_argument("contact_compliance must have one value per axle");
    for (std::size_t d : distance_index)
      if (d >= distances) throw std::invalid_argument("distance_index out of the table's range");
    for (const Block& b : blocks)
      if (b.start + b.size > M || !b.receptance) throw std::invalid_argument("a vehicle block lies outside the train");
  }
};

/// @brief The rail receptances at the distinct distances on ln f, for interpolation.
struct RailTable {
  std::vector<Real> log_frequency;  ///< ln f [Hz] of the rows, increasing
  const Complex* values;            ///< rows x distances, row-major
  std::size_t distances;
  /// ln f of the breaks (increasing, each strictly between two rows): w_R jumps there
  std::vector<Real> log_breaks = {};
};

/// The rows [begin, end) of the piece of `grid` between the breaks around x (the whole grid
/// without breaks); a break equal to x counts as below it.
inline void table_piece(const std::vector<Real>& grid, const std::vector<Real>& breaks, Real x, std::size_t& begin,
                        std::size_t& end) {
  const auto k = static_cast<std::size_t>(std::upper_bound(breaks.begin(), breaks.end(), x) - breaks.begin());
  begin = k == 0 ? 0 : static_cast<std::size_t>(std::upper_bound(grid.begin(), grid.end(), breaks[k - 1]) - grid.begin());
  end = k == breaks.size() ? grid.size()
                           : static_cast<std::size_t>(std::lower_bound(grid.begin(), grid.end(), breaks[k]) - grid.begin());
}

/// 4-point Lagrange weights in ln f (2 or 3 points on a short piece), clamped to the table's
/// ends, the rows taken from x's own piece between the breaks (extrapolated from its end rows
/// over the gap to a break): the first row and the weights of rows first .. first + count - 1.
inline std::size_t interpolation_weights(const std::vector<Real>& grid, const std::vector<Real>& breaks, Real x,
                                         Real* weight, std::size_t& count) {
  x = std::clamp(x, grid.front(), grid.back());
  std::size_t begin = 0, end = grid.size();
  table_piece(grid, breaks, x, begin, end);
  count = std::min<std::size_t>(4, end - begin);
  const std::size_t first = begin + railvib::detail::stencil_start(grid.data() + begin, end - begin, x, count);
  railvib::detail::lagrange_weights(x, &grid[first], count, weight);
  return first;
}

/// The same on a table without breaks.
inline std::size_t interpolation_weights(const std::vector<Real>& grid, Real x, Real* weight, std::size_t& count) {
  return interpolation_weights(grid, {}, x, weight, count);
}

/// @brief C = Sigma_T + Sigma_R + diag(1/k_H) (M x M) at node i of omega [rad/s] (finite,
/// non-zero). The rail receptances are interpolated once per distinct distance (into
/// `scratch`, which the caller may keep between nodes), then spread over the M x M pairs.
template <class Matrix>
void coupling_matrix(const TrainLayout& train, const RailTable& rail, const Real* omega, std::size_t i, Matrix&& C,
                     std::vector<Complex>* scratch = nullptr) {
  const std::size_t M = train.axles();
  if (!(std::isfinite(omega[i]) && omega[i] != 0.0))
    throw std::invalid_argument("excitation frequencies must be finite and non-zero");
  Real weight[4];
  std::size_t count = 0;
  const std::size_t row =
      interpolation_weights(rail.log_frequency, rail.log_breaks, std::log(std::abs(omega[i]) / (2.0 * pi)), weight, count);
  const bool negative = omega[i] < 0.0;
  std::vector<Complex> local;
  std::vector<Complex>& at = scratch ? *scratch : local;
  at.assign(rail.distances, Complex(0.0));
  for (std::size_t a = 0; a < count; ++a) {
    const Complex* values = rail.values + (row + a) * rail.distances;
    for (std::size_t d = 0; d < rail.distances; ++d) at[d] += weight[a] * values[d];
  }
  if (negative)
    for (Complex& w : at) w = std::conj(w);
  for (std::size_t l = 0; l < M; ++l)
    for (std::size_t k = 0; k < M; ++k) C(l, k) = at[train.distance_index[l * M + k]];
  for (const auto& b : train.blocks) {
    const Complex* block = b.receptance + i * b.size * b.size;
    for (std::size_t l = 0; l < b.size; ++l)
      for (std::size_t k = 0; k < b.size; ++k) C(b.start + l, b.start + k) += block[l * b.size + k];
  }
  for (std::size_t l = 0; l < M; ++l) C(l, l) += train.contact_compliance[l];
}

/// @brief The same C, and e_l = exp(-i Omega a_l / c) (M) with it, speed c > 0 [m/s].
template <class Matrix, class Vector>
void coupling_matrix(const TrainLayout& train, const RailTable& rail, const Real* omega, std::size_t i, Real speed,
                     Matrix&& C, Vector&& e, std::vector<Complex>* scratch = nullptr) {
  coupling_matrix(train, rail, omega, i, C, scratch);
  for (std::size_t l = 0; l < train.axles(); ++l) e(l) = std::polar(1.0, -omega[i] * train.positions[l] / speed);
}

/// @brief The reduced forces Q = -e o C^-1 conj(e) (M) at node i: C and e assembled by
/// coupling_matrix into the scratch C (M x M, row-major) and e (M), the system solved in
/// place (partial pivoting). Q: M values.
inline void reduced_forces(const TrainLayout& train, const RailTable& rail, const Real* omega, std::size_t i, Real speed,
                           Complex* C, Complex* e, Complex* Q, std::vector<Complex>* scratch = nullptr) {
  using RowMajor = Eigen::Matrix<Complex, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const std::size_t M = train.axles();
  coupling_matrix(train, rail, omega, i, speed, Eigen::Map<RowMajor>(C, M, M), Eigen::Map<Eigen::VectorXcd>(e, M),
                  scratch);
  for (std::size_t l = 0; l < M; ++l) Q[l] = std::conj(e[l]);
  railvib::detail::solve_in_place(C, Q, static_cast<int>(M), 1);
  for (std::size_t l = 0; l < M; ++l) Q[l] *= -e[l];
}

/// @brief The observation forces Q~ = -conj(e*) o C^-T(Omega) e* (M values into Q) at node i,
/// e*_l = exp(-i beta*_i a_l), from inverses of C on a grid of excitation frequencies
/// (python/railvib/vehicle/observation_forces.py): C^-T(|Omega|) as the Lagrange rule
/// sum_a weight[a] C^-T(grid[first + a]), four rows (a short piece weights the rest 0), and
/// C^-T(-|Omega|) = conj C^-T(|Omega|), so that for Omega < 0 the rule is applied to conj(e*)
/// and its result conjugated. inverses: the C^-1 of the grid (M x M each, row-major; rows
/// first .. first + 3 must exist), positions a_l (M). The caller applies the same rule as
/// one matrix product per stencil for long trains (BLAS); for a few vehicles, where those
/// products are too small to pay for their calls, it runs here node by node: 4 M^2 products.
inline void interpolated_observation_forces(const Complex* inverses, std::size_t M, std::size_t first,
                                            const Real* weight, Real beta, bool negative, const Real* positions,
                                            Complex* Q, Complex* star) {
  for (std::size_t l = 0; l < M; ++l) star[l] = std::polar(1.0, -beta * positions[l]);  // numpy's exp(-1j x)
  for (std::size_t k = 0; k < M; ++k) Q[k] = Complex(0.0);
  // (C^-T v)_k = sum_l v_l (C^-1)_lk: rows of C^-1 weighted by v_l, summed over the stencil
  for (std::size_t a = 0; a < 4; ++a) {
    if (weight[a] == 0.0) continue;
    const Complex* inverse = inverses + (first + a) * M * M;
    for (std::size_t l = 0; l < M; ++l) {
      const Complex v = weight[a] * (negative ? std::conj(star[l]) : star[l]);
      const Complex* row = inverse + l * M;
      for (std::size_t k = 0; k < M; ++k) Q[k] += v * row[k];
    }
  }
  for (std::size_t k = 0; k < M; ++k) Q[k] = -std::conj(star[k]) * (negative ? std::conj(Q[k]) : Q[k]);
}

}  // namespace railvib::vehicle
