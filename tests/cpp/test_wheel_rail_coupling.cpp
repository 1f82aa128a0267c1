// The wheel-rail coupling of a train (paper Eq. 22): the interpolation of the rail table, one
// axle against its closed form (Eq. 36), several axles against a dense solve assembled by hand.
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/LU>

#include "check.hpp"
#include "railvib/vehicle/wheel_rail_coupling.hpp"

using namespace railvib;
using namespace railvib::vehicle;

namespace {

// Q = -e o C^-1 conj(e) at each omega from the engine's C and e (the Python side does the same
// solves batched in LAPACK).
void reduced_forces(const TrainLayout& train, const RailTable& rail, const Real* omega, std::size_t n, Real speed,
                    Complex* Q) {
  const std::size_t M = train.axles();
  Eigen::MatrixXcd C(M, M);
  Eigen::VectorXcd e(M);
  for (std::size_t i = 0; i < n; ++i) {
    coupling_matrix(train, rail, omega, i, speed, C, e);
    const Eigen::VectorXcd x = C.partialPivLu().solve(e.conjugate());
    for (std::size_t l = 0; l < M; ++l) Q[i * M + l] = -e(l) * x(l);
  }
}

}  // namespace

TEST(rail_table_interpolation_is_exact_for_cubics_in_log_frequency) {
  std::vector<Real> grid;
  for (int r = 0; r < 9; ++r) grid.push_back(std::log(1.0) + r * std::log(100.0) / 8.0);
  const auto cubic = [](Real x) { return 2.0 * x * x * x - 0.5 * x + 3.0; };
  for (Real x = grid.front(); x <= grid.back(); x += 0.137) {
    Real w[4];
    std::size_t count = 0;
    const std::size_t first = interpolation_weights(grid, x, w, count);
    CHECK(count == 4 && first + count <= grid.size());
    Real sum = 0.0;
    for (std::size_t a = 0; a < count; ++a) sum += w[a] * cubic(grid[first + a]);
    CHECK_NEAR(sum, cubic(x), 1e-12);
  }
  // clamped at the ends; two points: linear
  Real w[4];
  std::size_t count = 0;
  interpolation_weights(grid, grid.back() + 1.0, w, count);
  CHECK_NEAR(w[3], 1.0, 1e-15);
  std::vector<Real> two{0.0, 1.0};
  interpolation_weights(two, 0.25, w, count);
  CHECK(count == 2);
  CHECK_NEAR(w[0], 0.75, 1e-15);
}

TEST(rail_table_stencils_stay_within_their_piece_between_breaks) {
  // A cubic on either side of a jump at ln f = 1.3 (rows either side of it, 1e-3 away, as
  // the prediction puts them), another jump at 2.9: the interpolant is exact on both sides
  // everywhere, in the gaps between a piece's last row and its break too (extrapolated
  // there), which it cannot be if any stencil reached over a break.
  std::vector<Real> grid;
  for (int r = 0; r < 16; ++r) grid.push_back(0.3 * r);
  const std::vector<Real> breaks{1.3, 2.9};
  for (Real b : breaks) {
    grid.push_back(b - 1e-3);
    grid.push_back(b + 1e-3);
  }
  std::sort(grid.begin(), grid.end());
  const auto piecewise = [&](Real x) {
    if (x < breaks[0]) return 2.0 * x * x * x - 0.5 * x + 3.0;
    if (x < breaks[1]) return -x * x * x + 4.0 * x * x - 7.0;
    return 0.5 * x * x * x + x;
  };
  for (Real x = grid.front(); x <= grid.back(); x += 0.0173) {
    Real w[4];
    std::size_t count = 0;
    const std::size_t first = interpolation_weights(grid, breaks, x, w, count);
    CHECK(count == 4);
    Real sum = 0.0;
    for (std::size_t a = 0; a < count; ++a) sum += w[a] * piecewise(grid[first + a]);
    CHECK_NEAR(sum, piecewise(x), 1e-9);
  }
  // a piece of two rows: linear in it
  const std::vector<Real> short_grid{0.0, 1.0, 1.9, 2.1, 3.0, 4.0};
  const std::vector<Real> two_breaks{1.5, 2.5};
  Real w[4];
  std::size_t count = 0;
  const std::size_t first = interpolation_weights(short_grid, two_breaks, 2.0, w, count);
  CHECK(count == 2 && first == 2);
  CHECK_NEAR(w[0], 0.5, 1e-12);
}

