// Ferguson-curve tracking (eqs. 2.4–2.6) and the PD baseline (eq. 2.3).
#include <gtest/gtest.h>

#include <cmath>

#include "core/control/ferguson.hpp"

using namespace kinedyn;

namespace {
// The Hermite curve of eq. 2.4 in time, for checking its second derivative.
double hermite(double th, double thd, double tt, double ttd, double T, double t) {
  const double s = t / T;
  return (2 * s * s * s - 3 * s * s + 1) * th + (-2 * s * s * s + 3 * s * s) * tt +
         (s * s * s - 2 * s * s + s) * T * thd + (s * s * s - s * s) * T * ttd;
}
}  // namespace

TEST(Ferguson, AccelerationIsTheCurvesSecondDerivativeAtNow) {
  const double th = 0.3, thd = -1.2, tt = 1.1, ttd = 0.4, T = 0.7, h = 1e-4;
  const double fd = (hermite(th, thd, tt, ttd, T, h) - 2 * hermite(th, thd, tt, ttd, T, 0) +
                     hermite(th, thd, tt, ttd, T, -h)) /
                    (h * h);
  EXPECT_NEAR(ferguson_acceleration(th, thd, tt, ttd, T), fd, 1e-5);
  // The curve starts at the state and ends at the target, with the right slopes.
  EXPECT_NEAR(hermite(th, thd, tt, ttd, T, 0), th, 1e-15);
  EXPECT_NEAR(hermite(th, thd, tt, ttd, T, T), tt, 1e-12);
  EXPECT_NEAR((hermite(th, thd, tt, ttd, T, h) - hermite(th, thd, tt, ttd, T, -h)) / (2 * h), thd,
              1e-6);
}

TEST(Ferguson, ReachesTheTargetWhenReappliedEveryStep) {
  // Re-planning each 1/30 s step towards a fixed target point (the controller's use): with
  // exact integration of the constant step acceleration the state lands on the target.
  const double dt = 1.0 / 30.0, target = 0.8, target_rate = 0.0, t_target = 1.0;
  double th = 0.0, thd = 0.5;
  for (double t = 0.0; t < t_target - 1e-9; t += dt) {
    const double T = std::max(t_target - t, dt);
    const double acc = ferguson_acceleration(th, thd, target, target_rate, T);
    th += thd * dt + 0.5 * acc * dt * dt;
    thd += acc * dt;
  }
  EXPECT_NEAR(th, target, 1e-9);
  EXPECT_NEAR(thd, target_rate, 1e-9);
}

TEST(Ferguson, TracksASinusoidThroughItsExtrema) {
  // Desired θd(t) = sin(2πt): extrema every 0.25 s.  Start off the trajectory and track the
  // next extremum each step; after one period the error is small.
  const double dt = 1.0 / 30.0, w = 2 * M_PI;
  double th = 0.3, thd = 0.0, max_late_error = 0.0;
  for (int i = 0; i < 90; ++i) {
    const double t = i * dt;
    const double next = (std::floor((t - 0.25) / 0.5 + 1e-9) + 1) * 0.5 + 0.25;  // next extremum
    const double T = std::max(next - t, dt);
    const double acc =
        ferguson_acceleration(th, thd, std::sin(w * next), w * std::cos(w * next), T);
    th += thd * dt + 0.5 * acc * dt * dt;
    thd += acc * dt;
    if (t > 1.0) max_late_error = std::max(max_late_error, std::abs(th - std::sin(w * (t + dt))));
  }
  EXPECT_LT(max_late_error, 0.06);  // 0.049 with this step
}

TEST(Pd, IsProportionalAndDerivative) {
  EXPECT_DOUBLE_EQ(pd_acceleration(0.1, 0.2, 0.5, -0.3, 100.0, 20.0), 100.0 * 0.4 + 20.0 * -0.5);
}
