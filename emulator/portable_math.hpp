#pragma once
// Elementary functions of our own for everything that feeds a run's output: sin, cos, tan, atan,
// atan2, exp, log, pow (of a positive base) and hypot.
//
// Why not std::: glibc chooses a variant of sin, cos, tan, atan, atan2, exp, log and pow at run time
// by CPU (FMA and AVX2 or not), and the variants differ in the last bit. A recording made on one
// machine then replayed with other bits on another (measured: every model's digest changes with
// GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA), and another glibc version or an ARM board would differ
// again. These use only +, -, *, /, sqrt and exact operations (frexp, ldexp, fmod, copysign),
// in a fixed order, without FMA (-ffp-contract=off), so IEEE 754 gives the same bits on every machine.
//
// Accuracy, measured against glibc (tests/emulator/portable_math_test.cpp): exp and hypot within 1
// ulp, sin, cos, atan, atan2 and log within 2, tan and pow within 3. sin, cos and tan reduce by pi/2
// in three parts: accurate for |x| below 2^20 pi/2 (1.6e6 rad; the model's angles stay below 1e4
// rad); beyond 2^30 deterministic but not accurate.
// Coefficients: near-minimax Chebyshev fits, derived by tools/derive_portable_math.py (mpmath);
// docs/portable_math.md.

#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace hilemu::emulator::portable {

