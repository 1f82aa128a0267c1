// The wheel-rail coupling of a train (cpp/include/railvib/vehicle/wheel_rail_coupling.hpp).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>

#include "numpy_pairs.hpp"
#include "railvib/detail/small_linear_solve.hpp"
#include "railvib/vehicle/wheel_rail_coupling.hpp"

namespace py = pybind11;
using railvib::Complex;
using railvib::Real;
using railvib::bindings::length_of;
using railvib::bindings::RealArray;
using ComplexArray = py::array_t<Complex, py::array::c_style | py::array::forcecast>;
using IndexArray = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

namespace {

/// A rail receptance table (rows on positive, increasing frequencies) with its breaks, checked.
railvib::vehicle::RailTable read_table(const RealArray& table_frequency, const ComplexArray& table,
                                       const RealArray& table_breaks) {
  if (table.ndim() != 2 || static_cast<std::size_t>(table.shape(0)) != length_of(table_frequency, "table_frequency"))
    throw std::invalid_argument("table must be (n_table_frequency, n_distances)");
  const std::size_t rows = static_cast<std::size_t>(table.shape(0));
  if (rows == 0) throw std::invalid_argument("the rail receptance table must not be empty");
  railvib::vehicle::RailTable rail{{}, table.data(), static_cast<std::size_t>(table.shape(1))};
  for (std::size_t r = 0; r < rows; ++r) {
    const Real f = table_frequency.data()[r];
    if (!(f > 0.0) || (r > 0 && !(f > table_frequency.data()[r - 1])))
      throw std::invalid_argument("table_frequency must be positive and increasing");
    rail.log_frequency.push_back(std::log(f));
  }
  // the breaks: increasing, inside the table, none on a row (each piece between them holds a row)
  const std::size_t breaks = length_of(table_breaks, "table_breaks");
  std::size_t row = 0;
  for (std::size_t b = 0; b < breaks; ++b) {
    const Real f = table_breaks.data()[b];
    if (!(f > table_frequency.data()[0] && f < table_frequency.data()[rows - 1]) ||
        (b > 0 && !(f > table_breaks.data()[b - 1])))
      throw std::invalid_argument("table_breaks [Hz] must be increasing and strictly inside the table's frequencies");
    const std::size_t below = row;
    while (row < rows && table_frequency.data()[row] < f) ++row;
    if (row == below || table_frequency.data()[row] == f)
      throw std::invalid_argument("table_breaks [Hz]: every piece of the table between breaks must hold a row, "
                                  "and no break may equal a table frequency");
    rail.log_breaks.push_back(std::log(f));
  }
  return rail;
}

/// The train and the rail table of coupling_matrices / reduced_forces, checked.
struct Coupling {
  railvib::vehicle::TrainLayout train;
  railvib::vehicle::RailTable rail;
  std::size_t n, M;
};

Coupling read_coupling(const RealArray& omega, Real speed, const RealArray& positions, const IndexArray& distance_index,
                       const RealArray& contact_compliance,
                       const std::vector<std::pair<std::size_t, ComplexArray>>& blocks,
                       const RealArray& table_frequency, const ComplexArray& table, const RealArray& table_breaks) {
  Coupling out;
  const std::size_t n = out.n = length_of(omega, "omega"), M = out.M = length_of(positions, "positions");
  if (!(std::isfinite(speed) && speed > 0.0)) throw std::invalid_argument("speed [m/s] must be finite and > 0");
  railvib::vehicle::TrainLayout& train = out.train;
  train.positions.assign(positions.data(), positions.data() + M);
  if (distance_index.ndim() != 2 || static_cast<std::size_t>(distance_index.shape(0)) != M ||
      static_cast<std::size_t>(distance_index.shape(1)) != M)
    throw std::invalid_argument("distance_index must be M x M");
  for (std::size_t q = 0; q < M * M; ++q) {
    if (distance_index.data()[q] < 0) throw std::invalid_argument("distance_index must be >= 0");
    train.distance_index.push_back(static_cast<std::size_t>(distance_index.data()[q]));
  }
  if (length_of(contact_compliance, "contact_compliance") != M)
    throw std::invalid_argument("contact_compliance must have one value per axle");
  train.contact_compliance.assign(contact_compliance.data(), contact_compliance.data() + M);
  for (const auto& [start, block] : blocks) {
    if (block.ndim() != 3 || static_cast<std::size_t>(block.shape(0)) != n || block.shape(1) != block.shape(2))
      throw std::invalid_argument("each vehicle block must be (n_omega, k, k)");
    train.blocks.push_back({start, static_cast<std::size_t>(block.shape(1)), block.data()});
  }
  out.rail = read_table(table_frequency, table, table_breaks);
  train.validate(out.rail.distances);
  return out;
}

}  // namespace

