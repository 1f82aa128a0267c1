#pragma once
/// @file complex_lanes.hpp
/// @brief Real and complex numbers in lanes: `lanes` values of one quantity side by side, real
/// and imaginary parts in separate contiguous arrays (structure of arrays), so that every
/// operation is a fixed-length loop the compiler turns into SIMD instructions (two doubles a
/// register with the SSE2 of any x86-64, four with AVX2 when a build enables it). Used by the
/// batched Green's function (ground/batched_compliance.hpp) to evaluate many wavenumbers at
/// once.
///
/// The arithmetic is the scalar arithmetic lane by lane: products (ac - bd, ad + bc) and
/// Smith's scaled division, the rules std::complex follows in this build (-fcx-fortran-rules),
/// so a product or quotient of lanes equals its scalar counterpart to the bit. What differs
/// from the scalar code are the exponential and the sine/cosine, evaluated here by polynomials
/// (libm's are calls, which no compiler vectorises): exp(x) = 2^n exp(r) with |r| <= ln2/2 and
/// the Taylor polynomial of degree 13 (remainder r^14/14! < 4e-18), sin and cos with the
/// argument reduced by multiples of pi/2 in three parts (exact for |y| < 2^19 pi/2) and Taylor
/// polynomials of degree 17 and 18 on |r| <= pi/4 (remainders < 1e-19): within one or two
/// units in the last place of libm's values.

#include <cmath>
#include <cstdint>
#include <cstring>

#include "railvib/types.hpp"

