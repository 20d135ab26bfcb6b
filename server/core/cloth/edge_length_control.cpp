#include "core/cloth/edge_length_control.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/common/cpu_dispatch.hpp"

namespace kinedyn {

namespace {

/// The length of the two halves pa -> m -> pb as a function of eq. 4.5's h, m = p + h n
/// (p the curve's midpoint, n its unit normal there).  Every control point of the halves is
/// affine in m (the edge control points project along fixed corner normals), so the speed
/// c'(t) / 3 at each quadrature node (four per half) is a + h b, and its weighted norm
/// w |a + h b| = sqrt(w² (a·a + 2 h a·b + h² b·b)): built once per edge, a length costs
/// eight square roots instead of rebuilding four control points and curves.  (Where a speed
/// nearly vanishes the expanded square loses digits, but only to ~1e-8 of the speed: far
/// inside the control's 0.5 % tolerance.)
///  - a: (1-t)² d0 + 2 (1-t) t d1 + t² d2, d_i the differences of consecutive control points
///    of the half at h = 0 (as pn_bezier_length);
///  - b = da/dh: with p' = p + h n, pn_edge_control(pa, na, p') moves by g_a = (n - (n·na) na)
///    / 3 (p' projected on corner a's fixed tangent plane), pn_edge_control(p', n, pa) by
///    (2 n + (n·n) n) / 3 = n, p' itself by n, the corners not at all; so the differences of
///    the first half's control points move by (g_a, n - g_a, 0), the second half's by
///    (0, g_b - n, -g_b).
/// Everything is computed component-wise over the eight nodes (structure of arrays), so the
/// compiler evaluates four nodes per vector instruction; the arithmetic of each node, and
/// the order of the final sum, are those of the scalar code this replaces (same doubles).
class HalvesLength {
 public:
  HalvesLength(const Vec3& pa, const Vec3& na, const Vec3& pb, const Vec3& nb, const Vec3& m,
               const Vec3& n) {
    const Vec3 c[2][4] = {{pa, pn_edge_control(pa, na, m), pn_edge_control(m, n, pa), m},
                          {m, pn_edge_control(m, n, pb), pn_edge_control(pb, nb, m), pb}};
    double ax[8], ay[8], az[8], bx[8], by[8], bz[8];
    for (int half = 0; half < 2; ++half) {
      const Vec3 d0 = c[half][1] - c[half][0], d1 = c[half][2] - c[half][1],
                 d2 = c[half][3] - c[half][2];
      for (int q = 0; q < 4; ++q) {
        const double ss = kPnSpeed.ss[q], st2 = kPnSpeed.st2[q], tt = kPnSpeed.tt[q];
        ax[4 * half + q] = d0.x * ss + d1.x * st2 + d2.x * tt;
        ay[4 * half + q] = d0.y * ss + d1.y * st2 + d2.y * tt;
        az[4 * half + q] = d0.z * ss + d1.z * st2 + d2.z * tt;
      }
    }
    const Vec3 ga = (n - glm::dot(n, na) * na) * (1.0 / 3.0);
    const Vec3 gb = (n - glm::dot(n, nb) * nb) * (1.0 / 3.0);
    const Vec3 a1 = n - ga, b1 = gb - n;
    for (int q = 0; q < 4; ++q) {
      const double ss = kPnSpeed.ss[q], st2 = kPnSpeed.st2[q], tt = kPnSpeed.tt[q];
      bx[q] = ga.x * ss + a1.x * st2, by[q] = ga.y * ss + a1.y * st2,
      bz[q] = ga.z * ss + a1.z * st2;
      bx[4 + q] = b1.x * st2 - gb.x * tt, by[4 + q] = b1.y * st2 - gb.y * tt,
             bz[4 + q] = b1.z * st2 - gb.z * tt;
    }
    for (int q = 0; q < 8; ++q) {
      const double w2 = kPnLengthWeight[q & 3] * kPnLengthWeight[q & 3];
      aa_[q] = w2 * (ax[q] * ax[q] + ay[q] * ay[q] + az[q] * az[q]);
      ab_[q] = 2.0 * w2 * (ax[q] * bx[q] + ay[q] * by[q] + az[q] * bz[q]);
      bb_[q] = w2 * (bx[q] * bx[q] + by[q] * by[q] + bz[q] * bz[q]);
    }
  }

