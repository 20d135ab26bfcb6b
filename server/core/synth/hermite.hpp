#pragma once
// Cubic Hermite interpolation on [0, T] and the duration bound of eq. 3.5 (3.4.3): the
// connective action's trajectories are "interpolation functions" of its keyframes, and their
// velocities come from the derivatives.
//   x(t) = h00(s) x0 + h10(s) T v0 + h01(s) x1 + h11(s) T v1,   s = t / T
//   x'(t) = Δ·6s(1−s)/T + v0 (3s² − 4s + 1) + v1 (3s² − 2s),    Δ = x1 − x0
#include <algorithm>
#include <cmath>

#include "core/math/types.hpp"

namespace kinedyn::synth {

inline double hermite(double x0, double x1, double v0, double v1, double T, double t) {
  if (!(T > 0)) return x1;
  const double s = std::clamp(t / T, 0.0, 1.0), s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * x0 + (s3 - 2 * s2 + s) * T * v0 + (-2 * s3 + 3 * s2) * x1 +
         (s3 - s2) * T * v1;
}

inline Vec3 hermite(const Vec3& x0, const Vec3& x1, const Vec3& v0, const Vec3& v1, double T,
                    double t) {
  return Vec3(hermite(x0.x, x1.x, v0.x, v1.x, T, t), hermite(x0.y, x1.y, v0.y, v1.y, T, t),
              hermite(x0.z, x1.z, v0.z, v1.z, T, t));
}

/// 3s² − 2s³ of s = t/T clamped: the Hermite blend weight with zero end velocities.
inline double smoothstep(double t, double T) {
  if (!(T > 0)) return 1.0;
  const double s = std::clamp(t / T, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

/// The largest |x'(t)| over [0, T] (x' is quadratic in s: its ends and its vertex).
inline double hermite_peak_speed(double delta, double v0, double v1, double T) {
  // x'(s) = a s² + b s + c
  const double k = delta / T;
  const double a = -6 * k + 3 * v0 + 3 * v1, b = 6 * k - 4 * v0 - 2 * v1, c = v0;
  double peak = std::max(std::abs(c), std::abs(a + b + c));
  if (std::abs(a) > 1e-15) {
    const double s = -b / (2 * a);
    if (s > 0 && s < 1) peak = std::max(peak, std::abs((a * s + b) * s + c));
  }
  return peak;
}

/// The shortest T with max |x'| ≤ vmax (eq. 3.5).  With v0 = v1 = 0 it is 1.5 |Δ| / vmax;
/// otherwise it is found by bisection (|v0|, |v1| ≤ vmax make it exist).
inline double hermite_duration(double delta, double v0, double v1, double vmax) {
  if (!(vmax > 0) || delta == 0.0) return 0.0;
  if (v0 == 0.0 && v1 == 0.0) return 1.5 * std::abs(delta) / vmax;
  double lo = 0.0, hi = std::max(1e-3, 1.5 * std::abs(delta) / vmax);
  for (int i = 0; i < 60 && hermite_peak_speed(delta, v0, v1, hi) > vmax; ++i) hi *= 2;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (hermite_peak_speed(delta, v0, v1, mid) > vmax ? lo : hi) = mid;
  }
  return hi;
}

/// The same for a 3D trajectory and a bound on its speed |x'| (sampled in s: x' is a vector
/// quadratic, so 33 samples bound its peak closely).
inline double hermite_peak_speed(const Vec3& delta, const Vec3& v0, const Vec3& v1, double T) {
  double peak = 0.0;
  for (int i = 0; i <= 32; ++i) {
    const double s = i / 32.0;
    const Vec3 d =
        delta * (6 * s * (1 - s) / T) + v0 * (3 * s * s - 4 * s + 1) + v1 * (3 * s * s - 2 * s);
    peak = std::max(peak, glm::length(d));
  }
  return peak;
}

inline double hermite_duration(const Vec3& delta, const Vec3& v0, const Vec3& v1, double vmax) {
  const double dist = glm::length(delta);
  if (!(vmax > 0) || dist == 0.0) return 0.0;
  if (glm::length(v0) == 0.0 && glm::length(v1) == 0.0) return 1.5 * dist / vmax;
  double lo = 0.0, hi = std::max(1e-3, 1.5 * dist / vmax);
  for (int i = 0; i < 60 && hermite_peak_speed(delta, v0, v1, hi) > vmax; ++i) hi *= 2;
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    (hermite_peak_speed(delta, v0, v1, mid) > vmax ? lo : hi) = mid;
  }
  return hi;
}

/// The largest horizontal (x, z) acceleration |x''(t)| of a 3D Hermite over [0, T]:
/// x'' = Δ(6 − 12s)/T² + v0(6s − 4)/T + v1(6s − 2)/T is linear in s, so its norm peaks at an end.
inline double hermite_peak_horizontal_acceleration(const Vec3& delta, const Vec3& v0,
                                                   const Vec3& v1, double T) {
  if (!(T > 0)) return 0.0;
  const Vec3 a0 = delta * (6.0 / (T * T)) - v0 * (4.0 / T) - v1 * (2.0 / T);
  const Vec3 a1 = -delta * (6.0 / (T * T)) + v0 * (2.0 / T) + v1 * (4.0 / T);
  return std::max(std::hypot(a0.x, a0.z), std::hypot(a1.x, a1.z));
}

/// The shortest T whose horizontal acceleration peak is at most amax (the peak falls with T:
/// doubling, then bisection).  0 when nothing moves or amax is not > 0 (no bound).
inline double hermite_duration_for_acceleration(const Vec3& delta, const Vec3& v0, const Vec3& v1,
                                                double amax) {
  if (!(amax > 0) ||
      (glm::length(delta) == 0.0 && glm::length(v0) == 0.0 && glm::length(v1) == 0.0))
    return 0.0;
  double lo = 0.0, hi = 0.05;
  for (int i = 0; i < 60 && hermite_peak_horizontal_acceleration(delta, v0, v1, hi) > amax; ++i)
    hi *= 2;
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    (hermite_peak_horizontal_acceleration(delta, v0, v1, mid) > amax ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace kinedyn::synth
