#pragma once
/// @file small_linear_solve.hpp
/// @brief Gaussian elimination with partial pivoting for small fixed-size complex systems.
///
/// Eigen's PartialPivLU routes a 4x4 system with a 4x4 right-hand side through its general
/// blocked kernels and selects pivots by |z| (a hypot per entry); in the stiffness-matrix
/// hot loop that was most of the time. Here everything is fixed-size and the pivot is chosen
/// by |Re z| + |Im z|, which is within a factor sqrt(2) of |z| and so keeps the growth bound
/// of partial pivoting.

#include <cmath>
#include <utility>

#include "railvib/detail/special_functions.hpp"
#include "railvib/types.hpp"

namespace railvib::detail {


/// @brief Solves A X = B for X (A: N x N, B: N x M), both passed by value and overwritten.
template <int N, int M>
Eigen::Matrix<Complex, N, M> solve(Eigen::Matrix<Complex, N, N> A, Eigen::Matrix<Complex, N, M> B) {
  for (int col = 0; col < N; ++col) {
    int pivot = col;
    Real largest = magnitude_l1(A(col, col));
    for (int row = col + 1; row < N; ++row) {
      const Real size = magnitude_l1(A(row, col));
      if (size > largest) {
        largest = size;
        pivot = row;
      }
    }
    if (pivot != col) {
      A.row(col).swap(A.row(pivot));
      B.row(col).swap(B.row(pivot));
    }
    const Complex inverse = 1.0 / A(col, col);
    for (int row = col + 1; row < N; ++row) {
      const Complex factor = A(row, col) * inverse;
      for (int k = col + 1; k < N; ++k) A(row, k) -= factor * A(col, k);
      for (int k = 0; k < M; ++k) B(row, k) -= factor * B(col, k);
    }
  }
  for (int col = N - 1; col >= 0; --col) {
    const Complex inverse = 1.0 / A(col, col);
    for (int k = 0; k < M; ++k) {
      Complex value = B(col, k);
      for (int j = col + 1; j < N; ++j) value -= A(col, j) * B(j, k);
      B(col, k) = value * inverse;
    }
  }
  return B;
}

/// @brief The same elimination for a system of any size, in place: A (N x N, row-major) is
/// destroyed and B (N x M, row-major) overwritten with X. For the many small systems of the
/// wheel-rail forces and the vehicles' receptances (N ~ 4-20), where a batched LAPACK call
/// pays more for its per-matrix overhead than for the arithmetic.
template <int FixedN = 0, int FixedM = 0>
inline void solve_in_place_(Complex* A, Complex* B, int N_, int M_) {
  // compile-time sizes where given (the loops unrolled: 1.7x for the 10 x 10 with 4
  // right-hand sides of a bogie vehicle's receptance), else the run-time ones
  const int N = FixedN ? FixedN : N_, M = FixedM ? FixedM : M_;
  for (int col = 0; col < N; ++col) {
    int pivot = col;
    Real largest = magnitude_l1(A[col * N + col]);
    for (int row = col + 1; row < N; ++row) {
      const Real size = magnitude_l1(A[row * N + col]);
      if (size > largest) {
        largest = size;
        pivot = row;
      }
    }
    if (pivot != col) {
      for (int k = 0; k < N; ++k) std::swap(A[col * N + k], A[pivot * N + k]);
      for (int k = 0; k < M; ++k) std::swap(B[col * M + k], B[pivot * M + k]);
    }
    const Complex inverse = 1.0 / A[col * N + col];
    for (int row = col + 1; row < N; ++row) {
      const Complex factor = A[row * N + col] * inverse;
      for (int k = col + 1; k < N; ++k) A[row * N + k] -= factor * A[col * N + k];
      for (int k = 0; k < M; ++k) B[row * M + k] -= factor * B[col * M + k];
    }
  }
  for (int col = N - 1; col >= 0; --col) {
    const Complex inverse = 1.0 / A[col * N + col];
    for (int k = 0; k < M; ++k) {
      Complex value = B[col * M + k];
      for (int j = col + 1; j < N; ++j) value -= A[col * N + j] * B[j * M + k];
      B[col * M + k] = value * inverse;
    }
  }
}

inline void solve_in_place(Complex* A, Complex* B, int N, int M) {
  if (N == 10 && M == 4) return solve_in_place_<10, 4>(A, B, N, M);  // a bogie vehicle's receptance
  if (N == 4 && M == 1) return solve_in_place_<4, 1>(A, B, N, M);    // a coach's wheel-rail forces
  solve_in_place_<>(A, B, N, M);
}

/// @brief 2x2 systems by the explicit inverse: for order 2 the error bound is that of
/// partial pivoting (a small multiple of cond(A) eps), at a third of its cost.
inline Eigen::Matrix<Complex, 2, 2> solve(const Eigen::Matrix<Complex, 2, 2>& A, const Eigen::Matrix<Complex, 2, 2>& B) {
  const Complex inverse_det = 1.0 / (A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0));
  Eigen::Matrix<Complex, 2, 2> X;
  for (int k = 0; k < 2; ++k) {
    X(0, k) = (A(1, 1) * B(0, k) - A(0, 1) * B(1, k)) * inverse_det;
    X(1, k) = (A(0, 0) * B(1, k) - A(1, 0) * B(0, k)) * inverse_det;
  }
  return X;
}

}  // namespace railvib::detail
