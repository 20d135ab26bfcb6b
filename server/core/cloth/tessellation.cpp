#include "core/cloth/tessellation.hpp"

#include <map>
#include <tuple>

#include "core/common/error.hpp"

namespace kinedyn {

namespace {

/// Local parameters (u, v) in sub-patch s of a point with coarse barycentrics (w, u, v).
/// Sub-patches: 0 = (P0, M01, M20), 1 = (M01, P1, M12), 2 = (M20, M12, P2),
/// 3 = (M01, M12, M20), M_ab the midpoint of the edge between corners a and b.
void local_uv(int s, double w, double u, double v, double& lu, double& lv) {
  switch (s) {
    case 0:
      lu = 2.0 * u, lv = 2.0 * v;
      break;
    case 1:
      lu = 2.0 * u - 1.0, lv = 2.0 * v;
      break;
    case 2:
      lu = 2.0 * u, lv = 2.0 * v - 1.0;
      break;
    default:
      lu = 1.0 - 2.0 * w, lv = 1.0 - 2.0 * u;
      break;
  }
}

/// Builds samples from coarse-triangle grid coordinates (a, b, c), a + b + c = N (N even),
/// sharing particles and coarse-edge points between faces.
class Builder {
 public:
  Builder(const ClothModel& m, TessellationLayout& out) : m_(m), out_(out) {}

  /// The sample at grid point (a, b, c) of face f, with `subpatch` owning it when it is
  /// not a particle or an edge midpoint.
  std::uint32_t sample(int f, int a, int b, int c, int n_grid, int subpatch) {
    const auto& t = m_.faces[f];
    const int corner_weight[3] = {a, b, c};
    for (int k = 0; k < 3; ++k)
      if (corner_weight[k] == n_grid) return particle(t[k], f, a, b, c, n_grid);
    // On a coarse edge: corner k to k+1 when the third corner's weight is 0.
    for (int k = 0; k < 3; ++k) {
      if (corner_weight[(k + 2) % 3] != 0) continue;
      const int e = m_.face_edges[f][k];
      const ClothEdge& edge = m_.edges[e];
      // Position along the edge from edge.v[0], in grid units.
      const int from_k = corner_weight[(k + 1) % 3];
      const int along = edge.v[0] == t[k] ? from_k : n_grid - from_k;
      const auto key = std::make_tuple(1, e, along);
      if (auto it = index_.find(key); it != index_.end()) return it->second;
      SurfaceSample s = patch_sample(f, a, b, c, n_grid, subpatch);
      if (2 * along == n_grid) s.kind = SurfaceSample::Kind::EdgeMidpoint, s.index = e;
      return add(key, s);
    }
    return add(std::make_tuple(2, f, a * (n_grid + 1) + b),
               patch_sample(f, a, b, c, n_grid, subpatch));
  }

  void triangle(std::uint32_t i, std::uint32_t j, std::uint32_t k) {
    out_.triangles.push_back({i, j, k});
  }

 private:
  SurfaceSample patch_sample(int f, int a, int b, int c, int n_grid, int subpatch) const {
    const double w = static_cast<double>(a) / n_grid, u = static_cast<double>(b) / n_grid,
                 v = static_cast<double>(c) / n_grid;
    SurfaceSample s;
    s.kind = SurfaceSample::Kind::Patch;
    s.index = s.face = f;
    s.subpatch = subpatch;
    double lu = 0.0, lv = 0.0;
    local_uv(subpatch, w, u, v, lu, lv);
    s.sub = pn_sparse_weights(lu, lv);
    s.coarse = pn_sparse_weights(u, v);
    return s;
  }

  std::uint32_t particle(int p, int f, int a, int b, int c, int n_grid) {
    const auto key = std::make_tuple(0, p, 0);
    if (auto it = index_.find(key); it != index_.end()) return it->second;
    SurfaceSample s = patch_sample(f, a, b, c, n_grid, 0);
    s.kind = SurfaceSample::Kind::Particle;
    s.index = p;
    return add(key, s);
  }

  std::uint32_t add(const std::tuple<int, int, int>& key, const SurfaceSample& s) {
    const auto i = static_cast<std::uint32_t>(out_.samples.size());
    out_.samples.push_back(s);
    index_.emplace(key, i);
    return i;
  }