  double operator()(double h) const {
    double root[8];
    for (int q = 0; q < 8; ++q)
      root[q] = std::sqrt(std::max(0.0, aa_[q] + h * (ab_[q] + h * bb_[q])));
    double len = 0.0;
    for (int q = 0; q < 8; ++q) len += root[q];
    return 3.0 * len;
  }

 private:
  double aa_[8], ab_[8], bb_[8];
};

double polyline(const PnCurve& c, int segments) {
  double len = 0.0;
  Vec3 prev = c.c[0];
  for (int k = 1; k <= segments; ++k) {
    const Vec3 p = curve_point(c, static_cast<double>(k) / segments);
    len += glm::length(p - prev);
    prev = p;
  }
  return len;
}

}  // namespace

KINEDYN_AVX_CLONES void control_edge_length(const Vec3& pa, const Vec3& na, const Vec3& pb,
                                            const Vec3& nb, double rest,
                                            const EdgeControlSettings& st, EdgeControl& r) {
  const PnCurve curve = pn_edge_curve(pa, na, pb, nb);
  r.h = 0.0;
  r.shortened = false;
  // The curve's midpoint and its normal there (curve_point / curve_normal at t = 1/2).
  r.base = r.midpoint = (curve.c[0] + curve.c[3] + 3.0 * (curve.c[1] + curve.c[2])) * 0.125;
  const Vec3 nm = curve.na + curve.nm + curve.nb;
  const double nm_len = glm::length(nm);
  r.normal = nm_len > 0.0 ? nm * (1.0 / nm_len) : curve.na;
  r.curve_length = r.controlled_length = curve_length(curve);
  if (r.curve_length >= rest) return;
  r.shortened = true;

  const HalvesLength length_at(pa, na, pb, nb, r.base, r.normal);
  const double tol = st.tolerance * rest;
  double lo = 0.0, len_lo = length_at(0.0);
  if (len_lo >= rest - tol) {  // splitting alone already restores the length
    r.controlled_length = len_lo;
    return;
  }
  // Eq. 4.6's initial guess; doubled until it brackets the rest length (a tent of height
  // L/2 over a vanishing chord is the longest any half-curve pair needs to be).
  double hi = std::max(st.k * (rest - glm::length(pb - pa)), 1e-6 * rest);
  double len_hi = length_at(hi);
  for (int k = 0; k < 8 && len_hi < rest && hi < rest; ++k) {
    lo = hi, len_lo = len_hi;
    hi *= 2.0;
    len_hi = length_at(hi);
  }
  double h = hi, len = len_hi;
  if (len_hi > rest + tol) {
    // g(h) = length(h) - L changes sign on [lo, hi].  False position keeps the bracket like
    // bisection does; halving the stale end's g (Illinois) keeps it from converging from one
    // side only, and a step that would not shrink the bracket falls back to the midpoint.
    double g_lo = len_lo - rest, g_hi = len_hi - rest;
    int stale = 0;
    for (int it = 0; it < st.max_iterations; ++it) {
      h = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
      if (!(h > lo && h < hi)) h = 0.5 * (lo + hi);
      len = length_at(h);
      const double g = len - rest;
      if (std::abs(g) <= tol) break;
      if (g < 0.0) {
        lo = h, g_lo = g;
        if (stale == -1) g_hi *= 0.5;
        stale = -1;
      } else {
        hi = h, g_hi = g;
        if (stale == 1) g_lo *= 0.5;
        stale = 1;
      }
    }
  }
  r.h = h;
  r.midpoint = r.base + r.normal * h;
  r.controlled_length = len;
}

EdgeControl control_edge_length(const Vec3& pa, const Vec3& na, const Vec3& pb, const Vec3& nb,
                                double rest, const EdgeControlSettings& st) {
  EdgeControl r;
  control_edge_length(pa, na, pb, nb, rest, st, r);
  return r;
}

double polyline_controlled_length(const Vec3& pa, const Vec3& na, const Vec3& pb, const Vec3& nb,
                                  const EdgeControl& c, int segments) {
  return polyline(pn_edge_curve(pa, na, c.midpoint, c.normal), segments) +
         polyline(pn_edge_curve(c.midpoint, c.normal, pb, nb), segments);
}

}  // namespace kinedyn
