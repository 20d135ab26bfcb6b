#pragma once
// The compact layout of garment vertices in frames (frames.proto, GarmentFrame,
// CLOTH_ENCODING_QUANTIZED): positions as uint16 in the tick's bounding box, normals as two
// int8 of the octahedral encoding.  8 bytes a vertex instead of 24.  Pure functions, no
// protobuf; little-endian on every host.
#include <cstdint>
#include <vector>

#include "core/math/types.hpp"

namespace kinedyn::net {

/// The axis-aligned bounding box of `points` (both 0 when empty).
void bounding_box(const std::vector<Vec3>& points, Vec3& lo, Vec3& hi);

/// Writes 6 bytes per point at `out`: x, y, z as uint16 steps of (hi − lo) / 65535 from lo,
/// rounded (so within (hi − lo) / 131070 per axis); an axis of zero extent writes 0.
void write_box_quantized(const std::vector<Vec3>& points, const Vec3& lo, const Vec3& hi,
                         unsigned char* out);

/// The octahedral encoding of a unit vector on 2 × int8 (see frames.proto); within 1°.
void oct_encode(const Vec3& n, std::int8_t& u, std::int8_t& v);
Vec3 oct_decode(std::int8_t u, std::int8_t v);

/// Writes 2 bytes per normal at `out`.
void write_oct_normals(const std::vector<Vec3>& normals, unsigned char* out);

}  // namespace kinedyn::net