namespace railvib::detail {

/// How many values a lane pack holds: two SSE2 registers or one AVX2 register of doubles.
inline constexpr int lanes = 4;

#define RAILVIB_LANES for (int l = 0; l < lanes; ++l)

/// Real lanes.
struct RealLanes {
  alignas(32) Real v[lanes];
  static RealLanes all(Real x) {
    RealLanes out;
    RAILVIB_LANES out.v[l] = x;
    return out;
  }
};

/// Complex lanes: real parts and imaginary parts apart.
struct ComplexLanes {
  alignas(32) Real re[lanes];
  alignas(32) Real im[lanes];
  static ComplexLanes all(Complex z) {
    ComplexLanes out;
    RAILVIB_LANES {
      out.re[l] = z.real();
      out.im[l] = z.imag();
    }
    return out;
  }
  static ComplexLanes real(const RealLanes& x) {
    ComplexLanes out;
    RAILVIB_LANES {
      out.re[l] = x.v[l];
      out.im[l] = 0.0;
    }
    return out;
  }
  Complex at(int l) const { return Complex(re[l], im[l]); }
  void set(int l, Complex z) {
    re[l] = z.real();
    im[l] = z.imag();
  }
};

using CL = ComplexLanes;
using RL = RealLanes;

inline CL operator+(const CL& a, const CL& b) {
  CL o;
  RAILVIB_LANES {
    o.re[l] = a.re[l] + b.re[l];
    o.im[l] = a.im[l] + b.im[l];
  }
  return o;
}
inline CL operator-(const CL& a, const CL& b) {
  CL o;
  RAILVIB_LANES {
    o.re[l] = a.re[l] - b.re[l];
    o.im[l] = a.im[l] - b.im[l];
  }
  return o;
}
inline CL operator-(const CL& a) {
  CL o;
  RAILVIB_LANES {
    o.re[l] = -a.re[l];
    o.im[l] = -a.im[l];
  }
  return o;
}
inline CL operator*(const CL& a, const CL& b) {
  CL o;
  RAILVIB_LANES {
    o.re[l] = a.re[l] * b.re[l] - a.im[l] * b.im[l];
    o.im[l] = a.re[l] * b.im[l] + a.im[l] * b.re[l];
  }
  return o;
}
/// A complex constant times lanes: the full complex product, as std::complex does it.
inline CL operator*(Complex c, const CL& b) {
  CL o;
  const Real cr = c.real(), ci = c.imag();
  RAILVIB_LANES {
    o.re[l] = cr * b.re[l] - ci * b.im[l];
    o.im[l] = cr * b.im[l] + ci * b.re[l];
  }
  return o;
}
inline CL operator*(const CL& a, Complex c) { return c * a; }
inline CL operator*(Real x, const CL& b) {
  CL o;
  RAILVIB_LANES {
    o.re[l] = x * b.re[l];
    o.im[l] = x * b.im[l];
  }
  return o;
}
inline CL operator*(const CL& a, Real x) { return x * a; }
inline CL operator*(const RL& x, const CL& b) {
  CL o;
  RAILVIB_LANES {
    o.re[l] = x.v[l] * b.re[l];
    o.im[l] = x.v[l] * b.im[l];
  }
  return o;
}
inline CL operator*(const CL& a, const RL& x) { return x * a; }
/// A complex constant times real lanes: (Re c x, Im c x), as std::complex scales.
inline CL operator*(Complex c, const RL& x) {
  CL o;
  RAILVIB_LANES {
    o.re[l] = c.real() * x.v[l];
    o.im[l] = c.imag() * x.v[l];
  }
  return o;
}
inline RL operator*(Real c, const RL& x) {
  RL o;
  RAILVIB_LANES o.v[l] = c * x.v[l];
  return o;
}
inline RL operator*(const RL& x, const RL& y) {
  RL o;
  RAILVIB_LANES o.v[l] = x.v[l] * y.v[l];
  return o;
}
inline RL operator-(const RL& x) {
  RL o;
  RAILVIB_LANES o.v[l] = -x.v[l];
  return o;
}
inline CL operator+(const RL& x, const CL& b) {
  CL o;
  RAILVIB_LANES {
    o.re[l] = x.v[l] + b.re[l];
    o.im[l] = b.im[l];
  }
  return o;
}
inline CL operator+(const CL& a, const RL& x) { return x + a; }
inline CL operator-(const RL& x, const CL& b) {
  CL o;
  RAILVIB_LANES {
    o.re[l] = x.v[l] - b.re[l];
    o.im[l] = -b.im[l];
  }
  return o;
}
inline CL operator+(Real x, const CL& b) {
  CL o;
  RAILVIB_LANES {
    o.re[l] = x + b.re[l];
    o.im[l] = b.im[l];
  }
  return o;
}
inline CL operator-(const CL& a, Real x) {
  CL o;
  RAILVIB_LANES {
    o.re[l] = a.re[l] - x;
    o.im[l] = a.im[l];
  }
  return o;
}

/// Smith's division, lane by lane and without branches: the larger of |Re b|, |Im b| is the
/// pivot (GCC's complex division under -fcx-fortran-rules, step for step).
inline CL operator/(const CL& a, const CL& b) {
  CL o;
  RAILVIB_LANES {
    const bool by_imag = std::abs(b.re[l]) < std::abs(b.im[l]);
    const Real big = by_imag ? b.im[l] : b.re[l], small = by_imag ? b.re[l] : b.im[l];
    const Real ratio = small / big;
    const Real divisor = small * ratio + big;
    const Real ar = a.re[l], ai = a.im[l];
    const Real tr = by_imag ? ar * ratio + ai : ai * ratio + ar;
    const Real ti = by_imag ? ai * ratio - ar : ai - ar * ratio;
    o.re[l] = tr / divisor;
    o.im[l] = ti / divisor;
  }
  return o;
}
inline CL operator/(Real x, const CL& b) {
  CL a;
  RAILVIB_LANES {
    a.re[l] = x;
    a.im[l] = 0.0;
  }
  return a / b;
}
inline CL operator/(Complex c, const CL& b) { return CL::all(c) / b; }
inline CL operator/(const CL& a, const RL& x) {
  CL o;
  RAILVIB_LANES {
    o.re[l] = a.re[l] / x.v[l];
    o.im[l] = a.im[l] / x.v[l];
  }
  return o;
}

/// |Re z| + |Im z| per lane (see magnitude_l1()).
inline RL magnitude_l1(const CL& z) {
  RL o;
  RAILVIB_LANES o.v[l] = std::abs(z.re[l]) + std::abs(z.im[l]);
  return o;
}
/// |z| per lane, formed directly (the kernel's quantities are far from overflow).
inline RL modulus(const CL& z) {
  RL o;
  RAILVIB_LANES o.v[l] = std::sqrt(z.re[l] * z.re[l] + z.im[l] * z.im[l]);
  return o;
}

/// Per lane: where `take_a`, a, else b.
inline CL select(const bool (&take_a)[lanes], const CL& a, const CL& b) {
  CL o;
  RAILVIB_LANES {
    o.re[l] = take_a[l] ? a.re[l] : b.re[l];
    o.im[l] = take_a[l] ? a.im[l] : b.im[l];
  }
  return o;
}

namespace lane_math {
/// Rounds to the nearest integer (ties to even) for |x| < 2^51: the addition of 1.5 2^52
/// leaves no fraction bits. No libcall (SSE2 has no rounding instruction).
inline constexpr Real round_shift = 6755399441055744.0;  // 1.5 * 2^52

inline Real two_to(Real n) {  // 2^n for an integer n in [-1022, 1023]
  const Real shifted = n + 1023.0 + 4503599627370496.0;  // 2^52 + (n + 1023): n + 1023 in the low bits
  std::uint64_t bits;
  std::memcpy(&bits, &shifted, sizeof bits);
  bits <<= 52;  // the biased exponent into place, the rest shifted out
  Real out;
  std::memcpy(&out, &bits, sizeof out);
  return out;
}
}  // namespace lane_math

namespace lane_math {
/// exp(x) for a real x as 2^n exp(r), n = round(x / ln 2), r = x - n ln 2 in two parts (ln 2
/// split so that n ln2_hi is exact), the scaling in two factors so that results down to the
/// subnormals and overflow to +inf come out right.
inline Real exp_real(Real x_in) {
  constexpr Real log2e = 1.4426950408889634074;
  constexpr Real ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
  const Real x = x_in < -1400.0 ? -1400.0 : (x_in > 1400.0 ? 1400.0 : x_in);  // 2^(n/2) stays normal
  const Real n = (x * log2e + round_shift) - round_shift;
  const Real r = (x - n * ln2_hi) - n * ln2_lo;
  Real p = 1.0 + r * (1.0 / 13.0);  // reciprocals folded at compile time: no division
  p = 1.0 + r * (1.0 / 12.0) * p;
  p = 1.0 + r * (1.0 / 11.0) * p;
  p = 1.0 + r * (1.0 / 10.0) * p;
  p = 1.0 + r * (1.0 / 9.0) * p;
  p = 1.0 + r * (1.0 / 8.0) * p;
  p = 1.0 + r * (1.0 / 7.0) * p;
  p = 1.0 + r * (1.0 / 6.0) * p;
  p = 1.0 + r * (1.0 / 5.0) * p;
  p = 1.0 + r * (1.0 / 4.0) * p;
  p = 1.0 + r * (1.0 / 3.0) * p;
  p = 1.0 + r * (1.0 / 2.0) * p;
  p = 1.0 + r * p;
  const Real n1 = (0.5 * n + round_shift) - round_shift, n2 = n - n1;
  return p * two_to(n1) * two_to(n2);
}

/// sin y and cos y, the argument reduced by multiples of pi/2 in three parts (33, 33 and 53
/// bits: k pio2_1 and k pio2_2 exact for |k| < 2^20), so exact to rounding for |y| < 2^19.
inline void sin_cos(Real y, Real& sin_y, Real& cos_y) {
  constexpr Real two_over_pi = 6.36619772367581382433e-01;
  constexpr Real pio2_1 = 1.57079632673412561417e+00, pio2_2 = 6.07710050630396597660e-11,
                 pio2_3 = 2.02226624879595063154e-21;
  const Real shifted = y * two_over_pi + round_shift;
  std::uint64_t bits;
  std::memcpy(&bits, &shifted, sizeof bits);
  const Real k = shifted - round_shift;
  const Real t = ((y - k * pio2_1) - k * pio2_2) - k * pio2_3;
  const Real t2 = t * t;
  Real s = 1.0 - t2 * (1.0 / 272.0);  // sin: t (1 - t^2/(2.3) (1 - t^2/(4.5) (...))), to t^17
  s = 1.0 - t2 * (1.0 / 210.0) * s;
  s = 1.0 - t2 * (1.0 / 156.0) * s;
  s = 1.0 - t2 * (1.0 / 110.0) * s;
  s = 1.0 - t2 * (1.0 / 72.0) * s;
  s = 1.0 - t2 * (1.0 / 42.0) * s;
  s = 1.0 - t2 * (1.0 / 20.0) * s;
  s = 1.0 - t2 * (1.0 / 6.0) * s;
  s = t * s;
  Real c = 1.0 - t2 * (1.0 / 306.0);  // cos: 1 - t^2/(1.2) (1 - t^2/(3.4) (...)), to t^18
  c = 1.0 - t2 * (1.0 / 240.0) * c;
  c = 1.0 - t2 * (1.0 / 182.0) * c;
  c = 1.0 - t2 * (1.0 / 132.0) * c;
  c = 1.0 - t2 * (1.0 / 90.0) * c;
  c = 1.0 - t2 * (1.0 / 56.0) * c;
  c = 1.0 - t2 * (1.0 / 30.0) * c;
  c = 1.0 - t2 * (1.0 / 12.0) * c;
  c = 1.0 - t2 * (1.0 / 2.0) * c;
  // quadrant k mod 4 (the low bits of the shifted sum): (sin y, cos y) = (s, c), (c, -s),
  // (-s, -c), (-c, s)
  const bool swap = bits & 1u, negate_sin = bits & 2u, negate_cos = ((bits + 1u) & 2u) != 0;
  const Real sin_t = swap ? c : s, cos_t = swap ? s : c;
  sin_y = negate_sin ? -sin_t : sin_t;
  cos_y = negate_cos ? -cos_t : cos_t;
}

/// Beyond the exact reduction of sin_cos(); no argument of the ground kernel comes near it.
inline constexpr Real sin_cos_limit = 524288.0;  // 2^19
}  // namespace lane_math

/// exp(z) per lane: exp(Re z) (cos Im z + i sin Im z) by the polynomials of lane_math. Lanes
/// with |Im z| >= 2^19 are recomputed with std::exp.
inline CL exp(const CL& z) {
  CL o;
  bool far = false;
  RAILVIB_LANES {
    Real sin_y, cos_y;
    lane_math::sin_cos(z.im[l], sin_y, cos_y);
    const Real magnitude = lane_math::exp_real(z.re[l]);
    o.re[l] = magnitude * cos_y;
    o.im[l] = magnitude * sin_y;
    far = far || !(std::abs(z.im[l]) < lane_math::sin_cos_limit);
  }
  if (far)
    RAILVIB_LANES if (!(std::abs(z.im[l]) < lane_math::sin_cos_limit)) o.set(l, std::exp(z.at(l)));
  return o;
}

/// exp(z) and exp(-z) per lane, sharing the sine and cosine (for |Re z| small enough that
/// neither overflows, as in cosh and sinh).
inline void exp_pair(const CL& z, CL& e, CL& inverse) {
  bool far = false;
  RAILVIB_LANES {
    Real sin_y, cos_y;
    lane_math::sin_cos(z.im[l], sin_y, cos_y);
    const Real up = lane_math::exp_real(z.re[l]), down = lane_math::exp_real(-z.re[l]);
    e.re[l] = up * cos_y;
    e.im[l] = up * sin_y;
    inverse.re[l] = down * cos_y;
    inverse.im[l] = -(down * sin_y);
    far = far || !(std::abs(z.im[l]) < lane_math::sin_cos_limit);
  }
  if (far)
    RAILVIB_LANES if (!(std::abs(z.im[l]) < lane_math::sin_cos_limit)) {
      e.set(l, std::exp(z.at(l)));
      inverse.set(l, std::exp(-z.at(l)));
    }
}

/// sinh(z)/z per lane by its Taylor series to z^18/19!, for |Re z| + |Im z| < 1 (then
/// |z| < 1 and the next term is below 1/21! ~ 2e-20 of the sum).
inline CL sinhc_series(const CL& z) {
  const CL z2 = z * z;
  CL series = 1.0 + z2 * (1.0 / 342.0);
  for (Real d : {272.0, 210.0, 156.0, 110.0, 72.0, 42.0, 20.0, 6.0}) series = 1.0 + (z2 * (1.0 / d)) * series;
  return series;
}
/// sinh(z)/z per lane: the series where |Re z| + |Im z| < 1, else (exp(z) - exp(-z)) / (2z),
/// which cancels by less than a factor 2 there.
inline CL sinhc(const CL& z) {
  const CL series = sinhc_series(z);
  bool small[lanes];
  bool all_small = true;
  RAILVIB_LANES {
    small[l] = std::abs(z.re[l]) + std::abs(z.im[l]) < 1.0;
    all_small = all_small && small[l];
  }
  if (all_small) return series;
  CL e, inverse;
  exp_pair(z, e, inverse);
  return select(small, series, ((e - inverse) * 0.5) / z);
}

}  // namespace railvib::detail

#undef RAILVIB_LANES
