#pragma once
/// @file complex_arithmetic.hpp
/// @brief Complex division without the library call: GCC sends every std::complex division
/// through __divdc3 (scaling and NaN recovery), which dominated the track condensation. The
/// moduli here are physical stiffnesses, |z| between ~1e-10 and ~1e30, so |z|^2 neither
/// overflows nor underflows and the textbook formula is exact to rounding.

#include "railvib/types.hpp"

namespace railvib::detail {

/// @brief 1 / z.
inline Complex reciprocal(Complex z) {
  const Real d = 1.0 / (z.real() * z.real() + z.imag() * z.imag());
  return {z.real() * d, -z.imag() * d};
}

/// @brief a / b.
inline Complex divide(Complex a, Complex b) {
  const Real d = 1.0 / (b.real() * b.real() + b.imag() * b.imag());
  return {(a.real() * b.real() + a.imag() * b.imag()) * d, (a.imag() * b.real() - a.real() * b.imag()) * d};
}

}  // namespace railvib::detail