TEST(one_axle_is_the_closed_form) {
  // Q = -e conj(e) / C = -1 / (sigma_T + sigma_R + 1/k_H) for a single axle (Eq. 36).
  const Complex sigma_R(2e-9, -1e-9), sigma_T(-3e-9, 4e-10);
  const Real kH = 2.7e9;
  std::vector<Complex> table{sigma_R, sigma_R};  // two rows, one distance: constant in f
  RailTable rail{{std::log(1.0), std::log(100.0)}, table.data(), 1};
  std::vector<Complex> block{sigma_T, std::conj(sigma_T)};  // at +Omega and -Omega
  TrainLayout train{{0.0}, {0}, {1.0 / kH}, {{0, 1, block.data()}}};
  train.validate(1);
  const Real omega[2] = {2 * pi * 10.0, -2 * pi * 10.0};
  Complex Q[2];
  reduced_forces(train, rail, omega, 2, 30.0, Q);
  CHECK_NEAR(Q[0], -1.0 / (sigma_T + sigma_R + 1.0 / kH), 1e-14);
  CHECK_NEAR(Q[1], std::conj(Q[0]), 1e-14);
}

TEST(several_axles_match_a_direct_solve) {
  // Three axles, two vehicles, arbitrary receptances: Q = -e o C^-1 conj(e).
  const std::vector<Real> a{9.3, 6.7, -4.0};
  std::vector<std::size_t> index(9);
  std::vector<Real> distances;
  for (std::size_t l = 0; l < 3; ++l)
    for (std::size_t k = 0; k < 3; ++k) {
      distances.push_back(a[l] - a[k]);
      index[l * 3 + k] = l * 3 + k;  // every pair its own column (repeats allowed)
    }
  std::vector<Complex> table(2 * 9);
  for (std::size_t d = 0; d < 9; ++d)
    table[d] = table[9 + d] = Complex(1e-9 / (1.0 + std::abs(distances[d])), -2e-10 * std::cos(distances[d]));
  RailTable rail{{std::log(0.5), std::log(500.0)}, table.data(), 9};
  const Real omega = 2 * pi * 17.0, c = 50.0;
  std::vector<Complex> first{Complex(-1e-9, 1e-10), Complex(2e-10, 0.0), Complex(2e-10, 0.0), Complex(-1.5e-9, 3e-10)};
  std::vector<Complex> second{Complex(5e-10, -2e-10)};
  TrainLayout train{a, index, {1 / 2.1e9, 1 / 2.1e9, 0.0}, {{0, 2, first.data()}, {2, 1, second.data()}}};
  Complex Q[3];
  reduced_forces(train, rail, &omega, 1, c, Q);
  Eigen::Matrix3cd C;
  Eigen::Vector3cd e;
  for (int l = 0; l < 3; ++l) {
    e(l) = std::polar(1.0, -omega * a[l] / c);
    for (int k = 0; k < 3; ++k) C(l, k) = table[static_cast<std::size_t>(l * 3 + k)];
  }
  C.block<2, 2>(0, 0) += Eigen::Map<Eigen::Matrix<Complex, 2, 2, Eigen::RowMajor>>(first.data());
  C(2, 2) += second[0];
  C(0, 0) += 1 / 2.1e9;
  C(1, 1) += 1 / 2.1e9;
  const Eigen::Vector3cd x = C.partialPivLu().solve(e.conjugate());
  for (int l = 0; l < 3; ++l) CHECK_NEAR(Q[l], -e(l) * x(l), 1e-12);
  // a layout that does not fit is refused
  TrainLayout bad = train;
  bad.blocks.push_back({2, 2, second.data()});
  CHECK_THROWS(bad.validate(9));
  const Real zero = 0.0;
  CHECK_THROWS(reduced_forces(train, rail, &zero, 1, c, Q));
}