namespace detail {

// The polynomial sum over i < Count of c[N - 1 - (Low + i)] z^i (c highest degree first), split as
// low(z) + z^m high(z), m the largest power of two below Count (Estrin's scheme): the halves do not
// wait for each other, which shortens the chain of dependent operations against Horner's rule. The
// order is fixed by the template, and with it the bits.
template <std::size_t Low, std::size_t Count, std::size_t N>
constexpr double estrin(double z, const std::array<double, N>& c) {
  if constexpr (Count == 1) {
    return c[N - 1 - Low];
  } else {
    constexpr std::size_t m = std::bit_floor(Count - 1);
    double z_to_m = z;
    for (std::size_t power = 1; power < m; power *= 2) z_to_m = z_to_m * z_to_m;
    return estrin<Low, m, N>(z, c) + z_to_m * estrin<Low + m, Count - m, N>(z, c);
  }
}

template <std::size_t N>
constexpr double polynomial(double z, const std::array<double, N>& highest_first) {
  return estrin<0, N, N>(z, highest_first);
}

// sin r = r + r z S(z), z = r^2, |r| <= pi/4 (1 + 2^-10).
inline constexpr std::array<double, 7> sin_coefficients{
    -0x1.ab1621c546902p-41, 0x1.61217c2a1e369p-33, -0x1.ae64540f2209ep-26, 0x1.71de3a545e7cfp-19,
    -0x1.a01a01a019927p-13, 0x1.1111111111110p-7,  -0x1.5555555555555p-3};
// cos r = 1 - z/2 + z^2 C(z).
inline constexpr std::array<double, 6> cos_coefficients{-0x1.907c17e2f080fp-37, 0x1.1eeb66c3b8406p-29,
                                                        -0x1.27e4fa15ca346p-22, 0x1.a01a019f4d18ap-16,
                                                        -0x1.6c16c16c16960p-10, 0x1.5555555555555p-5};
// atan u = u + u z A(z), |u| <= 1/16 (1 + 2^-8).
inline constexpr std::array<double, 5> atan_coefficients{
    -0x1.71479d1a3c36fp-4, 0x1.c719bace69c21p-4, -0x1.249248a798d06p-3, 0x1.9999999989dc9p-3, -0x1.5555555555553p-2};
// atan(k/8), k = 0..8, as a double and the rest.
inline constexpr std::array<double, 9> atan_eighths_high{0.0,
                                                         0x1.fd5ba9aac2f6ep-4,
                                                         0x1.f5b75f92c80ddp-3,
                                                         0x1.6f61941e4def1p-2,
                                                         0x1.dac670561bb4fp-2,
                                                         0x1.1e00babdefeb4p-1,
                                                         0x1.4978fa3269ee1p-1,
                                                         0x1.700a7c5784634p-1,
                                                         0x1.921fb54442d18p-1};
inline constexpr std::array<double, 9> atan_eighths_low{0.0,
                                                        -0x1.cd37686760c17p-59,
                                                        0x1.8ab6e3cf7afbdp-57,
                                                        -0x1.c63aae6f6e918p-56,
                                                        0x1.a2b7f222f65e2p-56,
                                                        -0x1.928df287a668fp-58,
                                                        0x1.2419a87f2a458p-56,
                                                        -0x1.8c34d25aadef6p-56,
                                                        0x1.1a62633145c07p-55};
// exp r = 1 + r + r^2 E(r), |r| <= ln2/2 (1 + 2^-10).
inline constexpr std::array<double, 11> exp_coefficients{
    0x1.1f733f411b727p-29, 0x1.af4e5274a366cp-26, 0x1.27e4db47938d1p-22, 0x1.71de01ff19a6bp-19,
    0x1.a01a01a6e1a43p-16, 0x1.a01a01abf7ed6p-13, 0x1.6c16c16c162c3p-10, 0x1.11111111100bep-7,
    0x1.5555555555556p-5,  0x1.5555555555557p-3,  0x1.0000000000000p-1};
// log(1 + f) = 2 s + s w L(w), s = f / (2 + f), w = s^2, 1 + f in [sqrt(1/2), sqrt(2)).
inline constexpr std::array<double, 8> log_coefficients{
    0x1.0c120b2636b3fp-3, 0x1.0fbd343001be7p-3, 0x1.3b1c429271c4dp-3, 0x1.745cf8c647bc8p-3,
    0x1.c71c7201ee6dfp-3, 0x1.2492492476785p-2, 0x1.9999999999a3ap-2, 0x1.5555555555555p-1};

inline constexpr double quarter_pi = 0x1.921fb54442d18p-1;
inline constexpr double half_pi_high = 0x1.921fb54442d18p+0;
inline constexpr double half_pi_low = 0x1.1a62633145c07p-54;
inline constexpr double pi_high = 0x1.921fb54442d18p+1;
inline constexpr double pi_low = 0x1.1a62633145c07p-53;
inline constexpr double two_pi = 0x1.921fb54442d18p+2;
inline constexpr double two_over_pi = 0x1.45f306dc9c883p-1;
// pi/2 = first + second + third; first and second of 33 bits, so k * first and k * second are exact
// for |k| < 2^20.
inline constexpr double half_pi_first = 0x1.921fb54400000p+0;
inline constexpr double half_pi_second = 0x1.0b4611a600000p-34;
inline constexpr double half_pi_third = 0x1.3198a2e037073p-69;
// ln2 = first + second; first of 32 bits, so k * first is exact for every k exp can meet.
inline constexpr double ln2_first = 0x1.62e42fee00000p-1;
inline constexpr double ln2_second = 0x1.a39ef35793c76p-33;
inline constexpr double ln2_high = 0x1.62e42fefa39efp-1;
inline constexpr double ln2_low = 0x1.abc9e3b39803fp-56;
inline constexpr double inverse_ln2 = 0x1.71547652b82fep+0;

// x rounded to the nearest integer, ties to even, for |x| < 2^51: adding 1.5 * 2^52 leaves no bit
// below the units. A plain addition: std::nearbyint is a library call without SSE4.1.
inline double round_to_integer(double x) {
  constexpr double shifter = 0x1.8p52;
  return (x + shifter) - shifter;
}

inline double sin_kernel(double r) {
  const double z = r * r;
  return r + r * z * polynomial(z, sin_coefficients);
}

inline double cos_kernel(double r) {
  const double z = r * r;
  const double half_z = 0.5 * z;
  const double w = 1.0 - half_z;
  // ((1 - w) - z/2) is the rounding error of w, added back.
  return w + (((1.0 - w) - half_z) + z * z * polynomial(z, cos_coefficients));
}

// x = r + quadrant pi/2, |r| <= pi/4 (1 + 2^-10); x finite.
struct QuarterTurns {
  double remainder;
  int quadrant;  // 0..3
};

inline QuarterTurns reduce_by_quarter_turns(double x) {
  if (std::abs(x) <= quarter_pi) return {x, 0};
  // Beyond 2^30 the products below would no longer be exact: first an exact remainder of 2 pi (the
  // double nearest it), which keeps the result deterministic, not accurate.
  if (std::abs(x) > 0x1p30) x = std::fmod(x, two_pi);
  const double k = round_to_integer(x * two_over_pi);
  const double r = ((x - k * half_pi_first) - k * half_pi_second) - k * half_pi_third;
  return {r, static_cast<int>(static_cast<std::int64_t>(k) & 3)};
}

// sin(r + quadrant pi/2); cos x is the sine a quarter turn on.
inline double sine_of(QuarterTurns reduced) {
  switch (reduced.quadrant & 3) {
    case 0:
      return sin_kernel(reduced.remainder);
    case 1:
      return cos_kernel(reduced.remainder);
    case 2:
      return -sin_kernel(reduced.remainder);
    default:
      return -cos_kernel(reduced.remainder);
  }
}

}  // namespace detail

