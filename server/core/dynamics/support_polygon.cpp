#include "core/dynamics/support_polygon.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/common/error.hpp"

namespace kinedyn {

namespace {

// Twice the signed area of (a, b, c); > 0 for a counter-clockwise turn.
inline double turn(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// Points closer than this (m) are one point; turns smaller than this (m²) are straight.
constexpr double kSamePoint = 1e-12;
constexpr double kStraight = 1e-14;

glm::dvec2 closest_on_segment(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& p,
                              double& t) {
  const glm::dvec2 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  t = len2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

}  // namespace

int convex_hull(std::span<const glm::dvec2> points, std::span<int> order, std::span<int> hull) {
  const int n = static_cast<int>(points.size());
  if (static_cast<int>(order.size()) < n || static_cast<int>(hull.size()) < 2 * n + 1)
    throw Error("convex_hull: scratch spans are too small");
  if (n == 0) return 0;
  for (int i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.begin() + n, [&](int a, int b) {
    return points[a].x < points[b].x || (points[a].x == points[b].x && points[a].y < points[b].y);
  });
  // Lower then upper chain; a point that does not turn left is dropped (collinear included).
  int k = 0;
  for (int i = 0; i < n; ++i) {
    while (k >= 2 && turn(points[hull[k - 2]], points[hull[k - 1]], points[order[i]]) <= kStraight)
      --k;
    hull[k++] = order[i];
  }
  for (int i = n - 2, lower = k + 1; i >= 0; --i) {
    while (k >= lower &&
           turn(points[hull[k - 2]], points[hull[k - 1]], points[order[i]]) <= kStraight)
      --k;
    hull[k++] = order[i];
  }
  int count = std::max(1, k - 1);  // the last point repeats the first
  // Coincident points leave two equal vertices; collinear ones the two extremes.
  if (count == 2 && glm::length(points[hull[0]] - points[hull[1]]) <= kSamePoint) count = 1;
  return count;
}

PolygonPoint closest_point_in_polygon(std::span<const glm::dvec2> poly, glm::dvec2 p) {
  const int n = static_cast<int>(poly.size());
  if (n == 0) throw Error("closest_point_in_polygon: empty polygon (no support)");
  PolygonPoint out;
  if (n >= 3) {
    bool inside = true;
    for (int i = 0; i < n && inside; ++i) {
      const glm::dvec2& a = poly[i];
      const glm::dvec2& b = poly[(i + 1) % n];
      // Allow a rounding-sized margin so that points on an edge count as inside.
      inside = turn(a, b, p) >= -kStraight * std::max(1.0, glm::length(b - a));
    }
    if (inside) {
      out.point = p;
      out.inside = true;
      return out;
    }
  }
  double best = 1e300;
  const int edges = n == 1 ? 1 : (n == 2 ? 1 : n);
  for (int i = 0; i < edges; ++i) {
    const int j = n == 1 ? 0 : (i + 1) % n;
    double t = 0.0;
    const glm::dvec2 c = closest_on_segment(poly[i], poly[j], p, t);
    const double d = glm::length(p - c);
    if (d < best) {
      best = d;
      out.point = c;
      out.edge_begin = t >= 1.0 ? j : i;
      out.edge_end = t <= 0.0 ? i : j;
    }
  }
  out.distance = best;
  if (best <= kSamePoint) {  // on the point or segment itself
    out.point = p;
    out.inside = true;
    out.edge_begin = out.edge_end = -1;
    out.distance = 0.0;
  }
  return out;
}

SupportPolygon support_polygon(const Model& model, double contact_height, DynamicsWorkspace& ws) {
  if (!is_finite(contact_height)) throw Error("support polygon: contact height must be finite");
  int m = 0;
  for (int v = 0; v < static_cast<int>(model.sole.size()); ++v) {
    const SoleVertex& sv = model.sole[v];
    const Vec3 p = world_point(ws.kin, sv.segment, sv.point);
    if (p.y <= contact_height) {
      ws.contact_points[m] = glm::dvec2(p.x, p.z);
      ws.contact_vertex[m] = v;
      ++m;
    }
  }
  const std::span<const glm::dvec2> pts(ws.contact_points.data(), m);
  const int count = convex_hull(pts, ws.hull_order, ws.hull_index);
  for (int i = 0; i < count; ++i) {
    ws.hull_points[i] = pts[ws.hull_index[i]];
    ws.hull_sole_vertex[i] = ws.contact_vertex[ws.hull_index[i]];
  }
  SupportPolygon out;
  out.count = count;
  out.contact_count = m;
  out.vertices = std::span<const glm::dvec2>(ws.hull_points.data(), count);
  out.sole_vertex = std::span<const int>(ws.hull_sole_vertex.data(), count);
  return out;
}

SoleFootprint::SoleFootprint(const Model& model)
    : points(model.sole.size()),
      vertices(model.sole.size()),
      order(model.sole.size()),
      hull(2 * model.sole.size() + 1) {}

void sole_footprint(const Model& model, const Kinematics& kin,
                    std::span<const unsigned char> segment, SoleFootprint& out) {
  if (out.points.size() < model.sole.size() ||
      segment.size() < static_cast<std::size_t>(model.segment_count()))
    throw Error("sole footprint: workspace or segment mask too small for the model");
  int m = 0;
  for (const SoleVertex& sv : model.sole) {
    if (!segment[sv.segment]) continue;
    const Vec3 p = world_point(kin, sv.segment, sv.point);
    out.points[m++] = glm::dvec2(p.x, p.z);
  }
  const std::span<const glm::dvec2> pts(out.points.data(), m);
  out.count = convex_hull(pts, out.order, out.hull);
  for (int i = 0; i < out.count; ++i) out.vertices[i] = pts[out.hull[i]];
}

}  // namespace kinedyn