TEST(interpolated_observation_forces_apply_the_weighted_inverses) {
  // Q~ = -conj(e*) o C^-T e* from inverses of C on a grid: with the weights of one row, the
  // forces of that row's C solved directly (Eigen's LU of C^T); with two rows weighted, the
  // weighted sum of theirs (the rule is linear in the inverses); at -Omega the conjugate rule
  // (C(-Omega) = conj C(Omega)). Three axles, two vehicles, as the direct-solve test.
  const std::vector<Real> a{9.3, 6.7, -4.0};
  std::vector<std::size_t> index(9);
  std::vector<Complex> table(3 * 9);
  for (std::size_t l = 0; l < 3; ++l)
    for (std::size_t k = 0; k < 3; ++k) {
      const Real d = a[l] - a[k];
      index[l * 3 + k] = l * 3 + k;
      for (std::size_t r = 0; r < 3; ++r)
        table[r * 9 + l * 3 + k] = Complex(1e-9 / (1.0 + std::abs(d)), -2e-10 * std::cos(d + r));
    }
  RailTable rail{{std::log(0.5), std::log(20.0), std::log(500.0)}, table.data(), 9};
  const Real grid[4] = {2 * pi * 3.0, 2 * pi * 17.0, 2 * pi * 40.0, 2 * pi * 90.0};
  std::vector<Complex> first(4 * 4), second(4);
  for (int g = 0; g < 4; ++g) {  // vehicle receptances at each grid point: any values do
    for (int j = 0; j < 4; ++j) first[g * 4 + j] = Complex(-1e-9 / (1 + g), 1e-10 * (j + 1));
    second[g] = Complex(5e-10, -2e-10 * g);
  }
  TrainLayout train{a, index, {1 / 2.1e9, 1 / 2.1e9, 0.0}, {{0, 2, first.data()}, {2, 1, second.data()}}};
  std::vector<Complex> inverses(4 * 9);
  std::vector<Eigen::Matrix3cd> C(4);
  for (std::size_t g = 0; g < 4; ++g) {
    Eigen::Vector3cd e;
    coupling_matrix(train, rail, grid, g, 50.0, C[g], e);
    Eigen::Map<Eigen::Matrix<Complex, 3, 3, Eigen::RowMajor>>(inverses.data() + 9 * g) = C[g].inverse();
  }
  const Real beta = 0.41;
  Eigen::Vector3cd star;
  for (int l = 0; l < 3; ++l) star(l) = std::polar(1.0, -beta * a[static_cast<std::size_t>(l)]);
  const auto direct = [&](const Eigen::Matrix3cd& A, const Eigen::Vector3cd& v) {
    const Eigen::Vector3cd x = A.transpose().partialPivLu().solve(v);
    Eigen::Vector3cd q;
    for (int l = 0; l < 3; ++l) q(l) = -std::conj(star(l)) * x(l);
    return q;
  };
  Complex Q[3], scratch[3];
  const Real one_row[4] = {0.0, 1.0, 0.0, 0.0};
  interpolated_observation_forces(inverses.data(), 3, 0, one_row, beta, false, a.data(), Q, scratch);
  const Eigen::Vector3cd at_17 = direct(C[1], star);
  // an inverse against a solve of a well-conditioned 3 x 3: rounding, 1e-12 of |Q~|
  for (int l = 0; l < 3; ++l) CHECK_NEAR(Q[l], at_17(l), 1e-12 * std::abs(at_17(l)));
  const Real two_rows[4] = {0.3, 0.0, 0.7, 0.0};
  interpolated_observation_forces(inverses.data(), 3, 0, two_rows, beta, false, a.data(), Q, scratch);
  const Eigen::Vector3cd mixed = 0.3 * direct(C[0], star) + 0.7 * direct(C[2], star);
  for (int l = 0; l < 3; ++l) CHECK_NEAR(Q[l], mixed(l), 1e-12 * std::abs(mixed(l)));
  // Omega < 0: C(-Omega) = conj C(Omega), e* unchanged
  interpolated_observation_forces(inverses.data(), 3, 1, one_row, beta, true, a.data(), Q, scratch);
  const Eigen::Vector3cd at_minus_40 = direct(C[2].conjugate(), star);
  for (int l = 0; l < 3; ++l) CHECK_NEAR(Q[l], at_minus_40(l), 1e-12 * std::abs(at_minus_40(l)));
}
