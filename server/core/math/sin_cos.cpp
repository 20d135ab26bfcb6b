#include "core/math/sin_cos.hpp"

#include <bit>
#include <cmath>
#include <cstdint>

#include "core/common/cpu_dispatch.hpp"

namespace kinedyn {

namespace {

// π/2 = kHalfPi1 + kHalfPi2 + kHalfPi3, the first two with 30 significant bits, so that
// n · kHalfPi1 and n · kHalfPi2 are exact for |n| < 2^23 (|x| < 1.3e7; we use 1e5).
constexpr double kHalfPi1 = 0x1.921fb54p+0;
constexpr double kHalfPi2 = 0x1.10b46118p-30;
constexpr double kHalfPi3 = 0x1.313198a2e037p-61;
constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
// Adding and subtracting 1.5 · 2^52 rounds a double of magnitude < 2^51 to the nearest
// integer (ties to even, the default rounding mode), and leaves that integer in the low bits
// of the sum's mantissa: the quadrant without a conversion instruction SSE2 cannot vectorise.
constexpr double kRoundingShift = 0x1.8p52;

// Taylor coefficients (-1)^k / (2k+1)! and (-1)^k / (2k)!.
constexpr double kS1 = -1.0 / 6.0, kS2 = 1.0 / 120.0, kS3 = -1.0 / 5040.0, kS4 = 1.0 / 362880.0,
                 kS5 = -1.0 / 39916800.0, kS6 = 1.0 / 6227020800.0, kS7 = -1.0 / 1307674368000.0,
                 kS8 = 1.0 / 355687428096000.0;
constexpr double kC1 = -1.0 / 2.0, kC2 = 1.0 / 24.0, kC3 = -1.0 / 720.0, kC4 = 1.0 / 40320.0,
                 kC5 = -1.0 / 3628800.0, kC6 = 1.0 / 479001600.0, kC7 = -1.0 / 87178291200.0,
                 kC8 = 1.0 / 20922789888000.0, kC9 = -1.0 / 6402373705728000.0;

inline double horner(double r2, const double (&k)[9], int terms) {
  double p = k[terms - 1];
  for (int t = terms - 2; t >= 0; --t) p = p * r2 + k[t];
  return p;
}

constexpr double kSinTerms[9] = {kS1, kS2, kS3, kS4, kS5, kS6, kS7, kS8, 0.0};
constexpr double kCosTerms[9] = {kC1, kC2, kC3, kC4, kC5, kC6, kC7, kC8, kC9};

inline double flip_sign_if(double v, std::uint64_t flip) {
  return std::bit_cast<double>(std::bit_cast<std::uint64_t>(v) ^ (flip << 63));
}

// Branch-free, selections by bit masks, so the loop vectorises: four angles at a time with
// AVX2 (whose 256-bit integer operations do the masks), two with SSE2 or AVX.  Not FMA, as
// everywhere (core/common/cpu_dispatch.hpp): every path gives the same bits.
KINEDYN_AVX2_CLONES void sin_cos_kernel(const double* __restrict x, int n, double* __restrict s,
                                        double* __restrict c) {
  for (int i = 0; i < n; ++i) {
    const double shifted = x[i] * kTwoOverPi + kRoundingShift;
    const double q = shifted - kRoundingShift;
    const std::uint64_t quadrant = std::bit_cast<std::uint64_t>(shifted);
    const double r = ((x[i] - q * kHalfPi1) - q * kHalfPi2) - q * kHalfPi3;
    const double r2 = r * r;
    // sin r has the sign of r on [-π/4, π/4]: copysign keeps sin(-0) = -0.
    const double sin_r = std::copysign(r + r * r2 * horner(r2, kSinTerms, 8), r);
    const double cos_r = 1.0 + r2 * horner(r2, kCosTerms, 9);
    // x = qπ/2 + r: sin x is sin r, cos r, -sin r, -cos r for q mod 4 = 0, 1, 2, 3, and
    // cos x is cos r, -sin r, -cos r, sin r.
    const std::uint64_t odd = -(quadrant & 1);  // all ones when q is odd
    const std::uint64_t sin_bits = std::bit_cast<std::uint64_t>(sin_r);
    const std::uint64_t cos_bits = std::bit_cast<std::uint64_t>(cos_r);
    const double sv = std::bit_cast<double>((cos_bits & odd) | (sin_bits & ~odd));
    const double cv = std::bit_cast<double>((sin_bits & odd) | (cos_bits & ~odd));
    s[i] = flip_sign_if(sv, (quadrant >> 1) & 1);
    c[i] = flip_sign_if(cv, ((quadrant + 1) >> 1) & 1);
  }
}

}  // namespace

void sin_cos_all(const double* x, int n, double* s, double* c) {
  sin_cos_kernel(x, n, s, c);
  // Rare: angles outside the reduced range, and NaN / Inf (the comparison is false for NaN).
  for (int i = 0; i < n; ++i)
    if (!(std::abs(x[i]) <= kSinCosReducedRange)) {
      s[i] = std::sin(x[i]);
      c[i] = std::cos(x[i]);
    }
}

}  // namespace kinedyn
