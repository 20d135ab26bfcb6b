#include "core/model/mass_properties.hpp"

namespace kinedyn {

MassProperties integrate_mass_properties(const TriangleMesh& mesh, double density) {
  // Volume integrals of 1, x, y, z, x², y², z², xy, yz, zx (Eberly's formulation of Mirtich).
  double in[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  auto sub = [](double w0, double w1, double w2, double& f1, double& f2, double& f3, double& g0,
                double& g1, double& g2) {
    const double t0 = w0 + w1;
    f1 = t0 + w2;
    const double t1 = w0 * w0;
    const double t2 = t1 + w1 * t0;
    f2 = t2 + w2 * f1;
    f3 = w0 * t1 + w1 * t2 + w2 * f2;
    g0 = f2 + w0 * (f1 + w0);
    g1 = f2 + w1 * (f1 + w1);
    g2 = f2 + w2 * (f1 + w2);
  };
  for (const auto& t : mesh.triangles) {
    const Vec3& p0 = mesh.vertices[t[0]];
    const Vec3& p1 = mesh.vertices[t[1]];
    const Vec3& p2 = mesh.vertices[t[2]];
    const Vec3 d = glm::cross(p1 - p0, p2 - p0);
    double f1x, f2x, f3x, g0x, g1x, g2x, f1y, f2y, f3y, g0y, g1y, g2y, f1z, f2z, f3z, g0z, g1z, g2z;
    sub(p0.x, p1.x, p2.x, f1x, f2x, f3x, g0x, g1x, g2x);
    sub(p0.y, p1.y, p2.y, f1y, f2y, f3y, g0y, g1y, g2y);
    sub(p0.z, p1.z, p2.z, f1z, f2z, f3z, g0z, g1z, g2z);
    in[0] += d.x * f1x;
    in[1] += d.x * f2x;
    in[2] += d.y * f2y;
    in[3] += d.z * f2z;
    in[4] += d.x * f3x;
    in[5] += d.y * f3y;
    in[6] += d.z * f3z;
    in[7] += d.x * (p0.y * g0x + p1.y * g1x + p2.y * g2x);
    in[8] += d.y * (p0.z * g0y + p1.z * g1y + p2.z * g2y);
    in[9] += d.z * (p0.x * g0z + p1.x * g1z + p2.x * g2z);
  }
  const double scale[10] = {1.0 / 6,  1.0 / 24, 1.0 / 24,  1.0 / 24,  1.0 / 60,
                            1.0 / 60, 1.0 / 60, 1.0 / 120, 1.0 / 120, 1.0 / 120};
  for (int i = 0; i < 10; ++i) in[i] *= scale[i] * density;

  MassProperties mp;
  mp.mass = in[0];
  if (mp.mass == 0.0) return mp;
  const Vec3 c(in[1] / mp.mass, in[2] / mp.mass, in[3] / mp.mass);
  mp.com = c;
  const double m = mp.mass;
  at(mp.inertia, 0, 0) = in[5] + in[6] - m * (c.y * c.y + c.z * c.z);
  at(mp.inertia, 1, 1) = in[4] + in[6] - m * (c.z * c.z + c.x * c.x);
  at(mp.inertia, 2, 2) = in[4] + in[5] - m * (c.x * c.x + c.y * c.y);
  at(mp.inertia, 0, 1) = at(mp.inertia, 1, 0) = -(in[7] - m * c.x * c.y);
  at(mp.inertia, 1, 2) = at(mp.inertia, 2, 1) = -(in[8] - m * c.y * c.z);
  at(mp.inertia, 0, 2) = at(mp.inertia, 2, 0) = -(in[9] - m * c.z * c.x);
  return mp;
}

namespace {
// Inertia of a point mass m at offset r from the reference point: m (|r|² I - r rᵀ).
Mat3 parallel_axis(double m, const Vec3& r) {
  Mat3 out = Mat3(glm::dot(r, r)) - glm::outerProduct(r, r);
  return out * m;
}
}  // namespace

MassProperties combine(const MassProperties& a, const MassProperties& b) {
  MassProperties out;
  out.mass = a.mass + b.mass;
  if (out.mass <= 0.0) return out;
  out.com = (a.com * a.mass + b.com * b.mass) / out.mass;
  out.inertia = a.inertia + parallel_axis(a.mass, a.com - out.com) + b.inertia +
                parallel_axis(b.mass, b.com - out.com);
  return out;
}

MassProperties point_mass(double mass, const Vec3& p) {
  MassProperties out;
  out.mass = mass;
  out.com = p;
  return out;
}

}  // namespace kinedyn