inline double sin(double x) {
  if (std::abs(x) < 0x1p-26) return x;  // x^3/6 below half an ulp; keeps the sign of -0
  if (!std::isfinite(x)) return x - x;
  return detail::sine_of(detail::reduce_by_quarter_turns(x));
}

inline double cos(double x) {
  if (!std::isfinite(x)) return x - x;
  detail::QuarterTurns reduced = detail::reduce_by_quarter_turns(x);
  reduced.quadrant += 1;
  return detail::sine_of(reduced);
}

inline double tan(double x) {
  if (std::abs(x) < 0x1p-27) return x;  // x^3/3 below half an ulp; keeps the sign of -0
  if (!std::isfinite(x)) return x - x;
  const auto [r, quadrant] = detail::reduce_by_quarter_turns(x);
  const double s = detail::sin_kernel(r);
  const double c = detail::cos_kernel(r);
  return (quadrant & 1) == 0 ? s / c : -c / s;
}

namespace detail {

// atan t for t in [0, 1]: atan c + atan u, c = k/8 the eighth nearest t, u = (t - c) / (1 + t c),
// |u| <= 1/16. First the sum atan(k/8) + atan u.
inline double atan_of_eighth_plus(std::size_t k, double u) {
  const double z = u * u;
  const double atan_u = u + u * z * polynomial(z, atan_coefficients);
  return atan_eighths_high[k] + (atan_eighths_low[k] + atan_u);
}

inline double atan_of_unit_interval(double t) {
  const double k = round_to_integer(t * 8.0);
  const double c = k * 0.125;
  return atan_of_eighth_plus(static_cast<std::size_t>(k), (t - c) / (1.0 + t * c));
}

// atan(n/d) for 0 <= n <= d, d > 0: atan c + atan u as above, with u = (n - c d) / (d + c n), so one
// division; the eighth nearest n/d is counted from comparisons of 8n with (j + 1/2) d.
inline double atan_of_ratio(double n, double d) {
  if (d > 0x1p1000) {  // 8n and (j + 1/2) d must not overflow: scaled by a power of two (exact)
    n *= 0x1p-100;
    d *= 0x1p-100;
  } else if (d < 0x1p-1000) {  // nor c d and c n lose bits as subnormals
    n *= 0x1p100;
    d *= 0x1p100;
  }
  const double eight_n = 8.0 * n;
  int k = 0;
  for (int j = 0; j < 8; ++j) k += eight_n >= (j + 0.5) * d ? 1 : 0;
  const double c = k * 0.125;
  return atan_of_eighth_plus(static_cast<std::size_t>(k), (n - c * d) / (d + c * n));
}

// pi/2 - angle, angle in [0, pi/2].
inline double complement(double angle) { return (half_pi_high - angle) + half_pi_low; }

}  // namespace detail

inline double atan(double x) {
  const double a = std::abs(x);
  if (!(a <= 0x1p53)) return a != a ? x + x : std::copysign(detail::half_pi_high, x);
  // Above 1: pi/2 - atan(1/a), without dividing twice.
  const double angle = a <= 1.0 ? detail::atan_of_unit_interval(a) : detail::complement(detail::atan_of_ratio(1.0, a));
  return std::copysign(angle, x);
}

