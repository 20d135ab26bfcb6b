#pragma once
// PN triangles (Vlachos, Peters, Boyd and Mitchell 2001), the surface generation of 4.3.1: a
// cubic Bézier patch per triangle from its corner positions and normals (Figure 4.2), and a
// quadratic normal field.  Barycentric weights: w = 1 - u - v on corner 0, u on corner 1, v
// on corner 2.  A patch's border curve between two corners depends only on those corners,
// so neighbouring patches meet without cracks (pn_edge_curve is that curve).
#include <array>
#include <cmath>
#include <cstdint>

#include "core/math/types.hpp"

namespace kinedyn {

/// Control points b_ijk (i on corner 0, j on corner 1, k on corner 2) and normal
/// coefficients n_ijk, in a fixed order.
struct PnPatch {
  enum { B300, B030, B003, B210, B120, B021, B012, B102, B201, B111 };
  enum { N200, N020, N002, N110, N011, N101 };
  std::array<Vec3, 10> b;
  std::array<Vec3, 6> n;
};

/// Corner normals must be unit length (as Vlachos assumes).
void build_pn_patch(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& n0, const Vec3& n1,
                    const Vec3& n2, PnPatch& out);

/// The Bernstein weights of a parameter point: position = Σ b[k] pos[k], normal ∝ Σ n[k] nrm[k].
struct PnWeights {
  std::array<double, 10> pos{};
  std::array<double, 6> nrm{};
};
PnWeights pn_weights(double u, double v);

Vec3 pn_point(const PnPatch& patch, const PnWeights& w);
/// The unit normal of the quadratic normal field (not of the cubic patch's tangent plane).
Vec3 pn_normal(const PnPatch& patch, const PnWeights& w);

/// The same weights, sparse, with b111 folded into the nine other control points (it is
/// the fixed combination E + (E - V) / 2 of them): evaluation skips the zero terms, so a
/// patch's centre takes 6 (it is E) and a point of its border 4.  For fixed sample points.
struct PnSparseWeights {
  int pos_count = 0, nrm_count = 0;
  std::array<std::uint8_t, 9> pos_index{};
  std::array<double, 9> pos{};
  std::array<std::uint8_t, 6> nrm_index{};
  std::array<double, 6> nrm{};
};
PnSparseWeights pn_sparse_weights(double u, double v);
Vec3 pn_point(const PnPatch& patch, const PnSparseWeights& w);
Vec3 pn_normal(const PnPatch& patch, const PnSparseWeights& w);

/// The patch border from corner a to corner b: a cubic Bézier curve c0..c3 and the quadratic
/// normal (1-t)² na + (1-t) t nm + t² nb (Vlachos' normal field restricted to the edge).
struct PnCurve {
  std::array<Vec3, 4> c;
  Vec3 na{0.0}, nm{0.0}, nb{0.0};
};

/// Vlachos' edge control point near corner i on the edge to corner j: the point a third of
/// the way along, projected onto corner i's tangent plane: (2 Pi + Pj - w_ij Ni) / 3 with
/// w_ij = (Pj - Pi) · Ni.  (Inline: the smoothing evaluates about a thousand per frame.)
inline Vec3 pn_edge_control(const Vec3& pi, const Vec3& ni, const Vec3& pj) {
  return (2.0 * pi + pj - glm::dot(pj - pi, ni) * ni) * (1.0 / 3.0);
}

/// The mid-edge normal coefficient: Ni + Nj reflected across the plane perpendicular to the
/// edge, h_ij = Ni + Nj - v_ij (Pj - Pi), v_ij = 2 (Pj - Pi) · (Ni + Nj) / |Pj - Pi|²,
/// normalised.  Symmetric in the edge's two ends.
inline Vec3 pn_edge_normal(const Vec3& pi, const Vec3& ni, const Vec3& pj, const Vec3& nj) {
  const Vec3 d = pj - pi;
  const double d2 = glm::dot(d, d);
  const Vec3 s = ni + nj;
  const double s2 = glm::dot(s, s);
  // Opposite corner normals (h = 0) give no mid-edge preference: fall back to corner i's.
  if (!(s2 > 1e-24)) return ni;
  // A reflection keeps the length (|h| = |s|): h / |h| = s / |s| - d (2 d·s / (|d|² |s|)),
  // both factors from one division.
  if (!(d2 > 0.0)) return s * (1.0 / std::sqrt(s2));
  const double r = 1.0 / (d2 * std::sqrt(s2));
  return s * (d2 * r) - d * (2.0 * glm::dot(d, s) * r);
}

inline PnCurve pn_edge_curve(const Vec3& pa, const Vec3& na, const Vec3& pb, const Vec3& nb) {
  PnCurve c;
  c.c = {pa, pn_edge_control(pa, na, pb), pn_edge_control(pb, nb, pa), pb};
  c.na = na;
  c.nb = nb;
  c.nm = pn_edge_normal(pa, na, pb, nb);
  return c;
}

/// What a patch's centre and a border's midpoint need of a border curve, the same seen from
/// either end: the sum c1 + c2 of its inner control points and its mid-edge normal.  A
/// patch's centre is the mean of its borders' inner control points (E of Vlachos' b111:
/// the corners' Bernstein weight cancels there), its normal ∝ Σ corner normals + Σ mid-edge
/// normals; a border's midpoint is (c0 + c3 + 3 (c1 + c2)) / 8, its normal
/// ∝ na + nm + nb.
struct PnBorderSums {
  Vec3 inner{0.0};
  Vec3 nm{0.0};
};
inline PnBorderSums pn_border_sums(const Vec3& pa, const Vec3& na, const Vec3& pb, const Vec3& nb) {
  // The two edge control points (pn_edge_control) summed: with d = pb - pa,
  // (2 pa + pb - (d·na) na + 2 pb + pa + (d·nb) nb) / 3 = pa + pb - ((d·na) na - (d·nb) nb) / 3.
  // The mid-edge normal (pn_edge_normal) reflects na + nb across the plane normal to d, and
  // d·(na + nb) is the sum of the same two projections.
  const Vec3 d = pb - pa;
  const double da = glm::dot(d, na), db = glm::dot(d, nb);
  PnBorderSums s;
  s.inner = pa + pb - (na * da - nb * db) * (1.0 / 3.0);
  // The normal as pn_edge_normal computes it, with d·(na + nb) = da + db.
  const double d2 = glm::dot(d, d);
  const Vec3 sum = na + nb;
  const double s2 = glm::dot(sum, sum);
  const double d2_or_1 = d2 > 0.0 ? d2 : 1.0;
  const double r = 1.0 / (d2_or_1 * std::sqrt(s2));
  s.nm = s2 > 1e-24 ? sum * (d2_or_1 * r) - d * (2.0 * (da + db) * r) : na;
  return s;
}

/// A border curve as one patch sees it: `forward` when it runs from the patch's earlier
/// corner to the later one (A→B, B→C, C→A), reversed otherwise.
struct PnBorder {
  const PnCurve* curve = nullptr;
  bool forward = true;
};

/// The same patch as build_pn_patch, from its three corners and its three border curves
/// A→B, B→C, C→A already built (shared borders are then computed once per mesh edge).
void assemble_pn_patch(const PnBorder& ab, const PnBorder& bc, const PnBorder& ca, PnPatch& out);
Vec3 curve_point(const PnCurve& curve, double t);
Vec3 curve_normal(const PnCurve& curve, double t);  // unit
/// The 4-point Gauss–Legendre rule on [0, 1] that curve_length uses.
inline constexpr double kPnLengthNode[4] = {0.0694318442029737, 0.3300094782075719,
                                            0.6699905217924281, 0.9305681557970263};
inline constexpr double kPnLengthWeight[4] = {0.1739274225687269, 0.3260725774312731,
                                              0.3260725774312731, 0.1739274225687269};
/// The Bernstein factors of c'(t) / 3 at those nodes: (1-t)², 2 (1-t) t and t².  Constant
/// folded at compile time to the same doubles the expressions give at run time.
struct PnSpeedFactors {
  double ss[4], st2[4], tt[4];
};
constexpr PnSpeedFactors pn_speed_factors() {
  PnSpeedFactors f{};
  for (int q = 0; q < 4; ++q) {
    const double t = kPnLengthNode[q], s = 1.0 - t;
    f.ss[q] = s * s, f.st2[q] = 2.0 * s * t, f.tt[q] = t * t;
  }
  return f;
}
inline constexpr PnSpeedFactors kPnSpeed = pn_speed_factors();
/// Arc length by 4-point Gauss–Legendre quadrature of the speed |c'(t)| (exact enough for
/// the smooth cubic borders: the dissertation sums chord lengths to the same end, 4.3.3).
/// The four speeds are computed component-wise over the nodes (one vector instruction per
/// step, with the four square roots in one), then summed in node order as before: the same
/// doubles as the scalar loop.
inline double pn_bezier_length(const Vec3& c0, const Vec3& c1, const Vec3& c2, const Vec3& c3) {
  // c'(t) = 3 [(1-t)² d0 + 2 (1-t) t d1 + t² d2], d_i = c_{i+1} - c_i.
  const Vec3 d0 = c1 - c0, d1 = c2 - c1, d2 = c3 - c2;
  double speed[4];
  for (int q = 0; q < 4; ++q) {
    const double x = d0.x * kPnSpeed.ss[q] + d1.x * kPnSpeed.st2[q] + d2.x * kPnSpeed.tt[q];
    const double y = d0.y * kPnSpeed.ss[q] + d1.y * kPnSpeed.st2[q] + d2.y * kPnSpeed.tt[q];
    const double z = d0.z * kPnSpeed.ss[q] + d1.z * kPnSpeed.st2[q] + d2.z * kPnSpeed.tt[q];
    speed[q] = std::sqrt(x * x + y * y + z * z);
  }
  double len = 0.0;
  for (int q = 0; q < 4; ++q) len += kPnLengthWeight[q] * speed[q];
  return 3.0 * len;
}
inline double curve_length(const PnCurve& k) {
  return pn_bezier_length(k.c[0], k.c[1], k.c[2], k.c[3]);
}
/// The length of the border from (pa, na) to (pb, nb) without building its normals.
double border_length(const Vec3& pa, const Vec3& na, const Vec3& pb, const Vec3& nb);

}  // namespace kinedyn
