#include "core/sim/collision_inverse_inertia.hpp"

#include <cmath>
#include <string>

#include "core/common/error.hpp"
#include "core/dynamics/mass_matrix.hpp"
#include "core/sim/point_jacobian.hpp"

namespace kinedyn {

void SupportingSegments::add(int s) {
  if (count >= kMax)
    throw Error("supporting segments: at most " + std::to_string(kMax) + " may be given");
  segment[count++] = s;
}

bool SupportingSegments::contains(int s) const {
  for (int i = 0; i < count; ++i)
    if (segment[i] == s) return true;
  return false;
}

void check_support(const Model& model, const SupportingSegments& support) {
  if (support.count < 0 || support.count > SupportingSegments::kMax)
    throw Error("supporting segments: count " + std::to_string(support.count) + " outside [0, " +
                std::to_string(SupportingSegments::kMax) + "]");
  for (int i = 0; i < support.count; ++i) {
    const int s = support.segment[i];
    if (s < 0 || s >= model.segment_count())
      throw Error("supporting segment index " + std::to_string(s) +
                  " is out of range (the model has " + std::to_string(model.segment_count()) +
                  " segments)");
    for (int j = 0; j < i; ++j)
      if (support.segment[j] == s)
        throw Error("supporting segment '" + model.segments[s].name + "' is given twice");
  }
}

InverseInertia::InverseInertia(const Model& m)
    : model(&m),
      coordinate_count(kRootDofs + m.dof_count()),
      dynamics(m),
      factor(m),
      G(Eigen::MatrixXd::Zero(kMaxRows, kRootDofs + m.dof_count())),
      Y(Eigen::MatrixXd::Zero(kRootDofs + m.dof_count(), kMaxRows)),
      A_pinv(kMaxRows, kMaxRows),
      eigen(kMaxRows),
      jacobian(3, kRootDofs + m.dof_count()),
      generalized_impulse(kRootDofs + m.dof_count()),
      velocity_change(kRootDofs + m.dof_count()),
      velocity(kRootDofs + m.dof_count()),
      rigid_momentum(kRootDofs + m.dof_count()),
      tip_correction(kRootDofs + m.dof_count()),
      impeded(kRootDofs + m.dof_count(), kRootDofs + m.dof_count()) {}

namespace {

// The world point whose velocity a supporting segment's constraint rows hold at zero: the mean
// of its sole vertices (where the ground touches), else its origin.
Vec3 support_point_of(const Model& model, const Kinematics& kin, int segment) {
  Vec3 sum(0.0);
  int n = 0;
  for (const SoleVertex& v : model.sole)
    if (v.segment == segment) sum += world_point(kin, segment, v.point), ++n;
  return n > 0 ? sum / static_cast<double>(n) : kin.origin[segment];
}

}  // namespace

namespace {

void check_inputs(const Model& model, const SupportingSegments& support, const InverseInertia& ws,
                  const Bracing& bracing) {
  if (!(bracing.joints >= 0.0) || !std::isfinite(bracing.joints))
    throw Error("inverse inertia: joint_impedance " + std::to_string(bracing.joints) +
                " must be finite and >= 0");
  if (!(bracing.chain >= 0.0) || !std::isfinite(bracing.chain))
    throw Error("inverse inertia: chain impedance " + std::to_string(bracing.chain) +
                " must be finite and >= 0");
  if (bracing.chain_segment < -1 || bracing.chain_segment >= model.segment_count())
    throw Error("inverse inertia: chain segment " + std::to_string(bracing.chain_segment) +
                " is out of range (the model has " + std::to_string(model.segment_count()) +
                " segments)");
  if (ws.coordinate_count != kRootDofs + model.dof_count() ||
      ws.dynamics.segment_count != model.segment_count())
    throw Error("inverse inertia workspace was built for a model with " +
                std::to_string(ws.coordinate_count - kRootDofs) + " DOFs; model '" + model.name +
                "' has " + std::to_string(model.dof_count()));
  check_support(model, support);
}

// The factorization of ws.dynamics.H (H of the state) and the support constraint, with `kin`
// the state's forward kinematics.
bool factorize_and_constrain(const Model& model, const Kinematics& kin,
                             const SupportingSegments& support, InverseInertia& ws,
                             const Bracing& bracing) {
  const Eigen::MatrixXd& H = ws.dynamics.H;
  bool positive = false;
  const bool chain = bracing.chain > 0.0 && bracing.chain_segment > 0;
  if (bracing.joints > 0.0 || chain) {
    ws.impeded = H;
    for (int j = kRootDofs; j < ws.coordinate_count; ++j) ws.impeded(j, j) *= 1.0 + bracing.joints;
    // The chain's joints: each segment's own joint, up to (not including) the root.
    if (chain)
      for (int s = bracing.chain_segment; s > 0; s = model.segments[s].parent) {
        const Segment& seg = model.segments[s];
        for (int d = seg.first_dof; d < seg.first_dof + seg.dof_count; ++d)
          ws.impeded(kRootDofs + d, kRootDofs + d) =
              H(kRootDofs + d, kRootDofs + d) * (1.0 + bracing.joints + bracing.chain);
      }
    positive = ws.factor.factorize(ws.impeded);
  } else {
    positive = ws.factor.factorize(H);
  }
  ws.support = support;
  ws.constraint_rows = 0;
  ws.constraint_rank = 0;
  ws.ready = positive;
  if (!positive) return false;
  const int r = 6 * support.count;
  ws.constraint_rows = r;
  if (r == 0) return true;
  for (int i = 0; i < support.count; ++i) {
    const int s = support.segment[i];
    ws.support_point[i] = support_point_of(model, kin, s);
    segment_jacobian(model, kin, s, ws.support_point[i], ws.G.middleRows(6 * i, 6));
  }
  auto Yr = ws.Y.leftCols(r);
  Yr = ws.G.topRows(r).transpose();
  for (int c = 0; c < r; ++c) ws.factor.solve_in_place(Yr.col(c));
  InverseInertia::Small A(r, r);
  A.noalias() = ws.G.topRows(r) * Yr;
  ws.small_cholesky.compute(A);
  if (ws.small_cholesky.info() == Eigen::Success) {
    const auto pivots = ws.small_cholesky.matrixLLT().diagonal().cwiseAbs2();
    if (pivots.minCoeff() > 1e-10 * pivots.maxCoeff()) {
      ws.A_pinv.setIdentity(r, r);
      ws.small_cholesky.solveInPlace(ws.A_pinv);
      ws.constraint_rank = r;
      return true;
    }
  }
  ws.eigen.compute(A);
  const auto& lambda = ws.eigen.eigenvalues();  // ascending
  const auto& V = ws.eigen.eigenvectors();
  const double cutoff = 1e-10 * lambda[r - 1];
  ws.A_pinv.setZero(r, r);
  for (int k = 0; k < r; ++k) {
    if (!(lambda[k] > cutoff)) continue;
    ws.A_pinv.noalias() += (V.col(k) / lambda[k]) * V.col(k).transpose();
    ++ws.constraint_rank;
  }
  return true;
}

}  // namespace

bool prepare_inverse_inertia(const Model& model, const BodyState& state, const BodyLoads* loads,
                             const SupportingSegments& support, InverseInertia& ws,
                             double joint_impedance) {
  Bracing b;
  b.joints = joint_impedance;
  return prepare_inverse_inertia(model, state, loads, support, ws, b);
}

bool prepare_inverse_inertia(const Model& model, const BodyState& state, const BodyLoads* loads,
                             const SupportingSegments& support, InverseInertia& ws,
                             const Bracing& bracing) {
  check_inputs(model, support, ws, bracing);
  ws.ready = false;
  mass_matrix(model, state, loads, Base::Floating, ws.dynamics);
  return factorize_and_constrain(model, ws.dynamics.kin, support, ws, bracing);
}

bool prepare_inverse_inertia_given_mass_matrix(const Model& model, const Kinematics& kin,
                                               const SupportingSegments& support,
                                               InverseInertia& ws, const Bracing& bracing) {
  check_inputs(model, support, ws, bracing);
  ws.ready = false;
  if (ws.dynamics.H.rows() != ws.coordinate_count || ws.dynamics.H.cols() != ws.coordinate_count)
    throw Error("inverse inertia: the given mass matrix is " +
                std::to_string(ws.dynamics.H.rows()) + "x" + std::to_string(ws.dynamics.H.cols()) +
                ", expected " + std::to_string(ws.coordinate_count) + " square");
  if (static_cast<int>(kin.origin.size()) != model.segment_count())
    throw Error("inverse inertia: kinematics do not fit model '" + model.name + "'");
  return factorize_and_constrain(model, kin, support, ws, bracing);
}

void apply_inverse_inertia(InverseInertia& ws, const Eigen::Ref<const Eigen::MatrixXd>& F,
                           Eigen::Ref<Eigen::MatrixXd> out) {
  out = F;
  // Column by column: at 6 + n ≈ 45 rows the vector triangular solves beat the blocked matrix
  // solve (whose GEMM updates cost more than their arithmetic here).
  for (Eigen::Index c = 0; c < out.cols(); ++c) ws.factor.solve_in_place(out.col(c));
  const int r = ws.constraint_rows;
  if (r == 0) return;
  // Thin products (F has at most 6 columns): coefficient-based, not Eigen's blocked GEMM, whose
  // packing costs more than the arithmetic at these sizes.
  ws.scratch_rows.resize(r, F.cols());
  ws.scratch_rows.noalias() = ws.Y.leftCols(r).transpose().lazyProduct(F);
  ws.scratch_rows2.resize(r, F.cols());
  ws.scratch_rows2.noalias() = ws.A_pinv.lazyProduct(ws.scratch_rows);
  out.noalias() -= ws.Y.leftCols(r).lazyProduct(ws.scratch_rows2);
}

int support_impulses(InverseInertia& ws, const Eigen::Ref<const Eigen::VectorXd>& f,
                     std::span<SupportImpulse> out) {
  const int r = ws.constraint_rows;
  if (r == 0) return 0;
  ws.scratch_rows.resize(r, 1);
  ws.scratch_rows.noalias() = ws.Y.leftCols(r).transpose().lazyProduct(f);
  ws.scratch_rows2.resize(r, 1);
  ws.scratch_rows2.noalias() = -ws.A_pinv.lazyProduct(ws.scratch_rows);
  const int count = std::min<int>(ws.support.count, static_cast<int>(out.size()));
  for (int i = 0; i < count; ++i) {
    // Rows 6i..6i+2 are the segment's angular velocity (dual: a moment impulse), 6i+3..6i+5 the
    // velocity of the support point (dual: a force impulse there).
    const auto L = ws.scratch_rows2.col(0);
    out[i].segment = ws.support.segment[i];
    out[i].point = ws.support_point[i];
    out[i].moment = Vec3(L[6 * i], L[6 * i + 1], L[6 * i + 2]);
    out[i].force = Vec3(L[6 * i + 3], L[6 * i + 4], L[6 * i + 5]);
  }
  return count;
}

}  // namespace kinedyn
