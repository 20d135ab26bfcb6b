#include "core/math/bspline.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/common/error.hpp"

namespace kinedyn {

CubicBSpline CubicBSpline::interpolate(const std::vector<double>& times,
                                       const std::vector<double>& values, double v0, double v1) {
  const int n = static_cast<int>(times.size());
  if (n < 2 || values.size() != times.size())
    throw Error("B-spline needs at least 2 keys with one value each (got " + std::to_string(n) +
                ")");
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(times[i]) || !std::isfinite(values[i]))
      throw Error("B-spline key " + std::to_string(i) + " is not finite");
    if (i > 0 && !(times[i] > times[i - 1]))
      throw Error("B-spline key times must increase (key " + std::to_string(i) + ")");
  }
  if (!std::isfinite(v0) || !std::isfinite(v1)) throw Error("B-spline end velocity is not finite");
  // Knots: the first and last times four-fold, the inner key times once; n + 2 control points
  // fixed by n values and 2 end velocities.
  std::vector<double> knots(4, times.front());
  for (int i = 1; i + 1 < n; ++i) knots.push_back(times[i]);
  for (int i = 0; i < 4; ++i) knots.push_back(times.back());
  const int m = n + 2;
  // Columns of the collocation matrix: the spline of a unit control vector, at the keys.
  Eigen::MatrixXd A(m, m);
  Eigen::VectorXd b(m);
  std::vector<double> unit(m, 0.0);
  for (int j = 0; j < m; ++j) {
    unit.assign(m, 0.0);
    unit[j] = 1.0;
    const CubicBSpline basis(knots, unit);
    for (int i = 0; i < n; ++i) {
      double v, d, a;
      basis.evaluate(times[i], v, d, a);
      A(i, j) = v;
      if (i == 0) A(n, j) = d;
      if (i == n - 1) A(n + 1, j) = d;
    }
  }
  for (int i = 0; i < n; ++i) b[i] = values[i];
  b[n] = v0;
  b[n + 1] = v1;
  const Eigen::VectorXd c = A.fullPivLu().solve(b);
  return CubicBSpline(std::move(knots), std::vector<double>(c.data(), c.data() + m));
}

void CubicBSpline::evaluate(double t, double& value, double& velocity, double& acceleration) const {
  value = velocity = acceleration = 0.0;
  if (control_.empty()) return;
  const int p = degree_;
  const int n = static_cast<int>(control_.size());
  t = std::clamp(t, knots_.front(), knots_.back());
  // Knot span k with knots[k] <= t < knots[k+1], k in [p, n-1].
  int k = static_cast<int>(std::upper_bound(knots_.begin() + p, knots_.begin() + n, t) -
                           knots_.begin()) -
          1;
  k = std::clamp(k, p, n - 1);
  // de Boor on the p+1 active control points, keeping the derivative control points too.
  double d[4], d1[3], d2[2];
  for (int j = 0; j <= p; ++j) d[j] = control_[k - p + j];
  // Derivative control points (for the velocity and acceleration of the same span).
  for (int j = 0; j < p; ++j) {
    const int i = k - p + j + 1;
    const double den = knots_[i + p] - knots_[i];
    d1[j] = den > 0 ? p * (d[j + 1] - d[j]) / den : 0.0;
  }
  for (int j = 0; j + 1 < p; ++j) {
    const int i = k - p + j + 2;
    const double den = knots_[i + p - 1] - knots_[i];
    d2[j] = den > 0 ? (p - 1) * (d1[j + 1] - d1[j]) / den : 0.0;
  }
  // de Boor for the degree-q spline with active control points c (in place).  The derivative
  // splines live on the same knots with the ends trimmed, so the indices line up unshifted.
  auto de_boor = [&](double* c, int q) {
    for (int r = 1; r <= q; ++r)
      for (int j = q; j >= r; --j) {
        const int i = k - q + j;
        const double den = knots_[i + q - r + 1] - knots_[i];
        const double alpha = den > 0 ? (t - knots_[i]) / den : 0.0;
        c[j] = (1.0 - alpha) * c[j - 1] + alpha * c[j];
      }
    return c[q];
  };
  value = de_boor(d, p);
  if (p >= 1) velocity = de_boor(d1, p - 1);
  if (p >= 2) acceleration = de_boor(d2, p - 2);
}

}  // namespace kinedyn
