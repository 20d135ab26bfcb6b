#pragma once
// Triangular tessellation of the smoothed surface (4.3, step 5), as a fixed layout built once
// per garment: which points to evaluate on which patch, and the small triangles joining them.
// Every coarse triangle is split into four sub-patches at its edge midpoints (Figure 4.4):
// corner sub-patches 0, 1, 2 at corners 0, 1, 2 and the middle one, 3.
//  Fan18 (default, 4.5): each sub-patch is a fan around its centre over its corners and the
//        midpoints of the three inner edges: 4 + 4 + 4 + 6 = 18 triangles per coarse
//        triangle (1,944 for the 108-triangle skirt), 2 chords per coarse edge.
//  Grid:  each sub-patch is a regular grid with `level` segments per edge: 4 level²
//        triangles per coarse triangle, 2 level chords per coarse edge.
// Points on coarse edges and particles are shared between neighbouring triangles, so the
// surface is one connected mesh whose indices never change.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/cloth/cloth_model.hpp"
#include "core/cloth/pn_triangle.hpp"

namespace kinedyn {

enum class TessellationScheme { Fan18, Grid };

struct TessellationOptions {
  TessellationScheme scheme = TessellationScheme::Fan18;
  int level = 2;  // Grid only: segments per sub-patch edge, 1..16
};

/// One output vertex: a particle, an edge's (controlled) midpoint, or a point of a patch.
struct SurfaceSample {
  enum class Kind : unsigned char { Particle, EdgeMidpoint, Patch };
  Kind kind = Kind::Patch;
  int index = -1;          // particle, edge, or owning face
  int face = -1;           // a face the point lies on (for the PN-only evaluation)
  int subpatch = -1;       // Patch: 0..3
  PnSparseWeights sub;     // weights in the sub-patch (proposed smoothing)
  PnSparseWeights coarse;  // weights in the face's coarse patch (PN-only smoothing)
};

struct TessellationLayout {
  TessellationOptions options;
  int triangles_per_face = 0;
  std::vector<SurfaceSample> samples;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  // The sample of each particle and of each coarse edge's midpoint (both schemes have one).
  std::vector<std::uint32_t> particle_sample, edge_sample;
  // Fan18 only (empty for Grid): per face, the samples of its seven interior points, which
  // the proposed smoothing evaluates straight from the sub-patch borders: the midpoints of
  // the inner edges M01→M12, M12→M20, M20→M01, then the centres of sub-patches 0..3.
  std::vector<std::array<std::uint32_t, 7>> fan_points;
};

/// Throws kinedyn::Error when the options are out of range.
TessellationLayout build_tessellation(const ClothModel& model, const TessellationOptions& options);

/// "fan18" or "grid"; false for anything else.
bool parse_tessellation_scheme(const std::string& name, TessellationScheme& out);

}  // namespace kinedyn
