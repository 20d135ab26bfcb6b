#include "core/cloth/pn_triangle.hpp"

#include <cmath>

namespace kinedyn {

void build_pn_patch(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& n0, const Vec3& n1,
                    const Vec3& n2, PnPatch& o) {
  auto& b = o.b;
  b[PnPatch::B300] = p0;
  b[PnPatch::B030] = p1;
  b[PnPatch::B003] = p2;
  b[PnPatch::B210] = pn_edge_control(p0, n0, p1);
  b[PnPatch::B120] = pn_edge_control(p1, n1, p0);
  b[PnPatch::B021] = pn_edge_control(p1, n1, p2);
  b[PnPatch::B012] = pn_edge_control(p2, n2, p1);
  b[PnPatch::B102] = pn_edge_control(p2, n2, p0);
  b[PnPatch::B201] = pn_edge_control(p0, n0, p2);
  const Vec3 e = (b[PnPatch::B210] + b[PnPatch::B120] + b[PnPatch::B021] + b[PnPatch::B012] +
                  b[PnPatch::B102] + b[PnPatch::B201]) *
                 (1.0 / 6.0);
  const Vec3 v = (p0 + p1 + p2) * (1.0 / 3.0);
  b[PnPatch::B111] = e + (e - v) * 0.5;
  o.n[PnPatch::N200] = n0;
  o.n[PnPatch::N020] = n1;
  o.n[PnPatch::N002] = n2;
  o.n[PnPatch::N110] = pn_edge_normal(p0, n0, p1, n1);
  o.n[PnPatch::N011] = pn_edge_normal(p1, n1, p2, n2);
  o.n[PnPatch::N101] = pn_edge_normal(p2, n2, p0, n0);
}

void assemble_pn_patch(const PnBorder& ab, const PnBorder& bc, const PnBorder& ca, PnPatch& o) {
  // A border's two inner control points, nearest its start corner first, as seen by the patch.
  auto near_start = [](const PnBorder& k) { return k.forward ? k.curve->c[1] : k.curve->c[2]; };
  auto near_end = [](const PnBorder& k) { return k.forward ? k.curve->c[2] : k.curve->c[1]; };
  auto start = [](const PnBorder& k) { return k.forward ? k.curve->c[0] : k.curve->c[3]; };
  auto start_normal = [](const PnBorder& k) { return k.forward ? k.curve->na : k.curve->nb; };
  auto& b = o.b;
  b[PnPatch::B300] = start(ab);
  b[PnPatch::B030] = start(bc);
  b[PnPatch::B003] = start(ca);
  b[PnPatch::B210] = near_start(ab);
  b[PnPatch::B120] = near_end(ab);
  b[PnPatch::B021] = near_start(bc);
  b[PnPatch::B012] = near_end(bc);
  b[PnPatch::B102] = near_start(ca);
  b[PnPatch::B201] = near_end(ca);
  const Vec3 e = (b[PnPatch::B210] + b[PnPatch::B120] + b[PnPatch::B021] + b[PnPatch::B012] +
                  b[PnPatch::B102] + b[PnPatch::B201]) *
                 (1.0 / 6.0);
  const Vec3 v = (b[PnPatch::B300] + b[PnPatch::B030] + b[PnPatch::B003]) * (1.0 / 3.0);
  b[PnPatch::B111] = e + (e - v) * 0.5;
  o.n[PnPatch::N200] = start_normal(ab);
  o.n[PnPatch::N020] = start_normal(bc);
  o.n[PnPatch::N002] = start_normal(ca);
  // The mid-edge normal coefficient is symmetric in the edge's two ends.
  o.n[PnPatch::N110] = ab.curve->nm;
  o.n[PnPatch::N011] = bc.curve->nm;
  o.n[PnPatch::N101] = ca.curve->nm;
}

PnWeights pn_weights(double u, double v) {
  const double w = 1.0 - u - v;
  PnWeights o;
  o.pos[PnPatch::B300] = w * w * w;
  o.pos[PnPatch::B030] = u * u * u;
  o.pos[PnPatch::B003] = v * v * v;
  o.pos[PnPatch::B210] = 3.0 * w * w * u;
  o.pos[PnPatch::B120] = 3.0 * w * u * u;
  o.pos[PnPatch::B021] = 3.0 * u * u * v;
  o.pos[PnPatch::B012] = 3.0 * u * v * v;
  o.pos[PnPatch::B102] = 3.0 * w * v * v;
  o.pos[PnPatch::B201] = 3.0 * w * w * v;
  o.pos[PnPatch::B111] = 6.0 * w * u * v;
  o.nrm[PnPatch::N200] = w * w;
  o.nrm[PnPatch::N020] = u * u;
  o.nrm[PnPatch::N002] = v * v;
  o.nrm[PnPatch::N110] = w * u;
  o.nrm[PnPatch::N011] = u * v;
  o.nrm[PnPatch::N101] = w * v;
  return o;
}

Vec3 pn_point(const PnPatch& p, const PnWeights& w) {
  Vec3 r(0.0);
  for (int k = 0; k < 10; ++k) r += p.b[k] * w.pos[k];
  return r;
}

Vec3 pn_normal(const PnPatch& p, const PnWeights& w) {
  Vec3 r(0.0);
  for (int k = 0; k < 6; ++k) r += p.n[k] * w.nrm[k];
  const double l = glm::length(r);
  return l > 0.0 ? r / l : p.n[PnPatch::N200];
}

PnSparseWeights pn_sparse_weights(double u, double v) {
  const PnWeights w = pn_weights(u, v);
  double folded[9];
  // b111 = E + (E - V) / 2 = (1/4) Σ edge points - (1/6) Σ corners.
  const double w111 = w.pos[PnPatch::B111];
  for (int k = 0; k < 9; ++k) folded[k] = w.pos[k] + w111 * (k < 3 ? -1.0 / 6.0 : 0.25);
  PnSparseWeights s;
  for (int k = 0; k < 9; ++k)
    if (std::abs(folded[k]) > 1e-14) s.pos_index[s.pos_count] = k, s.pos[s.pos_count++] = folded[k];
  for (int k = 0; k < 6; ++k)
    if (std::abs(w.nrm[k]) > 1e-14) s.nrm_index[s.nrm_count] = k, s.nrm[s.nrm_count++] = w.nrm[k];
  return s;
}

Vec3 pn_point(const PnPatch& p, const PnSparseWeights& w) {
  Vec3 r(0.0);
  for (int k = 0; k < w.pos_count; ++k) r += p.b[w.pos_index[k]] * w.pos[k];
  return r;
}

Vec3 pn_normal(const PnPatch& p, const PnSparseWeights& w) {
  Vec3 r(0.0);
  for (int k = 0; k < w.nrm_count; ++k) r += p.n[w.nrm_index[k]] * w.nrm[k];
  const double l2 = glm::dot(r, r);
  return l2 > 0.0 ? r * (1.0 / std::sqrt(l2)) : p.n[PnPatch::N200];
}

Vec3 curve_point(const PnCurve& k, double t) {
  const double s = 1.0 - t;
  return k.c[0] * (s * s * s) + k.c[1] * (3.0 * s * s * t) + k.c[2] * (3.0 * s * t * t) +
         k.c[3] * (t * t * t);
}

Vec3 curve_normal(const PnCurve& k, double t) {
  const double s = 1.0 - t;
  const Vec3 n = k.na * (s * s) + k.nm * (s * t) + k.nb * (t * t);
  const double l = glm::length(n);
  return l > 0.0 ? n / l : k.na;
}

double border_length(const Vec3& pa, const Vec3& na, const Vec3& pb, const Vec3& nb) {
  return pn_bezier_length(pa, pn_edge_control(pa, na, pb), pn_edge_control(pb, nb, pa), pb);
}

}  // namespace kinedyn