inline double atan2(double y, double x) {
  if (x != x || y != y) return x + y;
  const double ay = std::abs(y);
  const double ax = std::abs(x);
  const bool x_negative = std::signbit(x);
  if (ay == 0.0) return x_negative ? std::copysign(detail::pi_high, y) : y;
  if (ax == 0.0) return std::copysign(detail::half_pi_high, y);
  if (std::isinf(ax)) {
    if (std::isinf(ay)) return std::copysign(x_negative ? 3.0 * detail::quarter_pi : detail::quarter_pi, y);
    return x_negative ? std::copysign(detail::pi_high, y) : std::copysign(0.0, y);
  }
  if (std::isinf(ay)) return std::copysign(detail::half_pi_high, y);
  // The smaller over the larger, in [0, 1], without a division of its own.
  double angle = ay <= ax ? detail::atan_of_ratio(ay, ax) : detail::complement(detail::atan_of_ratio(ax, ay));
  if (x_negative) angle = (detail::pi_high - angle) + detail::pi_low;
  return std::copysign(angle, y);
}

inline double exp(double x) {
  if (!(x <= 0x1.62e42fefa39efp+9)) return x != x ? x + x : std::numeric_limits<double>::infinity();  // ln DBL_MAX
  if (x < -745.13321910194122) return 0.0;
  // x = k ln2 + r, |r| <= ln2/2; exp x = 2^k exp r.
  const double k = detail::round_to_integer(x * detail::inverse_ln2);
  const double r = (x - k * detail::ln2_first) - k * detail::ln2_second;
  const double exp_r = 1.0 + (r + r * r * detail::polynomial(r, detail::exp_coefficients));
  const auto power = static_cast<int>(k);
  if (power >= -1021 && power <= 1023) {
    return exp_r * std::bit_cast<double>(static_cast<std::uint64_t>(power + 1023) << 52);  // 2^power
  }
  return std::ldexp(exp_r, power);
}

inline double log(double x) {
  if (!(x > 0.0)) return x == 0.0 ? -std::numeric_limits<double>::infinity() : (x - x) / (x - x);
  if (std::isinf(x)) return x;
  int exponent = 0;
  double m = std::frexp(x, &exponent);  // x = m 2^exponent, m in [1/2, 1)
  if (m < 0x1.6a09e667f3bcdp-1) {
    m *= 2.0;
    exponent -= 1;
  }
  const double f = m - 1.0;  // exact: m in [sqrt(1/2), sqrt(2))
  const double s = f / (2.0 + f);
  const double w = s * s;
  const double log_m = 2.0 * s + s * w * detail::polynomial(w, detail::log_coefficients);
  const double e = exponent;
  return e * detail::ln2_high + (log_m + e * detail::ln2_low);
}

// x^y for x > 0 (NaN otherwise), as exp(y log x).
inline double pow(double x, double y) { return x > 0.0 ? exp(y * log(x)) : std::numeric_limits<double>::quiet_NaN(); }

inline double hypot(double x, double y) {
  double a = std::abs(x);
  double b = std::abs(y);
  if (std::isinf(a) || std::isinf(b)) return std::numeric_limits<double>::infinity();
  if (a != a || b != b) return a + b;
  if (a < b) {
    const double larger = b;
    b = a;
    a = larger;
  }
  if (b == 0.0) return a;
  // Scaled by powers of two (exact) where a^2 would overflow or underflow; a b^2 that underflows
  // beside a normal a^2 is below its last bit.
  if (a > 0x1p500) {
    a *= 0x1p-600;
    b *= 0x1p-600;
    return std::sqrt(a * a + b * b) * 0x1p600;
  }
  if (a < 0x1p-500) {
    a *= 0x1p600;
    b *= 0x1p600;
    return std::sqrt(a * a + b * b) * 0x1p-600;
  }
  return std::sqrt(a * a + b * b);
}

}  // namespace hilemu::emulator::portable
