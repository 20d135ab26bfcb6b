#pragma once
// Natural cubic interpolating splines on uniform knots: C2, through every frame value, zero
// second derivative at both ends.  The per-coordinate trajectories of a clip (clip.hpp).
#include <array>
#include <cstddef>
#include <vector>

namespace kinedyn {

/// Pieces of the natural cubic spline through y[0..n) at knots spaced h apart (n >= 2):
/// piece i, on [t_i, t_i+1], is c[0] + c[1] s + c[2] s² + c[3] s³ with s = t − t_i.
std::vector<std::array<double, 4>> natural_cubic_spline(const std::vector<double>& y, double h);

/// The same without allocating: the knot second derivatives into m[0..n), with c, d scratch of
/// n − 2 each (build_clip's per-coordinate loop, clip.hpp ClipBuildScratch).
void natural_cubic_spline_moments(const double* y, std::size_t n, double h, double* m, double* c,
                                  double* d);

/// Piece i of the spline from its values and moments: c[0] + c[1] s + c[2] s² + c[3] s³.
inline std::array<double, 4> natural_cubic_piece(const double* y, const double* m, std::size_t i,
                                                 double h) {
  return {y[i], (y[i + 1] - y[i]) / h - h * (2.0 * m[i] + m[i + 1]) / 6.0, 0.5 * m[i],
          (m[i + 1] - m[i]) / (6.0 * h)};
}

}  // namespace kinedyn
