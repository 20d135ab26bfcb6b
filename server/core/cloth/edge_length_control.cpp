#include "core/cloth/edge_length_control.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/common/cpu_dispatch.hpp"

namespace kinedyn {

namespace {

/// The length of the two halves pa -> m -> pb as a function of eq. 4.5's h, m = p + h n
/// (p the curve's midpoint, n its unit normal there).  Every control point of the halves is
/// affine in m (the edge control points project along fixed corner normals), so the speed
/// c'(t) / 3 at each quadrature node (four per half) is a + h b, and its weighted norm
/// w |a + h b| = sqrt(w² (a·a + 2 h a·b + h² b·b)): built once per edge, a length costs
/// eight square roots (and, for Newton's slope, eight divisions) instead of rebuilding four
/// control points and curves.  (Where a speed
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

  /// The length at h and its derivative d length / dh: each node's term
  /// sqrt(aa + h ab + h² bb) has the slope (ab + 2 h bb) / (2 sqrt(...)).  Where a speed
  /// vanishes (a kink of the term, its numerator ~0 too) the floor keeps the slope finite:
  /// the root search's bracket takes over from a useless step.
  double operator()(double h, double& slope) const {
    // Two loops, each vectorised (four nodes per instruction): in one loop the compiler kept
    // the nodes scalar, with a branch around each square root (the frame's largest wait).
    double root[8], rate[8];
    for (int q = 0; q < 8; ++q)
      root[q] = std::sqrt(std::max(0.0, aa_[q] + h * (ab_[q] + h * bb_[q])));
    for (int q = 0; q < 8; ++q) rate[q] = (0.5 * ab_[q] + h * bb_[q]) / std::max(root[q], 1e-150);
    double len = 0.0, d = 0.0;
    for (int q = 0; q < 8; ++q) len += root[q], d += rate[q];
    slope = 3.0 * d;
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

/// The root search of eq. 4.5's h for a border whose curve (base point, normal and length in
/// r, as the original patch has them) is shorter than `rest`: r.shortened, r.h, r.midpoint
/// and r.controlled_length.
void search_edge_h(const Vec3& pa, const Vec3& na, const Vec3& pb, const Vec3& nb, double rest,
                   const EdgeControlSettings& st, EdgeControl& r) {
  r.shortened = true;
  const HalvesLength length_at(pa, na, pb, nb, r.base, r.normal);
  const double tol = st.tolerance * rest;
  // Newton's method from eq. 4.6's h0, safeguarded by a bracket [lo, hi] of the root of
  // g(h) = length(h) - L.  Each term |a + h b| of the length is convex in h, so g is: from
  // any h where g rises, the Newton step lands at or past the root (the tangent lies under
  // g), and from there the steps descend on it quadratically.  Where the slope does not help
  // (g falls at h: h is left of g's minimum) the bracket decides: h = 0 is measured (the
  // split alone may restore the length: then h stays 0), the bracket is doubled while g < 0
  // (a tent of height L/2 over a vanishing chord is the longest any half-curve pair needs),
  // or bisected.  On the skirt h0 is on average within 1 % of the root: 2 length
  // evaluations per shortened edge, where bracketing and false position took 4.7.
  const double h0 = std::max(st.k * (rest - glm::length(pb - pa)), 1e-6 * rest);
  // A curve short by less than the tolerance is measured split but unmoved first: the split
  // alone most likely restores its length (a flat mesh at rest then stays flat).
  double h = r.curve_length >= rest - tol ? 0.0 : h0;
  double lo = 0.0, hi = std::numeric_limits<double>::infinity();
  bool zero_measured = false;
  double len = 0.0;
  const int evaluations = st.max_iterations + 9;  // 8 doublings at most, as the bracket had
  for (int it = 0; it < evaluations; ++it) {
    double slope = 0.0;
    len = length_at(h, slope);
    const double g = len - rest;
    if (std::abs(g) <= tol) {
      // Within the tolerance.  One more Newton step, kept only if it measures closer: the
      // search stops anywhere in the ±tol band, and the better step keeps the controlled
      // curves as close to L as the bisection left them (the quadrature differs from the
      // true length by up to ~0.1 % on the most bent halves).
      const double polished = h - g / slope;
      if (std::abs(g) > 0.125 * tol && slope > 0.0 && polished > lo && polished < hi) {
        const double len_p = length_at(polished);
        if (std::abs(len_p - rest) < std::abs(g)) h = polished, len = len_p;
      }
      break;
    }
    if (h == 0.0) {
      if (g >= -tol) break;  // splitting alone already restores (or exceeds) the length
      zero_measured = true;
    }
    if (g < 0.0) {
      lo = h;
      if (h >= rest) break;  // no longer curve within reach: keep the longest tried
    } else {
      hi = h;
    }
    double next = slope > 0.0 ? h - g / slope : (g > 0.0 ? 0.0 : 2.0 * h);
    if (next <= 0.0 && !zero_measured)
      next = 0.0;
    else if (!(next > lo && next < hi))
      next = std::isfinite(hi) ? 0.5 * (lo + hi) : 2.0 * std::max(h, h0);
    h = next;
  }
  r.h = h;
  r.midpoint = r.base + r.normal * h;
  r.controlled_length = len;
}

/// Four borders' curves side by side, structure of arrays ([component][lane]), as
/// cloth_surface.cpp's BorderLanes: the curve's midpoint, its unit normal there and its
/// length, with pn_edge_curve's, the midpoint's and pn_bezier_length's operations per lane
/// (their conditionals as selects), so that the compiler evaluates four borders per vector
/// instruction and the square roots and divisions of four borders overlap instead of
/// waiting on each other.
struct CurveLanes {
  double pa[3][4], na[3][4], pb[3][4], nb[3][4];
  double base[3][4], normal[3][4], length[4];

  void set(int lane, const Vec3& a, const Vec3& an, const Vec3& b, const Vec3& bn) {
    for (int c = 0; c < 3; ++c)
      pa[c][lane] = a[c], na[c][lane] = an[c], pb[c][lane] = b[c], nb[c][lane] = bn[c];
  }
};

inline void curve_lanes(CurveLanes& k) {
  for (int l = 0; l < 4; ++l) {
    const double dx = k.pb[0][l] - k.pa[0][l], dy = k.pb[1][l] - k.pa[1][l],
                 dz = k.pb[2][l] - k.pa[2][l];
    const double da = dx * k.na[0][l] + dy * k.na[1][l] + dz * k.na[2][l];
    const double db = dx * k.nb[0][l] + dy * k.nb[1][l] + dz * k.nb[2][l];
    // The edge control points (pn_edge_control): c1 = (2 pa + pb - (d·na) na) / 3,
    // c2 = (2 pb + pa + (d·nb) nb) / 3.
    double c1[3], c2[3];
    for (int c = 0; c < 3; ++c) {
      c1[c] = (2.0 * k.pa[c][l] + k.pb[c][l] - da * k.na[c][l]) * (1.0 / 3.0);
      c2[c] = (2.0 * k.pb[c][l] + k.pa[c][l] + db * k.nb[c][l]) * (1.0 / 3.0);
    }
    // The mid-edge normal (pn_edge_normal): s = na + nb reflected across the plane normal
    // to d, normalised with one division; na where s vanishes, s / |s| where d does.
    const double d2 = dx * dx + dy * dy + dz * dz;
    const double d2_or_1 = d2 > 0.0 ? d2 : 1.0;
    double sv[3];
    for (int c = 0; c < 3; ++c) sv[c] = k.na[c][l] + k.nb[c][l];
    const double s2 = sv[0] * sv[0] + sv[1] * sv[1] + sv[2] * sv[2];
    const double r = 1.0 / (d2_or_1 * std::sqrt(s2));
    const double inv = d2_or_1 * r, qr = 2.0 * (da + db) * r;
    const bool ok = s2 > 1e-24;
    double nm[3], mid[3];
    const double d[3] = {dx, dy, dz};
    for (int c = 0; c < 3; ++c) {
      nm[c] = ok ? sv[c] * inv - d[c] * qr : k.na[c][l];
      // The curve's midpoint and its normal there (curve_point / curve_normal at 1/2).
      k.base[c][l] = (k.pa[c][l] + k.pb[c][l] + 3.0 * (c1[c] + c2[c])) * 0.125;
      mid[c] = k.na[c][l] + nm[c] + k.nb[c][l];
    }
    const double m2 = mid[0] * mid[0] + mid[1] * mid[1] + mid[2] * mid[2];
    const double m_inv = 1.0 / std::sqrt(m2);
    for (int c = 0; c < 3; ++c) k.normal[c][l] = m2 > 0.0 ? mid[c] * m_inv : k.na[c][l];
    // pn_bezier_length: the speeds at the four Gauss–Legendre nodes, summed in node order.
    double e0[3], e1[3], e2[3];
    for (int c = 0; c < 3; ++c)
      e0[c] = c1[c] - k.pa[c][l], e1[c] = c2[c] - c1[c], e2[c] = k.pb[c][l] - c2[c];
    double len = 0.0;
    for (int q = 0; q < 4; ++q) {
      const double x = e0[0] * kPnSpeed.ss[q] + e1[0] * kPnSpeed.st2[q] + e2[0] * kPnSpeed.tt[q];
      const double y = e0[1] * kPnSpeed.ss[q] + e1[1] * kPnSpeed.st2[q] + e2[1] * kPnSpeed.tt[q];
      const double z = e0[2] * kPnSpeed.ss[q] + e1[2] * kPnSpeed.st2[q] + e2[2] * kPnSpeed.tt[q];
      len += kPnLengthWeight[q] * std::sqrt(x * x + y * y + z * z);
    }
    k.length[l] = 3.0 * len;
  }
}

}  // namespace

KINEDYN_FMA_CLONES void control_edge_length(const Vec3& pa, const Vec3& na, const Vec3& pb,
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
  search_edge_h(pa, na, pb, nb, rest, st, r);
}

KINEDYN_FMA_CLONES void control_edge_lengths(const ClothModel& m, const std::vector<Vec3>& x,
                                             const std::vector<Vec3>& n,
                                             const EdgeControlSettings& st,
                                             std::vector<EdgeControl>& out) {
  const int edge_count = m.edge_count();
  const ClothEdge* edges = m.edges.data();
  EdgeControl* ctl = out.data();
  CurveLanes lanes;
  for (int e = 0; e < edge_count; e += 4) {
    // Edges e .. e + 3 (the last edge repeated where the count runs out: computed, not stored).
    const int group = std::min(4, edge_count - e);
    for (int j = 0; j < 4; ++j) {
      const ClothEdge& edge = edges[e + std::min(j, group - 1)];
      lanes.set(j, x[edge.v[0]], n[edge.v[0]], x[edge.v[1]], n[edge.v[1]]);
    }
    curve_lanes(lanes);
    for (int j = 0; j < group; ++j) {
      EdgeControl& r = ctl[e + j];
      r.h = 0.0;
      r.shortened = false;
      r.base = r.midpoint = Vec3(lanes.base[0][j], lanes.base[1][j], lanes.base[2][j]);
      r.normal = Vec3(lanes.normal[0][j], lanes.normal[1][j], lanes.normal[2][j]);
      r.curve_length = r.controlled_length = lanes.length[j];
    }
  }
  // The shortened borders' searches, after every border is measured.
  for (int e = 0; e < edge_count; ++e) {
    EdgeControl& r = ctl[e];
    const ClothEdge& edge = edges[e];
    if (r.curve_length < edge.rest_length)
      search_edge_h(x[edge.v[0]], n[edge.v[0]], x[edge.v[1]], n[edge.v[1]], edge.rest_length, st,
                    r);
  }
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
