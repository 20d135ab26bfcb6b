// The vectorised sines and cosines of joint angles (core/math/sin_cos.hpp) against libm: within
// 2 ulp over the joint range and far beyond it, libm's own values past the reduced range and for
// NaN / Inf, and the same bits whether an angle is computed alone or in an array.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "core/math/sin_cos.hpp"

using namespace kinedyn;

namespace {

// The distance between two doubles in units in the last place of the reference.
double ulps(double value, double reference) {
  const double ulp = std::nextafter(std::abs(reference), std::numeric_limits<double>::infinity()) -
                     std::abs(reference);
  return std::abs(value - reference) / std::max(ulp, std::numeric_limits<double>::denorm_min());
}

void expect_close_to_libm(const std::vector<double>& x, double max_ulps = 2.0) {
  std::vector<double> s(x.size()), c(x.size());
  sin_cos_all(x.data(), static_cast<int>(x.size()), s.data(), c.data());
  double worst_sin = 0.0, worst_cos = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    worst_sin = std::max(worst_sin, ulps(s[i], std::sin(x[i])));
    worst_cos = std::max(worst_cos, ulps(c[i], std::cos(x[i])));
  }
  EXPECT_LE(worst_sin, max_ulps);
  EXPECT_LE(worst_cos, max_ulps);
}

}  // namespace

TEST(SinCos, WithinTwoUlpOfLibmOverTheJointRange) {
  std::vector<double> x;
  for (int i = -200000; i <= 200000; ++i) x.push_back(i * (2.0 * M_PI / 200000.0));
  expect_close_to_libm(x);
}

TEST(SinCos, WithinTwoUlpOfLibmUpToTheReducedRange) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-kSinCosReducedRange, kSinCosReducedRange);
  std::vector<double> x(200000);
  for (double& v : x) v = u(rng);
  expect_close_to_libm(x);
}

TEST(SinCos, NearMultiplesOfHalfPiTheSmallValueKeepsItsPrecision) {
  // sin(π) and cos(π/2) are ~1e-16: an absolute error of one ulp of 1 would be 100 % there.
  // Where x lies within ~1e-17 of a multiple of π/2 (x = 29 · π/2 rounded: the value is 6e-19)
  // the third part of π/2 limits the reduction to ~1e-33 absolute, a few ulp of such a value.
  std::vector<double> x;
  for (int k = -64; k <= 64; ++k) {
    const double a = k * M_PI_2;
    x.push_back(a);
    x.push_back(std::nextafter(a, 1e9));
    x.push_back(std::nextafter(a, -1e9));
  }
  expect_close_to_libm(x, 4.0);
}

TEST(SinCos, SignedZeroAndTinyAngles) {
  const std::vector<double> x = {0.0, -0.0, 1e-300, -1e-300, 1e-8, -1e-8};
  std::vector<double> s(x.size()), c(x.size());
  sin_cos_all(x.data(), static_cast<int>(x.size()), s.data(), c.data());
  EXPECT_TRUE(std::signbit(s[1]));
  EXPECT_FALSE(std::signbit(s[0]));
  for (size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(s[i], std::sin(x[i])) << x[i];
    EXPECT_EQ(c[i], std::cos(x[i])) << x[i];
  }
}

TEST(SinCos, BeyondTheReducedRangeAndNonFiniteAnglesGiveLibmsValues) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> x = {2e5, -3.7e7, 1e300,
                                 inf, -inf,   std::numeric_limits<double>::quiet_NaN()};
  std::vector<double> s(x.size()), c(x.size());
  sin_cos_all(x.data(), static_cast<int>(x.size()), s.data(), c.data());
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(s[i], std::sin(x[i])) << x[i];
    EXPECT_EQ(c[i], std::cos(x[i])) << x[i];
  }
  for (size_t i = 3; i < x.size(); ++i) {
    EXPECT_TRUE(std::isnan(s[i])) << x[i];
    EXPECT_TRUE(std::isnan(c[i])) << x[i];
  }
}

TEST(SinCos, AnArrayGivesTheBitsOfItsAnglesOneByOne) {
  // Forward kinematics computes all angles at once and the partial pass one segment at a time;
  // the two must agree bit for bit (test_kinematics_cache.cpp relies on it).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  std::vector<double> x(37), s(37), c(37);
  for (double& v : x) v = u(rng);
  sin_cos_all(x.data(), 37, s.data(), c.data());
  for (int i = 0; i < 37; ++i) {
    double si, ci;
    sin_cos_all(&x[i], 1, &si, &ci);
    EXPECT_EQ(std::memcmp(&si, &s[i], sizeof si), 0) << i;
    EXPECT_EQ(std::memcmp(&ci, &c[i], sizeof ci), 0) << i;
  }
}
