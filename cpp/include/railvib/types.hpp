#pragma once
/// @file types.hpp
/// @brief Scalar and array aliases used across the railvib engine.

#include <complex>
#include <Eigen/Core>

namespace railvib {

using Real = double;
using Complex = std::complex<double>;

inline constexpr Real pi = 3.141592653589793238462643383279502884;
inline constexpr Complex I{0.0, 1.0};

using ArrayR = Eigen::Array<Real, Eigen::Dynamic, 1>;
using ArrayC = Eigen::Array<Complex, Eigen::Dynamic, 1>;
using Matrix2c = Eigen::Matrix<Complex, 2, 2>;
using Matrix4c = Eigen::Matrix<Complex, 4, 4>;
using Vector4c = Eigen::Matrix<Complex, 4, 1>;

}  // namespace railvib
