// Sampling a built clip (clip.hpp): the per-tick path, so nothing here allocates.
#include <algorithm>
#include <cmath>

#include "core/common/error.hpp"
#include "core/motion/clip.hpp"
#include "core/motion/quat_bspline.hpp"

namespace kinedyn {

namespace {

double checked_time(const Clip& clip, double t, const char* who) {
  if (!is_finite(t)) throw Error(std::string(who) + ": time is NaN or Inf");
  return std::clamp(t, 0.0, clip.t_total);
}

}  // namespace

ClipSample ClipSample::for_clip(const Clip& clip) {
  ClipSample s;
  s.q = Eigen::VectorXd::Zero(clip.dof_count());
  s.qd = Eigen::VectorXd::Zero(clip.dof_count());
  s.qdd = Eigen::VectorXd::Zero(clip.dof_count());
  return s;
}

void sample_clip(const Clip& clip, double t, ClipSample& out) {
  t = checked_time(clip, t, "sample_clip");
  const int n = clip.frame_count;
  const int nd = clip.dof_count();
  if (out.q.size() != nd) out = ClipSample::for_clip(clip);  // only when not sized for the clip
  const int i = std::min(static_cast<int>(t / clip.frame_time), n - 2);
  const double s = t - i * clip.frame_time;
  const int nc = clip.coordinate_count;
  const double* c0 = clip.spline.data() + static_cast<size_t>(i) * 4 * nc;
  const double* c1 = c0 + nc;
  const double* c2 = c1 + nc;
  const double* c3 = c2 + nc;
  for (int k = 0; k < 3; ++k) {
    out.root_position[k] = c0[k] + s * (c1[k] + s * (c2[k] + s * c3[k]));
    out.root_linear_velocity[k] = c1[k] + s * (2.0 * c2[k] + 3.0 * s * c3[k]);
    out.root_linear_acceleration[k] = 2.0 * c2[k] + 6.0 * s * c3[k];
  }
  double* q = out.q.data();
  double* qd = out.qd.data();
  double* qdd = out.qdd.data();
  for (int j = 0; j < nd; ++j) {
    const int k = 3 + j;
    q[j] = c0[k] + s * (c1[k] + s * (c2[k] + s * c3[k]));
    qd[j] = c1[k] + s * (2.0 * c2[k] + 3.0 * s * c3[k]);
    qdd[j] = 2.0 * c2[k] + 6.0 * s * c3[k];
  }
  quat_bspline_evaluate(clip.orientation_control.data(), clip.orientation_increment.data(), i,
                        s / clip.frame_time, clip.frame_time, out.root_orientation,
                        out.root_angular_velocity, out.root_angular_acceleration);
}

Constraint constraint_at(const Clip& clip, ClipPart part, double t) {
  t = checked_time(clip, t, "constraint_at");
  const auto& tl = clip.constraints[static_cast<int>(part)];
  // The last interval that begins at or before t.
  auto it = std::upper_bound(tl.begin(), tl.end(), t,
                             [](double x, const ConstraintInterval& c) { return x < c.begin; });
  if (it != tl.begin()) --it;
  return it->kind;
}

double next_extremum(const Clip& clip, int coordinate, double t) {
  if (coordinate < 0 || coordinate >= static_cast<int>(clip.extremum_ranges.size()))
    throw Error("next_extremum: coordinate " + std::to_string(coordinate) + " out of range [0, " +
                std::to_string(clip.extremum_ranges.size()) + ")");
  t = checked_time(clip, t, "next_extremum");
  const std::span<const double> e = clip.extrema(coordinate);
  const auto it = std::upper_bound(e.begin(), e.end(), t);
  return it == e.end() ? clip.t_total : *it;
}

}  // namespace kinedyn
