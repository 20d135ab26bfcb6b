// Natural cubic spline coefficients (cubic_spline.hpp): the tridiagonal system for the knot
// second derivatives M_i, M_{i-1} + 4 M_i + M_{i+1} = 6 (y_{i+1} − 2 y_i + y_{i−1}) / h²
// with M_0 = M_{n−1} = 0, solved by the Thomas algorithm.
#include "core/motion/cubic_spline.hpp"

namespace kinedyn {

void natural_cubic_spline_moments(const double* y, std::size_t n, double h, double* m, double* c,
                                  double* d) {
  for (std::size_t i = 0; i < n; ++i) m[i] = 0.0;
  if (n > 2) {
    const std::size_t k = n - 2;  // unknowns M_1 .. M_{n−2}
    for (std::size_t i = 0; i < k; ++i) {
      const double rhs = 6.0 * (y[i + 2] - 2.0 * y[i + 1] + y[i]) / (h * h);
      const double denom = 4.0 - (i > 0 ? c[i - 1] : 0.0);
      c[i] = 1.0 / denom;
      d[i] = (rhs - (i > 0 ? d[i - 1] : 0.0)) / denom;
    }
    m[k] = d[k - 1];
    for (std::size_t i = k - 1; i-- > 0;) m[i + 1] = d[i] - c[i] * m[i + 2];
  }
}

std::vector<std::array<double, 4>> natural_cubic_spline(const std::vector<double>& y, double h) {
  const std::size_t n = y.size();
  std::vector<double> m(n), c(n), d(n);
  natural_cubic_spline_moments(y.data(), n, h, m.data(), c.data(), d.data());
  std::vector<std::array<double, 4>> pieces(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) pieces[i] = natural_cubic_piece(y.data(), m.data(), i, h);
  return pieces;
}

}  // namespace kinedyn
