#include "core/model/shape.hpp"

#include <cmath>
#include <numbers>

namespace kinedyn {

const char* shape_kind_name(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::Box:
      return "box";
    case ShapeKind::Ellipsoid:
      return "ellipsoid";
    case ShapeKind::Frustum:
      return "frustum";
  }
  return "?";
}

bool parse_shape_kind(const std::string& name, ShapeKind& kind) {
  if (name == "box") return kind = ShapeKind::Box, true;
  if (name == "ellipsoid") return kind = ShapeKind::Ellipsoid, true;
  if (name == "frustum") return kind = ShapeKind::Frustum, true;
  return false;
}

namespace {

TriangleMesh box_mesh(const Vec3& c, const Vec3& h) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(c +
                         Vec3((i & 1) ? h.x : -h.x, (i & 2) ? h.y : -h.y, (i & 4) ? h.z : -h.z));
  // Two triangles per face; the quads below are listed clockwise seen from outside.
  const int f[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                       {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  for (const auto& q : f) {
    m.triangles.push_back({q[0], q[2], q[1]});
    m.triangles.push_back({q[0], q[3], q[2]});
  }
  return m;
}

TriangleMesh ellipsoid_mesh(const Vec3& c, const Vec3& r, int n) {
  TriangleMesh m;
  const int rings = std::max(4, n / 2);
  const double pi = std::numbers::pi;
  m.vertices.push_back(c + Vec3(0, r.y, 0));
  for (int i = 1; i < rings; ++i) {
    const double phi = pi * i / rings;
    for (int j = 0; j < n; ++j) {
      const double th = 2 * pi * j / n;
      m.vertices.push_back(c + Vec3(r.x * std::sin(phi) * std::cos(th), r.y * std::cos(phi),
                                    -r.z * std::sin(phi) * std::sin(th)));
    }
  }
  m.vertices.push_back(c + Vec3(0, -r.y, 0));
  const int bottom = static_cast<int>(m.vertices.size()) - 1;
  auto ring = [&](int i, int j) { return 1 + (i - 1) * n + (j % n); };
  for (int j = 0; j < n; ++j) m.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < n; ++j) {
      m.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  for (int j = 0; j < n; ++j)
    m.triangles.push_back({bottom, ring(rings - 1, j + 1), ring(rings - 1, j)});
  return m;
}

TriangleMesh frustum_mesh(const Shape& s, int n) {
  TriangleMesh m;
  const Vec3 axis = s.p1 - s.p0;
  const double len = glm::length(axis);
  if (len <= 0) return m;
  const Vec3 w = axis / len;
  // Cross-section axes: the segment frame's x and z for a vertical frustum; in general the
  // frame axis least aligned with w, orthogonalised.
  Vec3 u = std::abs(w.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  u = glm::normalize(u - w * glm::dot(u, w));
  const Vec3 v = glm::cross(w, u);
  const double pi = std::numbers::pi;
  for (int e = 0; e < 2; ++e) {
    const Vec3 c = e ? s.p1 : s.p0;
    const glm::dvec2 r = e ? s.radius1 : s.radius0;
    for (int j = 0; j < n; ++j) {
      const double th = 2 * pi * j / n;
      m.vertices.push_back(c + u * (r.x * std::cos(th)) + v * (r.y * std::sin(th)));
    }
  }
  m.vertices.push_back(s.p0);
  m.vertices.push_back(s.p1);
  const int c0 = 2 * n, c1 = 2 * n + 1;
  // u, v, w is right-handed; angles increase counter-clockwise seen from +w.
  for (int j = 0; j < n; ++j) {
    const int a = j, b = (j + 1) % n;
    m.triangles.push_back({a, b, n + b});
    m.triangles.push_back({a, n + b, n + a});
    m.triangles.push_back({c0, b, a});
    m.triangles.push_back({c1, n + a, n + b});
  }
  return m;
}

}  // namespace

TriangleMesh tessellate(const Shape& shape, int resolution) {
  switch (shape.kind) {
    case ShapeKind::Box:
      return box_mesh(shape.center, shape.size);
    case ShapeKind::Ellipsoid:
      return ellipsoid_mesh(shape.center, shape.size, resolution);
    case ShapeKind::Frustum:
      return frustum_mesh(shape, resolution);
  }
  return {};
}

}  // namespace kinedyn
