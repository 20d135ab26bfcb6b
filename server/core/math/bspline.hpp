#pragma once
// Clamped cubic B-splines over non-uniform knots (de Boor's algorithm): the curves the
// dissertation's keyframed input motions use (2.6, the squat "represented by a B-Spline").
// `interpolate` builds the C2 cubic B-spline through keyframes (key times as the interior
// knots, end velocities given — zero by default, so an action starts and ends at rest), which
// lets an author place key postures exactly.
#include <utility>
#include <vector>

namespace kinedyn {

class CubicBSpline {
 public:
  CubicBSpline() = default;
  /// The spline through (times[i], values[i]) with the given end velocities.  Times strictly
  /// increasing, >= 2 keys, all finite; throws kinedyn::Error otherwise.
  static CubicBSpline interpolate(const std::vector<double>& times,
                                  const std::vector<double>& values, double start_velocity = 0.0,
                                  double end_velocity = 0.0);

  double start() const { return knots_.empty() ? 0.0 : knots_.front(); }
  double end() const { return knots_.empty() ? 0.0 : knots_.back(); }

  /// Value and first two time derivatives at t (clamped to [start, end]).  No allocation.
  void evaluate(double t, double& value, double& velocity, double& acceleration) const;
  double value(double t) const {
    double v, d, a;
    evaluate(t, v, d, a);
    return v;
  }

 private:
  CubicBSpline(std::vector<double> knots, std::vector<double> control)
      : knots_(std::move(knots)), control_(std::move(control)) {}
  int degree_ = 3;
  std::vector<double> knots_;
  std::vector<double> control_;
};

}  // namespace kinedyn
