#include "core/cloth/cloth_surface.hpp"

#include <cmath>

#include "core/cloth/normal_control.hpp"
#include "core/common/cpu_dispatch.hpp"

namespace kinedyn {

const char* smoothing_mode_name(SmoothingMode mode) {
  return mode == SmoothingMode::Proposed ? "proposed" : "pn";
}

bool parse_smoothing_mode(const std::string& name, SmoothingMode& out) {
  if (name == "proposed") return out = SmoothingMode::Proposed, true;
  if (name == "pn") return out = SmoothingMode::PnOnly, true;
  return false;
}

SmoothingWorkspace::SmoothingWorkspace(const ClothModel& m)
    : face_normal(m.face_count(), Vec3(0.0)),
      average_normal(m.particle_count(), Vec3(0.0)),
      controlled_normal(m.particle_count(), Vec3(0.0)),
      edge_force(m.edge_count(), Vec3(0.0)),
      edge(m.edge_count()),
      half(m.edge_count()),
      inner(m.face_count()),
      sub(m.face_count()),
      coarse(m.face_count()),
      half_sums(m.edge_count()) {}

ClothSurface make_surface(const TessellationLayout& layout) {
  ClothSurface s;
  s.positions.assign(layout.samples.size(), Vec3(0.0));
  s.normals.assign(layout.samples.size(), Vec3(0.0));
  s.triangles = layout.triangles;
  s.topology_version = 1;
  return s;
}

namespace {

/// Four pn_border_sums problems side by side, structure of arrays ([component][lane]), so
/// that the compiler evaluates the four in vector instructions (four square roots and
/// divisions in one).  border_sums_lanes is pn_border_sums on each lane: the same
/// operations in the same order, so the same doubles; its two conditionals are written as
/// selects between values computed on both sides (the discarded side may divide by zero,
/// harmlessly), which is what lets the loop be vectorised.
struct BorderLanes {
  double pa[3][4], na[3][4], pb[3][4], nb[3][4];
  double inner[3][4], nm[3][4];

  void set(int lane, const Vec3& a, const Vec3& an, const Vec3& b, const Vec3& bn) {
    for (int c = 0; c < 3; ++c)
      pa[c][lane] = a[c], na[c][lane] = an[c], pb[c][lane] = b[c], nb[c][lane] = bn[c];
  }
  void get(int lane, PnBorderSums& out) const {
    out.inner = Vec3(inner[0][lane], inner[1][lane], inner[2][lane]);
    out.nm = Vec3(nm[0][lane], nm[1][lane], nm[2][lane]);
  }
};

inline void border_sums_lanes(BorderLanes& b) {
  for (int l = 0; l < 4; ++l) {
    const double dx = b.pb[0][l] - b.pa[0][l], dy = b.pb[1][l] - b.pa[1][l],
                 dz = b.pb[2][l] - b.pa[2][l];
    const double da = dx * b.na[0][l] + dy * b.na[1][l] + dz * b.na[2][l];
    const double db = dx * b.nb[0][l] + dy * b.nb[1][l] + dz * b.nb[2][l];
    for (int c = 0; c < 3; ++c)
      b.inner[c][l] = b.pa[c][l] + b.pb[c][l] - (b.na[c][l] * da - b.nb[c][l] * db) * (1.0 / 3.0);
    // The mid-edge normal: s = na + nb reflected across the plane normal to d, h = s - q d
    // with q = 2 (d·s) / |d|², normalised.  A reflection keeps the length, |h| = |s|, so
    // one division serves both factors: r = 1 / (|d|² |s|), 1 / |s| = |d|² r and
    // q / |s| = 2 (d·s) r, and the square root does not wait for q (as pn_border_sums).
    // d = 0 (no reflection): |d|² taken as 1.
    const double d2 = dx * dx + dy * dy + dz * dz;
    const double d2_or_1 = d2 > 0.0 ? d2 : 1.0;
    const double sx = b.na[0][l] + b.nb[0][l], sy = b.na[1][l] + b.nb[1][l],
                 sz = b.na[2][l] + b.nb[2][l];
    const double s2 = sx * sx + sy * sy + sz * sz;
    const double r = 1.0 / (d2_or_1 * std::sqrt(s2));
    const double inv = d2_or_1 * r, qr = 2.0 * (da + db) * r;
    const bool ok = s2 > 1e-24;
    b.nm[0][l] = ok ? sx * inv - dx * qr : b.na[0][l];
    b.nm[1][l] = ok ? sy * inv - dy * qr : b.na[1][l];
    b.nm[2][l] = ok ? sz * inv - dz * qr : b.na[2][l];
  }
}

/// Eight normalisations side by side, as BorderLanes: lane l of `out` is the unit direction
/// of lane l of `in`, or `fallback` where it vanishes (r (1 / |r|), the same doubles as
/// the scalar form).
struct NormalLanes {
  double in[3][8], fallback[3][8], out[3][8];

