#pragma once
// Edge length control (4.3.3, eqs. 4.5–4.6).  Where the PN border curve of an edge is shorter
// than the edge's rest length, the curve's midpoint p (normal n, both from the original
// patch) is moved to p' = p + h n (h > 0, eq. 4.5), and the two half curves are rebuilt as
// PN borders through p'; h is found from h0 = k (L - |pi - pj|) (eq. 4.6) by a root search
// kept inside a bracket like the dissertation's recursive bisection, but with Newton steps
// (the length's derivative in h is cheap, and the length is convex in h), so that the two
// halves together have the rest length again in about two length evaluations.  Longer curves
// are left alone (the dynamics constrains elongated edges, 4.4.3).
#include <vector>

#include "core/cloth/cloth_model.hpp"
#include "core/cloth/pn_triangle.hpp"

namespace kinedyn {

struct EdgeControlSettings {
  double k = 2.0;            // eq. 4.6's empirical factor
  double tolerance = 0.005;  // stop when |length - L| <= tolerance * L
  int max_iterations = 24;   // root-search steps (plus at most 8 doublings of the bracket)
};

struct EdgeControl {
  Vec3 base{0.0};      // p: the original curve's midpoint
  Vec3 midpoint{0.0};  // p' = p + h n
  Vec3 normal{0.0};    // n at the midpoint, unit
  double h = 0.0;
  double curve_length = 0.0;       // of the original border curve
  double controlled_length = 0.0;  // of the two rebuilt halves (= curve_length when not shortened)
  bool shortened = false;
};

/// Controls one edge between (pa, na) and (pb, nb) with rest length `rest`.
EdgeControl control_edge_length(const Vec3& pa, const Vec3& na, const Vec3& pb, const Vec3& nb,
                                double rest, const EdgeControlSettings& settings);
/// The same, into `out` (every field written): the smoothing's per-edge entry, without a
/// temporary to copy.
void control_edge_length(const Vec3& pa, const Vec3& na, const Vec3& pb, const Vec3& nb,
                         double rest, const EdgeControlSettings& settings, EdgeControl& out);

/// Every edge of `m` at positions `x` and particle normals `n`, into out[e] (sized to the
/// edge count): the same as control_edge_length per edge up to rounding, with the borders
/// measured four at a time before the shortened ones are searched.  Allocates nothing.
void control_edge_lengths(const ClothModel& m, const std::vector<Vec3>& x,
                          const std::vector<Vec3>& n, const EdgeControlSettings& settings,
                          std::vector<EdgeControl>& out);

/// The length of the two halves pa → p' → pb measured as polylines of `segments` chords
/// each: an independent check of the quadrature the control uses.
double polyline_controlled_length(const Vec3& pa, const Vec3& na, const Vec3& pb, const Vec3& nb,
                                  const EdgeControl& control, int segments);

}  // namespace kinedyn
