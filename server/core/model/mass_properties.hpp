#pragma once
// Mass, centre of mass and inertia tensor of a closed triangle mesh of uniform density, by the
// divergence theorem over its faces (Mirtich 1996; the dissertation's "integral calculation"
// of segment properties from their polygonal geometry, ref. [26]).
#include <array>
#include <vector>

#include "core/math/types.hpp"

namespace kinedyn {

struct MassProperties {
  double mass = 0.0;
  Vec3 com{0.0};      // centre of mass, in the frame of the geometry
  Mat3 inertia{0.0};  // about the centre of mass, same frame
};

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise seen from outside
};

/// Mass properties of a closed, outward-oriented mesh with the given density (kg/m³).
/// A negative volume (inward faces) is reported as such: the caller checks mass > 0.
MassProperties integrate_mass_properties(const TriangleMesh& mesh, double density);

/// Sum of two bodies' properties, both expressed in the same frame (parallel-axis theorem).
MassProperties combine(const MassProperties& a, const MassProperties& b);

/// Properties of a point mass added at p (a load held in a hand, for instance).
MassProperties point_mass(double mass, const Vec3& p);

}  // namespace kinedyn
