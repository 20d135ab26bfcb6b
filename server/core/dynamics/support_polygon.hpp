#pragma once
// The support area of 2.3.3: the convex hull of the foot contact vertices touching the ground
// (ref. [29]), in the ground plane, and the closest point of it to a given point — the minimum
// moment point (MMP) when that point is the ZMP.
//
// Ground-plane points are glm::dvec2(x, z).  Hulls run counter-clockwise in that (x, z) plane:
// cross(b − a, c − b) > 0 with cross(u, v) = u.x v.y − u.y v.x (seen from below, since x × z
// points down; the orientation only matters for the inside test).
#include <span>

#include "core/dynamics/dynamics_workspace.hpp"

namespace kinedyn {

/// Andrew's monotone chain.  Writes into `hull` the indices (into `points`) of the hull's
/// vertices in order and returns their number: 0 without points, 1 when all points coincide,
/// 2 when they are collinear (the two extremes), else >= 3.  Collinear and duplicate points are
/// dropped.  `order` needs points.size() entries and `hull` 2 * points.size() + 1 (scratch).
int convex_hull(std::span<const glm::dvec2> points, std::span<int> order, std::span<int> hull);

struct PolygonPoint {
  glm::dvec2 point{0.0};
  bool inside = false;  // p is inside or on the boundary: point == p
  int edge_begin = -1;  // the polygon vertices (positions in the vertex list) of the edge the
  int edge_end = -1;    // point lies on; equal when it is a vertex; -1 when inside
  double distance = 0.0;
};

/// Closest point to p of a convex polygon given by its vertices in hull order (1 vertex: a
/// point, 2: a segment).  Throws kinedyn::Error for an empty polygon.
PolygonPoint closest_point_in_polygon(std::span<const glm::dvec2> polygon, glm::dvec2 p);

struct SupportPolygon {
  int count = 0;                         // hull vertices (0: nothing touches the ground)
  std::span<const glm::dvec2> vertices;  // views into the workspace, valid until the next call
  std::span<const int> sole_vertex;      // Model::sole index of each hull vertex
  int contact_count = 0;                 // sole vertices touching the ground
};

/// Sole vertices (Model::sole) whose world height is <= contact_height are touching; their
/// ground points and hull go to ws.contact_points / ws.contact_vertex / ws.hull_*.  Needs
/// ws.kin positions (any FK pass).  contact_height must be finite.
SupportPolygon support_polygon(const Model& model, double contact_height, DynamicsWorkspace& ws);

/// Scratch and result of sole_footprint (sized once from a Model).
struct SoleFootprint {
  explicit SoleFootprint(const Model& model);
  std::vector<glm::dvec2> points, vertices;  // ground projections; the hull, in hull order
  std::vector<int> order, hull;
  int count = 0;  // hull vertices (0: no sole vertex on the given segments)
  std::span<const glm::dvec2> polygon() const { return {vertices.data(), std::size_t(count)}; }
};

/// The support area a figure tipping on the edge of its soles comes down on (2.3.3): the convex
/// hull of the ground projections of every sole vertex of the segments marked in `segment`
/// (the supporting feet and their toes), touching or not.  While a sole is tilted onto its edge
/// the touching polygon is that edge, and a ZMP anywhere off it is "outside": judged against
/// the edge, the balance control would hold the ZMP on the edge (a figure balanced on its
/// heels), where judged against the footprint it lets the sole come back down.  Needs kin
/// positions.  Allocates nothing.
void sole_footprint(const Model& model, const Kinematics& kin,
                    std::span<const unsigned char> segment, SoleFootprint& out);

}  // namespace kinedyn
