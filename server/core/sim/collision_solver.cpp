#include "core/sim/collision_solver.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "core/sim/capsule_distance.hpp"

namespace kinedyn {

namespace {

// nᵀWn below this (1/kg) means no body can move along the normal at that point: 1e-9 1/kg is
// an effective mass of 10⁶ t, far beyond any figure.
constexpr double kImmovable = 1e-9;

Eigen::Vector3d relative_velocity(const ContactRow& r, std::span<Eigen::VectorXd> v) {
  Eigen::Vector3d u;
  u.noalias() = r.Jt_a.transpose() * v[r.velocity_a];
  if (r.velocity_b >= 0) u.noalias() -= r.Jt_b.transpose() * v[r.velocity_b];
  return u;
}

void apply(const ContactRow& r, const Eigen::Vector3d& P, std::span<Eigen::VectorXd> v) {
  v[r.velocity_a].noalias() += r.K_a * P;
  if (r.velocity_b >= 0) v[r.velocity_b].noalias() -= r.K_b * P;
}

Eigen::Vector3d to_eigen(const Vec3& x) { return Eigen::Vector3d(x.x, x.y, x.z); }

void prepare_row(const Contact& c, ContactRow& r, std::span<Eigen::VectorXd> v) {
  r.W.noalias() = r.Jt_a.transpose() * r.K_a;
  if (r.velocity_b >= 0) r.W.noalias() += r.Jt_b.transpose() * r.K_b;
  r.W = 0.5 * (r.W + r.W.transpose()).eval();  // symmetric up to rounding; make it exactly so
  r.n = to_eigen(c.normal);
  r.w_normal = r.n.dot(r.W * r.n);
  r.impulse.setZero();
  r.active = r.w_normal > kImmovable && std::isfinite(r.w_normal);
  const double un = r.n.dot(relative_velocity(r, v));
  r.target = -r.restitution * std::min(un, 0.0);
  r.block = false;
  if (r.active && r.friction > 0.0) {
    const double det = r.W.determinant(), tr = r.W.trace();
    r.block = det > 1e-12 * tr * tr * tr;
    if (r.block) r.W_inverse = r.W.inverse();
  }
}

// The frictionless step, and the fallback when W is singular along a tangent.
Eigen::Vector3d normal_step(const ContactRow& r, const Eigen::Vector3d& u) {
  const double lambda = std::max(0.0, r.n.dot(r.impulse) + (r.target - r.n.dot(u)) / r.w_normal);
  return lambda * r.n;
}

// The 3-vector step with Coulomb friction: stick if the cone allows it, else slide on its edge.
Eigen::Vector3d friction_step(const ContactRow& r, const Eigen::Vector3d& u) {
  const Eigen::Vector3d stick = r.impulse + r.W_inverse * (r.target * r.n - u);
  const double pn = r.n.dot(stick);
  const Eigen::Vector3d pt = stick - pn * r.n;
  const double ptn = pt.norm();
  if (pn >= 0.0 && ptn <= r.friction * pn) return stick;
  if (ptn <= 0.0) return normal_step(r, u);
  const Eigen::Vector3d edge = r.n + r.friction * (pt / ptn);
  const double denom = r.n.dot(r.W * edge);
  // denom > 0 unless friction is huge against a very anisotropic W; then slide frictionless.
  if (!(denom > kImmovable)) return normal_step(r, u);
  const double lambda = std::max(0.0, (r.target - r.n.dot(u) + r.n.dot(r.W * r.impulse)) / denom);
  return lambda * edge;
}

}  // namespace

namespace {

// The sweeps over contacts index(0), …, index(count − 1).
template <class Index>
void sweep_contacts(std::span<Contact> contacts, std::span<ContactRow> rows,
                    std::span<Eigen::VectorXd> velocities, int iterations, size_t count,
                    Index index) {
  for (size_t u = 0; u < count; ++u) {
    const size_t i = index(u);
    prepare_row(contacts[i], rows[i], velocities);
    contacts[i].normal_velocity = rows[i].n.dot(relative_velocity(rows[i], velocities));
  }
  for (int it = 0; it < iterations; ++it) {
    bool changed = false;
    for (size_t u = 0; u < count; ++u) {
      ContactRow& r = rows[index(u)];
      if (!r.active) continue;
      const Eigen::Vector3d v = relative_velocity(r, velocities);
      const Eigen::Vector3d P = r.block ? friction_step(r, v) : normal_step(r, v);
      const Eigen::Vector3d dP = P - r.impulse;
      r.impulse = P;
      if (dP[0] != 0.0 || dP[1] != 0.0 || dP[2] != 0.0) apply(r, dP, velocities), changed = true;
    }
    // Nothing changed (every impulse and velocity is as before the sweep): the next sweep
    // would compute the same steps from the same values, and so would every one after it.
    if (!changed) break;
  }
  for (size_t u = 0; u < count; ++u) {
    const size_t i = index(u);
    const ContactRow& r = rows[i];
    contacts[i].normal_impulse = r.n.dot(r.impulse);
    contacts[i].impulse = Vec3(r.impulse[0], r.impulse[1], r.impulse[2]);
  }
}

}  // namespace

void solve_contacts(std::span<Contact> contacts, std::span<ContactRow> rows,
                    std::span<Eigen::VectorXd> velocities, int iterations) {
  const size_t count = std::min(contacts.size(), rows.size());
  sweep_contacts(contacts, rows, velocities, iterations, count, [](size_t u) { return u; });
}

void solve_contact_set(std::span<Contact> contacts, std::span<ContactRow> rows,
                       std::span<Eigen::VectorXd> velocities, int iterations,
                       std::span<const int> order) {
  sweep_contacts(contacts, rows, velocities, iterations, order.size(),
                 [&](size_t u) { return static_cast<size_t>(order[u]); });
}

}  // namespace kinedyn
