#pragma once
// Extremum points of a trajectory in time (dissertation 2.4.1): where a coordinate turns
// round.  The tracking controller aims its Ferguson curve (eq. 2.4–2.6) at the next one.
//
// Each step is also a stream (ExtremaFilter, SampledTurningPoints, the strided
// cubic_turning_points) so that build_clip finds a clip's extrema without a buffer of
// candidates: it runs on the tick path when a character bakes a transition (clip.hpp).
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

namespace kinedyn {

struct TimedValue {
  double t, v;
};

/// significant_extrema one candidate at a time: the first add() is the start point, the last
/// before finish() the end point.  Appends to `out` (what it held before stays), which allocates
/// nothing while it has room for every candidate.
class ExtremaFilter {
 public:
  ExtremaFilter(double threshold, std::vector<double>& out);
  void add(const TimedValue& q);
  /// Appends t_end (the last point's time) after dropping extrema at or past it.  Nothing when
  /// no point was added.
  void finish();

 private:
  double threshold_;
  std::vector<double>& out_;
  std::size_t begin_;  // out_'s size before this filter's first extremum
  bool started_ = false;
  int dir_ = 0;
  TimedValue hi_{}, lo_{}, ext_{}, last_{};
  double t0_ = 0.0;
};

/// From a trajectory's local extrema (candidates in time order, with the start and end
/// points first and last), the turning points whose reversal — the distance the coordinate
/// travels back before turning again — is at least `threshold`; t_end appended.
std::vector<double> significant_extrema(const std::vector<TimedValue>& points, double threshold);

/// The local extrema of a piecewise cubic (pieces on uniform knots h apart, as from
/// natural_cubic_spline), start and end points included, ready for significant_extrema.
std::vector<TimedValue> cubic_turning_points(const std::vector<std::array<double, 4>>& pieces,
                                             double h);

/// The same into `filter`, of `count` pieces whose coefficient `power` of piece i is
/// coefficients[(i * 4 + power) * stride] (a Clip's spline: stride = coordinate_count).
void cubic_turning_points(const double* coefficients, std::size_t stride, std::size_t count,
                          double h, ExtremaFilter& filter);

/// The local extrema of densely sampled values (spacing h), refined by a parabola through the
/// three samples around each, start and end included.
std::vector<TimedValue> sampled_turning_points(const std::vector<double>& v, double h);

/// sampled_turning_points one sample at a time: each candidate (start and end included) is
/// handed to `add` (a callable taking a TimedValue) as soon as it is known.
template <class Add>
class SampledTurningPoints {
 public:
  SampledTurningPoints(double h, const Add& add) : h_(h), add_(add) {}
  void add(double v) {
    if (count_ == 0) {
      add_(TimedValue{0.0, v});
    } else if (count_ >= 2) {
      // Sample k = count_ − 1 (v1_), between v0_ (k − 1) and v (k + 1).
      const std::size_t k = count_ - 1;
      const double d0 = v1_ - v0_, d1 = v - v1_;
      if ((d0 > 0 && d1 <= 0) || (d0 < 0 && d1 >= 0)) {
        // Vertex of the parabola through the three samples.
        const double curv = v - 2.0 * v1_ + v0_;
        double off = 0.0, val = v1_;
        if (std::abs(curv) > 0) {
          off = 0.5 * (v0_ - v) / curv;
          if (off < -0.5) off = -0.5;
          if (off > 0.5) off = 0.5;
          val = v1_ + 0.25 * (v - v0_) * off;
        }
        add_(TimedValue{(k + off) * h_, val});
      }
    }
    v0_ = v1_;
    v1_ = v;
    ++count_;
  }
  /// The last sample as the end point.
  void finish() {
    if (count_ > 0) add_(TimedValue{(count_ - 1) * h_, v1_});
  }

 private:
  double h_;
  const Add& add_;
  std::size_t count_ = 0;
  double v0_ = 0.0, v1_ = 0.0;  // the two samples before the newest
};

}  // namespace kinedyn