void register_vehicle(py::module_& m) {
  m.def(
      "coupling_matrices",
      [](const RealArray& omega, Real speed, const RealArray& positions, const IndexArray& distance_index,
         const RealArray& contact_compliance, const std::vector<std::pair<std::size_t, ComplexArray>>& blocks,
         const RealArray& table_frequency, const ComplexArray& table, const RealArray& table_breaks) {
        const Coupling k = read_coupling(omega, speed, positions, distance_index, contact_compliance, blocks,
                                         table_frequency, table, table_breaks);
        const std::size_t n = k.n, M = k.M;
        py::array_t<Complex> C({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(M), static_cast<py::ssize_t>(M)});
        py::array_t<Complex> e({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(M)});
        Complex* c_out = C.mutable_data();
        Complex* e_out = e.mutable_data();
        const Real* w = omega.data();
        {
          py::gil_scoped_release release;
          using RowMajor = Eigen::Matrix<Complex, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
          std::vector<Complex> scratch;
          for (std::size_t i = 0; i < n; ++i)
            railvib::vehicle::coupling_matrix(k.train, k.rail, w, i, speed, Eigen::Map<RowMajor>(c_out + i * M * M, M, M),
                                              Eigen::Map<Eigen::VectorXcd>(e_out + i * M, M), &scratch);
        }
        return py::make_tuple(C, e);
      },
      py::arg("omega"), py::arg("speed"), py::arg("positions"), py::arg("distance_index"),
      py::arg("contact_compliance"), py::arg("blocks"), py::arg("table_frequency"), py::arg("table"),
      py::arg("table_breaks") = RealArray(0),
      "(C (n_omega, M, M), e (n_omega, M)): Sigma_T + Sigma_R + diag(1/k_H) and exp(-i Omega a / c) (Eq. 22); "
      "the table interpolated within the pieces between table_breaks [Hz] (where w_R jumps)");

  m.def(
      "reduced_forces",
      [](const RealArray& omega, Real speed, const RealArray& positions, const IndexArray& distance_index,
         const RealArray& contact_compliance, const std::vector<std::pair<std::size_t, ComplexArray>>& blocks,
         const RealArray& table_frequency, const ComplexArray& table, const RealArray& table_breaks) {
        const Coupling k = read_coupling(omega, speed, positions, distance_index, contact_compliance, blocks,
                                         table_frequency, table, table_breaks);
        const std::size_t n = k.n, M = k.M;
        py::array_t<Complex> Q({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(M)});
        Complex* q_out = Q.mutable_data();
        const Real* w = omega.data();
        {
          py::gil_scoped_release release;
          std::vector<Complex> C(M * M), e(M), scratch;
          for (std::size_t i = 0; i < n; ++i)
            railvib::vehicle::reduced_forces(k.train, k.rail, w, i, speed, C.data(), e.data(), q_out + i * M, &scratch);
        }
        return Q;
      },
      py::arg("omega"), py::arg("speed"), py::arg("positions"), py::arg("distance_index"),
      py::arg("contact_compliance"), py::arg("blocks"), py::arg("table_frequency"), py::arg("table"),
      py::arg("table_breaks") = RealArray(0),
      "Q (n_omega, M) = -e o C^-1 conj(e), C and e as coupling_matrices (the reduced wheel-rail forces)");

  m.def(
      "interpolated_observation_forces",
      [](const ComplexArray& inverses, const IndexArray& first, const RealArray& weights, const RealArray& omega,
         const RealArray& wavenumber, const RealArray& positions) {
        if (inverses.ndim() != 3 || inverses.shape(1) != inverses.shape(2))
          throw std::invalid_argument("inverses must be (n_grid, M, M)");
        const std::size_t grid = static_cast<std::size_t>(inverses.shape(0));
        const std::size_t M = length_of(positions, "positions");
        if (static_cast<std::size_t>(inverses.shape(1)) != M)
          throw std::invalid_argument("inverses must be M x M, M the number of positions");
        const std::size_t n = length_of(omega, "omega");
        if (length_of(wavenumber, "wavenumber") != n || length_of(first, "first") != n)
          throw std::invalid_argument("omega, wavenumber and first must have one value per node");
        if (weights.ndim() != 2 || static_cast<std::size_t>(weights.shape(0)) != n || weights.shape(1) != 4)
          throw std::invalid_argument("weights must be (n, 4)");
        const std::int64_t* at = first.data();
        const Real* w = omega.data();
        const Real* beta = wavenumber.data();
        for (std::size_t i = 0; i < n; ++i) {
          if (at[i] < 0 || static_cast<std::size_t>(at[i]) + 4 > grid)
            throw std::invalid_argument("first must leave four rows of inverses from each");
          if (!(std::isfinite(w[i]) && w[i] != 0.0)) throw std::invalid_argument("omega must be finite and non-zero");
          if (!std::isfinite(beta[i])) throw std::invalid_argument("wavenumber must be finite");
        }
        py::array_t<Complex> Q(std::vector<py::ssize_t>{static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(M)});
        Complex* out = Q.mutable_data();
        const Complex* inverse = inverses.data();
        const Real* weight = weights.data();
        const Real* a = positions.data();
        {
          py::gil_scoped_release release;
          std::vector<Complex> star(M);
          for (std::size_t i = 0; i < n; ++i)
            railvib::vehicle::interpolated_observation_forces(inverse, M, static_cast<std::size_t>(at[i]),
                                                              weight + 4 * i, beta[i], w[i] < 0.0, a, out + i * M,
                                                              star.data());
        }
        return Q;
      },
      py::arg("inverses"), py::arg("first"), py::arg("weights"), py::arg("omega"), py::arg("wavenumber"),
      py::arg("positions"),
      "Q~ (n, M) = -conj(e*) o C^-T e*, e*_l = exp(-i beta*_i a_l), C^-T(|omega_i|) = sum_a weights[i, a] "
      "inverses[first[i] + a]^T (C^-1 on a grid), conjugated for omega_i < 0: the forces as the ground at a fixed "
      "point sees them");

  m.def(
      "solve",
      [](const ComplexArray& matrices, const ComplexArray& rhs) {
        if (matrices.ndim() != 3 || matrices.shape(1) != matrices.shape(2))
          throw std::invalid_argument("matrices must be (n, N, N)");
        if (rhs.ndim() != 3 || rhs.shape(0) != matrices.shape(0) || rhs.shape(1) != matrices.shape(1))
          throw std::invalid_argument("rhs must be (n, N, K) with the matrices' n and N");
        const std::size_t n = static_cast<std::size_t>(matrices.shape(0));
        const int N = static_cast<int>(matrices.shape(1)), K = static_cast<int>(rhs.shape(2));
        py::array_t<Complex> X({rhs.shape(0), rhs.shape(1), rhs.shape(2)});
        Complex* x = X.mutable_data();
        const Complex* a = matrices.data();
        const Complex* b = rhs.data();
        {
          py::gil_scoped_release release;
          std::copy(b, b + n * N * K, x);
          std::vector<Complex> A(static_cast<std::size_t>(N) * N);
          for (std::size_t i = 0; i < n; ++i) {
            std::copy(a + i * N * N, a + (i + 1) * N * N, A.begin());
            railvib::detail::solve_in_place(A.data(), x + i * N * K, N, K);
          }
        }
        return X;
      },
      py::arg("matrices"), py::arg("rhs"),
      "X (n, N, K) solving matrices[i] X[i] = rhs[i] (partial pivoting; small N, where a batched LAPACK call pays "
      "more per matrix than for the arithmetic)");
}
