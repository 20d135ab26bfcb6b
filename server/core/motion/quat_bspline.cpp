// Interpolating cumulative cubic B-spline on unit quaternions (quat_bspline.hpp).
#include "core/motion/quat_bspline.hpp"

#include <algorithm>
#include <cmath>

#include "core/math/rotation.hpp"

namespace kinedyn {

namespace {

Vec3 log_relative(const Quat& a, const Quat& b) { return rotation_vector(glm::conjugate(a) * b); }

/// The curve's value at knot k: c_{k−1} exp(5/6 ω_k) exp(1/6 ω_{k+1}) (B̃ at u = 0).
Quat knot_value(const std::vector<Quat>& c, const std::vector<Vec3>& d, size_t k) {
  return c[k] * quat_from_rotation_vector(d[k + 1] * (5.0 / 6.0)) *
         quat_from_rotation_vector(d[k + 2] * (1.0 / 6.0));
}

void mirror_ends(std::vector<Quat>& c) {
  const size_t n = c.size();
  // c_{−1} = c_0 exp(−log(c_0⁻¹ c_1)), c_n = c_{n−1} exp(log(c_{n−2}⁻¹ c_{n−1})).
  c[0] = glm::normalize(c[1] * quat_from_rotation_vector(-log_relative(c[1], c[2])));
  c[n - 1] = glm::normalize(c[n - 2] * quat_from_rotation_vector(log_relative(c[n - 3], c[n - 2])));
}

void increments(const std::vector<Quat>& c, std::vector<Vec3>& d) {
  d.assign(c.size(), Vec3(0.0));
  for (size_t k = 1; k < c.size(); ++k) d[k] = log_relative(c[k - 1], c[k]);
}

}  // namespace

void quat_bspline_controls(const std::vector<Quat>& frames, std::vector<Quat>& control,
                           std::vector<Vec3>& increment) {
  std::vector<Vec3> error;
  quat_bspline_controls(frames, control, increment, error);
}

void quat_bspline_controls(const std::vector<Quat>& frames, std::vector<Quat>& control,
                           std::vector<Vec3>& increment, std::vector<Vec3>& err) {
  const size_t n = frames.size();
  err.resize(n);
  control.assign(n + 2, Quat(1.0, 0.0, 0.0, 0.0));
  for (size_t k = 0; k < n; ++k) control[k + 1] = frames[k];
  mirror_ends(control);
  increments(control, increment);
  // Fixed-point iteration, the rotational form of Jacobi's for (c_{k−1} + 4 c_k + c_{k+1})/6 =
  // q_k: each control point moves by 3/2 of its knot's error (contraction factor 1/2 in the
  // linear case).
  for (int iter = 0; iter < 200; ++iter) {
    double worst = 0.0;
    for (size_t k = 0; k < n; ++k) {
      err[k] = log_relative(knot_value(control, increment, k), frames[k]);
      worst = std::max(worst, glm::length(err[k]));
    }
    if (worst < 1e-12) break;
    for (size_t k = 0; k < n; ++k)
      control[k + 1] = glm::normalize(control[k + 1] * quat_from_rotation_vector(err[k] * 1.5));
    mirror_ends(control);
    increments(control, increment);
  }
}

void quat_bspline_evaluate(const Quat* control, const Vec3* increment, int i, double u, double dt,
                           Quat& q, Vec3& angular_velocity, Vec3& angular_acceleration) {
  const double u2 = u * u, u3 = u2 * u;
  const double lambda[3] = {(5.0 + 3.0 * u - 3.0 * u2 + u3) / 6.0,
                            (1.0 + 3.0 * u + 3.0 * u2 - 2.0 * u3) / 6.0, u3 / 6.0};
  const double dlambda[3] = {0.5 * (1.0 - u) * (1.0 - u), 0.5 + u - u2, 0.5 * u2};
  const double ddlambda[3] = {u - 1.0, 1.0 - 2.0 * u, u};
  Quat r = control[i];
  Vec3 w(0.0), a(0.0);  // body frame, per unit u
  for (int j = 0; j < 3; ++j) {
    const Vec3& d = increment[i + 1 + j];
    const Quat step = quat_from_rotation_vector(d * lambda[j]);
    r = r * step;
    const Quat back = glm::conjugate(step);
    w = back * w + d * dlambda[j];
    a = back * a + d * ddlambda[j] + glm::cross(w, d) * dlambda[j];
  }
  q = glm::normalize(r);
  const double inv = 1.0 / dt;
  angular_velocity = (q * w) * inv;
  angular_acceleration = (q * a) * (inv * inv);
}

}  // namespace kinedyn
