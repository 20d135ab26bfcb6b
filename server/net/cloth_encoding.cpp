#include "net/cloth_encoding.hpp"

#include <algorithm>
#include <cmath>

namespace kinedyn::net {

namespace {

double sign_of(double x) { return x < 0.0 ? -1.0 : 1.0; }  // sign 0 = +1, as the decoder's

// Rounds half away from zero, as std::round, by truncation (one instruction; std::round is a
// library call on the baseline x86-64 target, and this runs for every vertex of every garment).
int round_to_int(double x) { return static_cast<int>(x + (x < 0.0 ? -0.5 : 0.5)); }

std::int8_t snorm8(double x) {
  return static_cast<std::int8_t>(round_to_int(std::clamp(x, -1.0, 1.0) * 127.0));
}

}  // namespace

void bounding_box(const std::vector<Vec3>& points, Vec3& lo, Vec3& hi) {
  if (points.empty()) {
    lo = hi = Vec3(0.0);
    return;
  }
  lo = hi = points[0];
  for (const Vec3& p : points) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
}

void write_box_quantized(const std::vector<Vec3>& points, const Vec3& lo, const Vec3& hi,
                         unsigned char* out) {
  double scale[3];
  for (int k = 0; k < 3; ++k) {
    const double extent = hi[k] - lo[k];
    scale[k] = extent > 0.0 ? 65535.0 / extent : 0.0;
  }
  for (const Vec3& p : points) {
    for (int k = 0; k < 3; ++k) {
      // Inside the box by construction; the clamp only guards the last step's rounding.
      const int q = std::clamp(round_to_int((p[k] - lo[k]) * scale[k]), 0, 65535);
      const auto w = static_cast<std::uint16_t>(q);
      out[0] = static_cast<unsigned char>(w);
      out[1] = static_cast<unsigned char>(w >> 8);
      out += 2;
    }
  }
}

void oct_encode(const Vec3& n, std::int8_t& u, std::int8_t& v) {
  const double l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  const double inv = l1 > 0.0 ? 1.0 / l1 : 0.0;
  double a = n.x * inv;
  double b = n.y * inv;
  if (n.z < 0.0) {
    // The lower hemisphere folded over the octahedron's edges onto the square's corners.
    const double fa = (1.0 - std::abs(b)) * sign_of(a);
    const double fb = (1.0 - std::abs(a)) * sign_of(b);
    a = fa;
    b = fb;
  }
  u = snorm8(a);
  v = snorm8(b);
}

Vec3 oct_decode(std::int8_t qu, std::int8_t qv) {
  double a = qu / 127.0, b = qv / 127.0;
  const double z = 1.0 - std::abs(a) - std::abs(b);
  if (z < 0.0) {
    const double fa = (1.0 - std::abs(b)) * sign_of(a);
    const double fb = (1.0 - std::abs(a)) * sign_of(b);
    a = fa;
    b = fb;
  }
  return glm::normalize(Vec3(a, b, z));
}

void write_oct_normals(const std::vector<Vec3>& normals, unsigned char* out) {
  for (const Vec3& n : normals) {
    std::int8_t u, v;
    oct_encode(n, u, v);
    out[0] = static_cast<unsigned char>(u);
    out[1] = static_cast<unsigned char>(v);
    out += 2;
  }
}

}  // namespace kinedyn::net