  void set(int lane, const Vec3& r, const Vec3& fb) {
    for (int c = 0; c < 3; ++c) in[c][lane] = r[c], fallback[c][lane] = fb[c];
  }
  Vec3 get(int lane) const { return Vec3(out[0][lane], out[1][lane], out[2][lane]); }
};

inline void normalise_lanes(NormalLanes& n) {
  for (int l = 0; l < 8; ++l) {
    const double l2 = n.in[0][l] * n.in[0][l] + n.in[1][l] * n.in[1][l] + n.in[2][l] * n.in[2][l];
    const double inv = 1.0 / std::sqrt(l2);
    const bool ok = l2 > 0.0;
    for (int c = 0; c < 3; ++c) n.out[c][l] = ok ? n.in[c][l] * inv : n.fallback[c][l];
  }
}

/// Fan18's seven interior points of every face, straight from the sub-patch borders: the
/// same values as evaluating the four PN sub-patches (build_subpatches) at those points, up
/// to rounding, without building the patches (their centres and inner-edge midpoints need
/// only PnBorderSums of each border).  The border sums go four at a time (two edges' halves,
/// or a face's three inner edges) and a face's seven normals eight at a time, through the
/// lanes above.
void fan18_points(const ClothModel& m, const TessellationLayout& layout, const std::vector<Vec3>& x,
                  const std::vector<Vec3>& n, SmoothingWorkspace& ws, ClothSurface& out) {
  const int edge_count = m.edge_count();
  BorderLanes lanes;
  for (int e = 0; e < edge_count; e += 2) {
    // Edges e and e + 1 (e again for an odd count's last: computed twice, stored once).
    const int pair[2] = {e, e + 1 < edge_count ? e + 1 : e};
    for (int j = 0; j < 2; ++j) {
      const ClothEdge& edge = m.edges[pair[j]];
      const EdgeControl& c = ws.edge[pair[j]];
      lanes.set(2 * j, x[edge.v[0]], n[edge.v[0]], c.midpoint, c.normal);
      lanes.set(2 * j + 1, c.midpoint, c.normal, x[edge.v[1]], n[edge.v[1]]);
    }
    border_sums_lanes(lanes);
    for (int j = 0; j < 2; ++j) {
      lanes.get(2 * j, ws.half_sums[pair[j]][0]);
      lanes.get(2 * j + 1, ws.half_sums[pair[j]][1]);
    }
  }
  NormalLanes normals;
  normals.set(7, Vec3(1.0, 0.0, 0.0), Vec3(1.0, 0.0, 0.0));  // unused lane
  for (int f = 0; f < m.face_count(); ++f) {
    const auto& t = m.faces[f];
    const int e01 = m.face_edges[f][0], e12 = m.face_edges[f][1], e20 = m.face_edges[f][2];
    const EdgeControl &c01 = ws.edge[e01], &c12 = ws.edge[e12], &c20 = ws.edge[e20];
    // The half of edge e at corner p.
    auto half = [&](int e, int p) -> const PnBorderSums& {
      return ws.half_sums[e][m.edges[e].v[0] == p ? 0 : 1];
    };
    // The inner edges M01→M12, M12→M20, M20→M01 (lane 3 repeats lane 0, unused).
    lanes.set(0, c01.midpoint, c01.normal, c12.midpoint, c12.normal);
    lanes.set(1, c12.midpoint, c12.normal, c20.midpoint, c20.normal);
    lanes.set(2, c20.midpoint, c20.normal, c01.midpoint, c01.normal);
    lanes.set(3, c01.midpoint, c01.normal, c12.midpoint, c12.normal);
    border_sums_lanes(lanes);
    PnBorderSums in0, in1, in2;
    lanes.get(0, in0), lanes.get(1, in1), lanes.get(2, in2);
    const auto& k = layout.fan_points[f];
    auto border_mid = [&](int lane, const EdgeControl& a, const EdgeControl& b,
                          const PnBorderSums& in) {
      out.positions[k[lane]] = (a.midpoint + b.midpoint + 3.0 * in.inner) * 0.125;
      normals.set(lane, a.normal + b.normal + in.nm, a.normal);
    };
    border_mid(0, c01, c12, in0);
    border_mid(1, c12, c20, in1);
    border_mid(2, c20, c01, in2);
    // Sub-patch centre from its corner normals and its three borders.
    auto centre = [&](int lane, const Vec3& na, const Vec3& nb, const Vec3& nc,
                      const PnBorderSums& ab, const PnBorderSums& bc, const PnBorderSums& ca) {
      out.positions[k[lane]] = (ab.inner + bc.inner + ca.inner) * (1.0 / 6.0);
      normals.set(lane, na + nb + nc + ab.nm + bc.nm + ca.nm, na);
    };
    const PnBorderSums &h0a = half(e01, t[0]), &h0b = half(e20, t[0]);
    const PnBorderSums &h1a = half(e01, t[1]), &h1b = half(e12, t[1]);
    const PnBorderSums &h2a = half(e12, t[2]), &h2b = half(e20, t[2]);
    centre(3, n[t[0]], c01.normal, c20.normal, h0a, in2, h0b);     // P0 M01 M20
    centre(4, c01.normal, n[t[1]], c12.normal, h1a, h1b, in0);     // M01 P1 M12
    centre(5, c20.normal, c12.normal, n[t[2]], in1, h2a, h2b);     // M20 M12 P2
    centre(6, c01.normal, c12.normal, c20.normal, in0, in1, in2);  // M01 M12 M20
    normalise_lanes(normals);
    for (int j = 0; j < 7; ++j) out.normals[k[j]] = normals.get(j);
  }
}

}  // namespace

void build_subpatches(const ClothModel& m, const std::vector<Vec3>& x, const std::vector<Vec3>& n,
                      SmoothingWorkspace& ws) {
  // Four patches per face from its corners and its (controlled) edge midpoints (4.3.3), as
  // PN triangles again; their borders are built once and shared.
  for (int e = 0; e < m.edge_count(); ++e) {
    const ClothEdge& edge = m.edges[e];
    const EdgeControl& c = ws.edge[e];
    ws.half[e][0] = pn_edge_curve(x[edge.v[0]], n[edge.v[0]], c.midpoint, c.normal);
    ws.half[e][1] = pn_edge_curve(c.midpoint, c.normal, x[edge.v[1]], n[edge.v[1]]);
  }
  for (int f = 0; f < m.face_count(); ++f) {
    const auto& t = m.faces[f];
    const int e01 = m.face_edges[f][0], e12 = m.face_edges[f][1], e20 = m.face_edges[f][2];
    const EdgeControl &c01 = ws.edge[e01], &c12 = ws.edge[e12], &c20 = ws.edge[e20];
    auto& in = ws.inner[f];
    in[0] = pn_edge_curve(c01.midpoint, c01.normal, c12.midpoint, c12.normal);
    in[1] = pn_edge_curve(c12.midpoint, c12.normal, c20.midpoint, c20.normal);
    in[2] = pn_edge_curve(c20.midpoint, c20.normal, c01.midpoint, c01.normal);
    // The half of edge e from corner p to its midpoint, and from the midpoint to p.
    auto from = [&](int e, int p) {
      return m.edges[e].v[0] == p ? PnBorder{&ws.half[e][0], true}
                                  : PnBorder{&ws.half[e][1], false};
    };
    auto to = [&](int e, int p) {
      return m.edges[e].v[1] == p ? PnBorder{&ws.half[e][1], true}
                                  : PnBorder{&ws.half[e][0], false};
    };
    auto& s = ws.sub[f];
    assemble_pn_patch(from(e01, t[0]), {&in[2], false}, to(e20, t[0]), s[0]);  // P0 M01 M20
    assemble_pn_patch(to(e01, t[1]), from(e12, t[1]), {&in[0], false}, s[1]);  // M01 P1 M12
    assemble_pn_patch({&in[1], false}, to(e12, t[2]), from(e20, t[2]), s[2]);  // M20 M12 P2
    assemble_pn_patch({&in[0], true}, {&in[1], true}, {&in[2], true}, s[3]);   // M01 M12 M20
  }
}

KINEDYN_FMA_CLONES void smooth_cloth(const ClothModel& m, const TessellationLayout& layout,
                                     const SmoothingSettings& st, const std::vector<Vec3>& x,
                                     SmoothingWorkspace& ws, ClothSurface& out) {
  face_normals(m, x, ws.face_normal);
  average_normals(m, ws.face_normal, ws.average_normal);
  const bool proposed = st.mode == SmoothingMode::Proposed;
  const std::vector<Vec3>& particle_normal = proposed ? ws.controlled_normal : ws.average_normal;
  if (proposed) {
    controlled_normals(m, x, ws.face_normal, ws.average_normal, ws.edge_force,
                       ws.controlled_normal);
    const std::vector<Vec3>& n = ws.controlled_normal;
    control_edge_lengths(m, x, n, st.edge, ws.edge);
    for (int e = 0; e < m.edge_count(); ++e) {
      out.positions[layout.edge_sample[e]] = ws.edge[e].midpoint;
      out.normals[layout.edge_sample[e]] = ws.edge[e].normal;
    }
    for (int i = 0; i < m.particle_count(); ++i) {
      out.positions[layout.particle_sample[i]] = x[i];
      out.normals[layout.particle_sample[i]] = n[i];
    }
    if (!layout.fan_points.empty()) {
      fan18_points(m, layout, x, n, ws, out);
      return;
    }
    build_subpatches(m, x, n, ws);
  } else {
    const std::vector<Vec3>& n = ws.average_normal;
    for (int f = 0; f < m.face_count(); ++f) {
      const auto& t = m.faces[f];
      build_pn_patch(x[t[0]], x[t[1]], x[t[2]], n[t[0]], n[t[1]], n[t[2]], ws.coarse[f]);
    }
  }

  const size_t count = layout.samples.size();
  for (size_t k = 0; k < count; ++k) {
    const SurfaceSample& s = layout.samples[k];
    switch (s.kind) {
      case SurfaceSample::Kind::Particle:
        out.positions[k] = x[s.index];
        out.normals[k] = particle_normal[s.index];
        continue;
      case SurfaceSample::Kind::EdgeMidpoint:
        if (proposed) continue;  // written above
        break;
      case SurfaceSample::Kind::Patch:
        break;
    }
    const PnPatch& patch = proposed ? ws.sub[s.face][s.subpatch] : ws.coarse[s.face];
    const PnSparseWeights& w = proposed ? s.sub : s.coarse;
    out.positions[k] = pn_point(patch, w);
    out.normals[k] = pn_normal(patch, w);
  }
}

}  // namespace kinedyn
