#pragma once
/// @file special_functions.hpp
/// @brief Cancellation-free elementary functions used by the stiffness-matrix method:
/// sinh(z)/z and divided differences of exponentials, cosh and sinh(a s)/a between two
/// vertical wavenumbers that may nearly coincide. Templates over the scalar: complex for the
/// damped kernels, real for the undamped (dispersion) ones.

#include <algorithm>
#include <cmath>
#include <complex>

#include "railvib/types.hpp"

namespace railvib::detail {

/// @brief |Re z| + |Im z| (|x| for a real x): within sqrt(2) of the modulus, without a
/// hypot; for pivoting, branch tests and convergence tests.
inline Real magnitude_l1(Complex z) { return std::abs(z.real()) + std::abs(z.imag()); }
inline Real magnitude_l1(Real x) { return std::abs(x); }

/// @brief sinh(z)/z, exact to rounding for all z (Taylor series near 0).
template <class Scalar>
Scalar sinhc(Scalar z) {
  if (magnitude_l1(z) < 0.25) {
    // |z| <= |Re z| + |Im z| < 0.25; terms up to z^10/11!: the next is below 0.25^12/13! ~ 1e-17.
    const Scalar z2 = z * z;
    return 1.0 + z2 / 6.0 * (1.0 + z2 / 20.0 * (1.0 + z2 / 42.0 * (1.0 + z2 / 72.0 * (1.0 + z2 / 110.0))));
  }
  return std::sinh(z) / z;
}

/// @brief (exp(-a z) - exp(-b z)) / (a - b) for Re a, Re b >= 0 and z >= 0.
///
/// When |a - b| z is small the difference cancels; there
/// exp(-a z) - exp(-b z) = -2 exp(-(a+b) z/2) sinh((a-b) z/2), so the quotient is
/// -z exp(-(a+b) z/2) sinhc((a-b) z/2), free of cancellation and of overflow.
template <class Scalar>
Scalar exp_divided_difference(Scalar a, Scalar b, Real z) {
  const Scalar half_gap = 0.5 * (a - b) * z;
  if (magnitude_l1(half_gap) < 0.5) return -z * std::exp(-0.5 * (a + b) * z) * sinhc(half_gap);
  return (std::exp(-a * z) - std::exp(-b * z)) / (a - b);
}

/// @brief (cosh(a s) - cosh(b s)) / (a^2 - b^2), an entire function of a^2 and b^2.
///
/// cosh A - cosh B = 2 sinh((A+B)/2) sinh((A-B)/2) gives
/// (s^2/2) sinhc((a+b) s/2) sinhc((a-b) s/2): no cancellation for any a, b.
template <class Scalar>
Scalar cosh_divided_difference(Scalar a, Scalar b, Real s) {
  return 0.5 * s * s * sinhc(Scalar(0.5 * (a + b) * s)) * sinhc(Scalar(0.5 * (a - b) * s));
}

/// @brief (sinh(a s)/a - sinh(b s)/b) / (a^2 - b^2), an entire function of a^2 and b^2.
///
/// With x = a^2, sinh(a s)/a = sum_n x^n s^(2n+1)/(2n+1)!, whose divided difference is
/// sum_{n>=1} s^(2n+1)/(2n+1)! h_{n-1}(x1, x2), h_m the complete homogeneous polynomial
/// (h_m = x1 h_{m-1} + x2^m). That series is used while |a s| and |b s| are at most 3
/// (terms fall like 9^n/(2n+1)!). Beyond, the two arguments of the callers are at least
/// 15 % apart (a propagating and an evanescent wave, or two propagating waves of different
/// speed) and the direct quotient loses at most a few bits.
template <class Scalar>
Scalar sinh_over_divided_difference(Scalar a, Scalar b, Real s) {
  const Real reach = std::max(std::abs(a), std::abs(b)) * std::abs(s);
  if (reach <= 3.0) {
    const Scalar x1 = a * a, x2 = b * b;
    const Real s2 = s * s;
    Scalar h = 1.0, x2_power = 1.0;
    Real coefficient = s * s2 / 6.0;  // s^3/3!
    Scalar sum = coefficient * h;
    for (int n = 2; n < 40; ++n) {
      x2_power *= x2;
      h = x1 * h + x2_power;
      coefficient *= s2 / (Real(2 * n) * Real(2 * n + 1));
      const Scalar term = coefficient * h;
      sum += term;
      // |Re| + |Im| is within sqrt(2) of the modulus: a cheap, safe stopping test.
      if (magnitude_l1(term) < 1e-17 * magnitude_l1(sum)) break;
    }
    return sum;
  }
  return (s * sinhc(Scalar(a * s)) - s * sinhc(Scalar(b * s))) / ((a - b) * (a + b));
}

}  // namespace railvib::detail
