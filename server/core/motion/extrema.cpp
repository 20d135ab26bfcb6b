// Extremum points (extrema.hpp).
#include "core/motion/extrema.hpp"

#include <cmath>

namespace kinedyn {

ExtremaFilter::ExtremaFilter(double threshold, std::vector<double>& out)
    : threshold_(threshold), out_(out), begin_(out.size()) {}

void ExtremaFilter::add(const TimedValue& q) {
  last_ = q;
  if (!started_) {
    started_ = true;
    hi_ = lo_ = ext_ = q;
    t0_ = q.t;
    return;
  }
  // A zigzag filter: until the first move of `threshold` the direction is open; then follow
  // the running extreme and emit it when the coordinate has come back by `threshold`.
  if (dir_ == 0) {
    if (q.v > hi_.v) hi_ = q;
    if (q.v < lo_.v) lo_ = q;
    if (hi_.v - lo_.v >= threshold_) {
      if (hi_.t > lo_.t) {  // rose from lo
        if (lo_.t > t0_) out_.push_back(lo_.t);
        dir_ = 1, ext_ = hi_;
      } else {
        if (hi_.t > t0_) out_.push_back(hi_.t);
        dir_ = -1, ext_ = lo_;
      }
    }
  } else if (dir_ > 0) {
    if (q.v >= ext_.v)
      ext_ = q;
    else if (ext_.v - q.v >= threshold_)
      out_.push_back(ext_.t), dir_ = -1, ext_ = q;
  } else {
    if (q.v <= ext_.v)
      ext_ = q;
    else if (q.v - ext_.v >= threshold_)
      out_.push_back(ext_.t), dir_ = 1, ext_ = q;
  }
}

void ExtremaFilter::finish() {
  if (!started_) return;
  const double t_end = last_.t;
  while (out_.size() > begin_ && out_.back() >= t_end) out_.pop_back();
  out_.push_back(t_end);
}

std::vector<double> significant_extrema(const std::vector<TimedValue>& p, double threshold) {
  std::vector<double> out;
  ExtremaFilter f(threshold, out);
  for (const TimedValue& q : p) f.add(q);
  f.finish();
  return out;
}

namespace {

/// The candidates of a piecewise cubic, each handed to `add`: `coef(i, power)` is the
/// coefficient of s^power of piece i.
template <class Coef, class Add>
void scan_cubic(const Coef& coef, std::size_t count, double h, const Add& add) {
  auto value = [&](std::size_t i, double s) {
    return coef(i, 0) + s * (coef(i, 1) + s * (coef(i, 2) + s * coef(i, 3)));
  };
  add(TimedValue{0.0, coef(0, 0)});
  for (std::size_t i = 0; i < count; ++i) {
    // Roots of the derivative c1 + 2 c2 s + 3 c3 s² in (0, h] where it changes sign.
    const double a = 3.0 * coef(i, 3), b = 2.0 * coef(i, 2), cc = coef(i, 1);
    double roots[2];
    int n = 0;
    const double scale = std::abs(a) * h * h + std::abs(b) * h + std::abs(cc);
    if (std::abs(a) * h * h <= 1e-14 * scale) {
      if (std::abs(b) > 0) roots[n++] = -cc / b;
    } else {
      const double disc = b * b - 4.0 * a * cc;
      if (disc > 0) {
        const double sq = std::sqrt(disc);
        // Numerically stable pair.
        const double qq = -0.5 * (b + (b >= 0 ? sq : -sq));
        roots[n++] = qq / a;
        if (qq != 0) roots[n++] = cc / qq;
        if (n == 2 && roots[0] > roots[1]) std::swap(roots[0], roots[1]);
      }
    }
    for (int r = 0; r < n; ++r) {
      const double s = roots[r];
      if (!(s > 0.0 && s <= h)) continue;
      add(TimedValue{i * h + s, value(i, s)});
    }
  }
  add(TimedValue{count * h, value(count - 1, h)});
}

}  // namespace

void cubic_turning_points(const double* coefficients, std::size_t stride, std::size_t count,
                          double h, ExtremaFilter& filter) {
  scan_cubic([&](std::size_t i, int power) { return coefficients[(i * 4 + power) * stride]; },
             count, h, [&](const TimedValue& q) { filter.add(q); });
}

std::vector<TimedValue> cubic_turning_points(const std::vector<std::array<double, 4>>& pieces,
                                             double h) {
  std::vector<TimedValue> out;
  scan_cubic([&](std::size_t i, int power) { return pieces[i][power]; }, pieces.size(), h,
             [&](const TimedValue& q) { out.push_back(q); });
  return out;
}

std::vector<TimedValue> sampled_turning_points(const std::vector<double>& v, double h) {
  std::vector<TimedValue> out;
  auto add = [&](const TimedValue& q) { out.push_back(q); };
  SampledTurningPoints<decltype(add)> scan(h, add);
  for (double x : v) scan.add(x);
  scan.finish();
  return out;
}

}  // namespace kinedyn
