#pragma once
// Provot's (1995) constraint on elongated edges (4.4.3): an edge longer than
// (1 + max_stretch) times its rest length is shortened to that length by moving its two
// particles along it, shared by inverse mass (an attached particle does not move).
// Shortened edges are left alone: the surface's edge length control (4.3.3) handles them.
#include <vector>

#include "core/cloth/cloth_model.hpp"

namespace kinedyn {

/// The edges the constraint can move (at least one free end), in the model's order, with
/// their length limits (1 + max_stretch) L and its square: a pass then reads two indices and
/// two numbers per edge.  Built once per garment (ClothWorkspace holds one, with the
/// capacity reserved, so rebuilding it for another max_stretch does not allocate).
struct StretchLimits {
  struct Edge {
    int a = -1, b = -1;
    double limit = 0.0, limit2 = 0.0;
    double share_a = 0.0, share_b = 0.0;  // each end's part of a correction, by inverse mass
  };
  double max_stretch = -1.0;  // what `edges` was built for (-1: not built)
  std::vector<Edge> edges;
};
void build_stretch_limits(const ClothModel& model, double max_stretch, StretchLimits& out);

/// Applies `iterations` Gauss–Seidel passes over the edges of `limits`.  A corrected edge
/// also loses the rate at which its ends separate (shared by inverse mass), so that it does
/// not keep pulling against the limit; this leaves a cloth hanging at the limit at rest,
/// whichever integrator produced the velocities.  Returns the number of corrections.
int constrain_elongated_edges(const ClothModel& model, const StretchLimits& limits, int iterations,
                              std::vector<Vec3>& x, std::vector<Vec3>& v);

/// The same, building the limits first (allocates: for tests and one-off use).  A corrected edge
/// also loses the rate at which its ends separate (shared by inverse mass), so that it does not
/// keep pulling against the limit; this leaves a cloth hanging at the limit at rest, whichever
int constrain_elongated_edges(const ClothModel& model, double max_stretch, int iterations,
                              std::vector<Vec3>& x, std::vector<Vec3>& v);

/// The largest edge length / rest length.
double max_edge_stretch(const ClothModel& model, const std::vector<Vec3>& x);

}  // namespace kinedyn