  const ClothModel& m_;
  TessellationLayout& out_;
  std::map<std::tuple<int, int, int>, std::uint32_t> index_;
};

int owner_subpatch(int a, int b, int c, int half) {
  if (a > half) return 0;
  if (b > half) return 1;
  if (c > half) return 2;
  if (a == half && b + c == half) return 0;  // on an inner edge: either side evaluates it the same
  if (b == half && a + c == half) return 1;
  if (c == half && a + b == half) return 2;
  return 3;
}

void build_grid(const ClothModel& m, int level, TessellationLayout& out) {
  Builder builder(m, out);
  const int n = 2 * level;
  for (int f = 0; f < m.face_count(); ++f) {
    // Point (b, c) of the grid: corner weights (n - b - c, b, c).
    auto at = [&](int b, int c) {
      const int a = n - b - c;
      return builder.sample(f, a, b, c, n, owner_subpatch(a, b, c, level));
    };
    for (int c = 0; c < n; ++c)
      for (int b = 0; b + c < n; ++b) {
        builder.triangle(at(b, c), at(b + 1, c), at(b, c + 1));
        if (b + c + 2 <= n) builder.triangle(at(b + 1, c), at(b + 1, c + 1), at(b, c + 1));
      }
  }
}

void build_fan18(const ClothModel& m, TessellationLayout& out) {
  Builder builder(m, out);
  // Coarse grid of 12ths holds every point: corners, edge midpoints (6), inner-edge
  // midpoints (3), sub-patch centres (2 and 4).
  constexpr int N = 12;
  for (int f = 0; f < m.face_count(); ++f) {
    auto at = [&](int a, int b, int sub) { return builder.sample(f, a, b, N - a - b, N, sub); };
    const auto p0 = at(12, 0, 0), p1 = at(0, 12, 1), p2 = at(0, 0, 2);
    const auto m01 = at(6, 6, 3), m12 = at(0, 6, 3), m20 = at(6, 0, 3);
    const auto q01_12 = at(3, 6, 3), q12_20 = at(3, 3, 3), q20_01 = at(6, 3, 3);
    const auto c0 = at(8, 2, 0), c1 = at(2, 8, 1), c2 = at(2, 2, 2), c3 = at(4, 4, 3);
    auto fan = [&](std::uint32_t centre, std::initializer_list<std::uint32_t> loop) {
      const std::uint32_t* v = loop.begin();
      const size_t n = loop.size();
      for (size_t k = 0; k < n; ++k) builder.triangle(centre, v[k], v[(k + 1) % n]);
    };
    fan(c0, {p0, m01, q20_01, m20});
    fan(c1, {m01, p1, m12, q01_12});
    fan(c2, {m20, q12_20, m12, p2});
    fan(c3, {m01, q01_12, m12, q12_20, m20, q20_01});
    out.fan_points.push_back({q01_12, q12_20, q20_01, c0, c1, c2, c3});
  }
}

}  // namespace

TessellationLayout build_tessellation(const ClothModel& model, const TessellationOptions& o) {
  TessellationLayout out;
  out.options = o;
  if (o.scheme == TessellationScheme::Fan18) {
    build_fan18(model, out);
    out.triangles_per_face = 18;
  } else {
    if (o.level < 1 || o.level > 16)
      throw Error("tessellation level must be in 1..16, got " + std::to_string(o.level));
    build_grid(model, o.level, out);
    out.triangles_per_face = 4 * o.level * o.level;
  }
  out.particle_sample.assign(model.particle_count(), 0);
  out.edge_sample.assign(model.edge_count(), 0);
  for (size_t k = 0; k < out.samples.size(); ++k) {
    const SurfaceSample& s = out.samples[k];
    if (s.kind == SurfaceSample::Kind::Particle)
      out.particle_sample[s.index] = static_cast<std::uint32_t>(k);
    if (s.kind == SurfaceSample::Kind::EdgeMidpoint)
      out.edge_sample[s.index] = static_cast<std::uint32_t>(k);
  }
  return out;
}

bool parse_tessellation_scheme(const std::string& name, TessellationScheme& out) {
  if (name == "fan18") return out = TessellationScheme::Fan18, true;
  if (name == "grid") return out = TessellationScheme::Grid, true;
  return false;
}

}  // namespace kinedyn
