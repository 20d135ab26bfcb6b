#pragma once
// Geometric smoothing of the coarse cloth (4.3): particle normals, then the PN-triangle
// surface, deformed by particle normal control (4.3.2) and edge length control (4.3.3), and
// tessellated.  The PN-only mode (plain averaged normals, one patch per triangle, no control)
// is the comparison of Figure 4.8 (b) and Table 4.1.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/cloth/edge_length_control.hpp"
#include "core/cloth/tessellation.hpp"

namespace kinedyn {

enum class SmoothingMode { Proposed, PnOnly };

struct SmoothingSettings {
  SmoothingMode mode = SmoothingMode::Proposed;
  EdgeControlSettings edge;
};

const char* smoothing_mode_name(SmoothingMode mode);
/// "proposed" or "pn"; false for anything else.
bool parse_smoothing_mode(const std::string& name, SmoothingMode& out);

/// Per-frame scratch of the smoothing, also what Figure 4.8 (d) visualises: the original and
/// the controlled particle normals, and each edge's control.
struct SmoothingWorkspace {
  explicit SmoothingWorkspace(const ClothModel& model);
  std::vector<Vec3> face_normal;
  std::vector<Vec3> average_normal;     // Gouraud / PN-only normals
  std::vector<Vec3> controlled_normal;  // eq. 4.3 (proposed)
  std::vector<Vec3> edge_force;         // eq. 4.1 per edge, on its v[0]
  std::vector<EdgeControl> edge;        // per coarse edge (proposed)
  // The borders of the sub-patches, each built once: per coarse edge its two halves
  // (v[0] → midpoint, midpoint → v[1]), per face its three inner edges (M01 → M12,
  // M12 → M20, M20 → M01).
  std::vector<std::array<PnCurve, 2>> half;
  std::vector<std::array<PnCurve, 3>> inner;
  std::vector<std::array<PnPatch, 4>> sub;  // per face: the four rebuilt sub-patches
  std::vector<PnPatch> coarse;              // per face: the single patch (PN-only)
  // Fan18 needs of each half border only the sum of its two inner control points and its
  // mid-edge normal (see fan18_points): per coarse edge, its two halves.
  std::vector<std::array<PnBorderSums, 2>> half_sums;
};

/// The tessellated surface: positions and normals every frame; the triangles change only
/// when topology_version does (never for a garment so far).
struct ClothSurface {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::uint64_t topology_version = 0;
};

ClothSurface make_surface(const TessellationLayout& layout);

/// The proposed smoothing's four sub-patches per face (ws.sub, with their borders ws.half and
/// ws.inner) from the corners and the controlled edges ws.edge, with particle normals `n`.
/// smooth_cloth builds them for layouts with generic patch points (Grid); Fan18 evaluates
/// its points from the borders directly, and this is its reference.
void build_subpatches(const ClothModel& model, const std::vector<Vec3>& x,
                      const std::vector<Vec3>& n, SmoothingWorkspace& ws);

/// Smooths the coarse positions `x` into `surface`.  Allocates nothing.
void smooth_cloth(const ClothModel& model, const TessellationLayout& layout,
                  const SmoothingSettings& settings, const std::vector<Vec3>& x,
                  SmoothingWorkspace& ws, ClothSurface& surface);

}  // namespace kinedyn
