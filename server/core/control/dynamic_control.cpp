#include "core/control/dynamic_control.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/common/error.hpp"
#include "core/dynamics/inverse_dynamics.hpp"
#include "core/dynamics/mass_matrix.hpp"
#include "core/kinematics/limb_ik.hpp"

namespace kinedyn {

namespace {

// Small matrices of the pseudo-inverses: at most 3 rows (a composite joint) or 2 (the ZMP)
// by at most 4 columns (the arms); fixed maximum sizes, so nothing reaches the heap.
using SmallMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 4>;
using SmallVecR = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;
using SmallVecC = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1>;

/// Minimum-norm solution of A x = b (eqs. 2.20–2.21: x = Aᵀ (A Aᵀ)⁻¹ b), with a small
/// Tikhonov term so that a part with no leverage on a joint asks for nothing, not infinity.
SmallVecC min_norm_solve(const SmallMat& A, const SmallVecR& b, double damping) {
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3> AAt = A * A.transpose();
  const double scale = AAt.trace() / std::max<Eigen::Index>(1, AAt.rows());
  if (!(scale > 0)) return SmallVecC::Zero(A.cols());
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3> M = AAt;
  M.diagonal().array() += damping * scale;
  const SmallVecR y = M.ldlt().solve(b);
  return A.transpose() * y;
}

/// eq. 2.9: the torque excess over the available range (0 inside it).
double stress_of(double tau, double tmin, double tmax) {
  if (tau > tmax) return tau - tmax;
  if (tau < tmin) return tau - tmin;
  return 0.0;
}

void to_generalized(const BodyAcceleration& acc, Eigen::VectorXd& a) {
  for (int k = 0; k < 3; ++k) a[k] = acc.root_linear[k], a[3 + k] = acc.root_angular[k];
  a.tail(acc.qdd.size()) = acc.qdd;
}

void from_generalized(const Eigen::VectorXd& a, BodyAcceleration& acc) {
  for (int k = 0; k < 3; ++k) acc.root_linear[k] = a[k], acc.root_angular[k] = a[3 + k];
  acc.qdd = a.tail(acc.qdd.size());
}

bool in_leg(const Model& m, int segment) {
  for (LimbId leg : {LimbId::RightLeg, LimbId::LeftLeg})
    for (int s = segment; s >= 0; s = m.segments[s].parent)
      if (s == m.limb(leg).segments[0]) return true;
  return false;
}

// The state of one dynamic-control pass: the running acceleration and what follows from it.
struct Pass {
  const Model& model;
  const BodyState& state;
  DynamicControlWorkspace& ws;
  const DynamicControlOptions& opt;
  ControlDiagnostics& diag;
  glm::dvec2 zmp{0.0};
  std::span<const glm::dvec2> polygon;
  double fy = 0.0;      // vertical force the ground supplies for the running acceleration
  double min_fy = 0.0;  // the least it may supply: the ground pushes, it cannot pull

  /// The fraction of a change that keeps the ground pushing (F_y >= min_fy); 1 when it does.
  double push_limit(double dfy) const {
    if (dfy >= 0.0 || fy + dfy >= min_fy) return 1.0;
    return std::clamp((fy - min_fy) / -dfy, 0.0, 1.0);
  }

  int N() const { return kRootDofs + model.dof_count(); }
  const Eigen::MatrixXd& H() const { return ws.dyn.H; }

  /// The supported joint torques' change for a generalized acceleration change `delta`
  /// (the double-support split is linear in τ for fixed weights).
  const Eigen::VectorXd& torque_change(const Eigen::VectorXd& delta) {
    ws.dyn.tau.noalias() = H() * delta;
    return double_support_torques(model, ws.weights, ws.dyn);
  }

  double stress(int d) const {
    return stress_of(ws.tau[velocity_index(d)], diag.tau_min[d], diag.tau_max[d]);
  }

  void apply(const Eigen::VectorXd& delta) {
    ws.a += delta;
    ws.tau += torque_change(delta);
    const auto& J = ws.dyn.zmp_jacobian;
    zmp += glm::dvec2(J.row(0).dot(delta), J.row(1).dot(delta));
    fy += ws.force_row.dot(delta);
  }

  bool balanced() const {
    if (polygon.empty()) return true;
    return closest_point_in_polygon(polygon, zmp).inside;
  }

  /// Passive control of the upper body (eqs. 2.17, 2.18), as a change of ws.a (not applied).
  void passive(Eigen::VectorXd& delta) {
    delta.setZero();
    const Eigen::MatrixXd& h = H();
    bool any = false;
    // Phase 1 (2.17): each stressed joint alone, τ ≈ H_ii θ̈_i + (C + G + F)_i.
    for (int d : ws.upper_dofs) {
      if (stress(d) == 0.0) continue;
      const int i = velocity_index(d);
      const double hii = h(i, i);
      const double lo = (diag.tau_min[d] - ws.bias[i]) / hii,
                   hi = (diag.tau_max[d] - ws.bias[i]) / hii;
      delta[i] = std::clamp(ws.a[i], lo, hi) - ws.a[i];
      any = true;
    }
    if (!any) return;
    // Phase 2 (2.18): with the coupling of the other joints' phase-1 accelerations.
    ws.tmp.noalias() = h * delta;
    for (int d : ws.upper_dofs) {
      if (stress(d) == 0.0) continue;
      const int i = velocity_index(d);
      const double tau = ws.tau[i] + ws.tmp[i];
      delta[i] += (std::clamp(tau, diag.tau_min[d], diag.tau_max[d]) - tau) / h(i, i);
    }
  }

  /// Active control of one part (eqs. 2.19–2.22): `directions` columns are the generalized
  /// accelerations of the part's coordinates.  Candidates: every stressed composite joint of
  /// the upper body (legs = false) or the legs and, when unbalanced, moving the ZMP to the MMP.
  PartControl active(int cols, bool legs) {
    PartControl result;
    const auto D = ws.directions.leftCols(cols);
    for (int c = 0; c < cols; ++c) {
      ws.delta = D.col(c);
      ws.torque_of_part.col(c) = torque_change(ws.delta);
    }
    ws.zmp_of_part.leftCols(cols).noalias() = ws.dyn.zmp_jacobian * D;
    SmallVecC best = SmallVecC::Zero(cols);
    double best_norm = 0.0;
    for (const Segment& seg : model.segments) {
      if (seg.dof_count == 0) continue;
      const int s = static_cast<int>(&seg - model.segments.data());
      if (in_leg(model, s) != legs) continue;
      bool stressed = false;
      for (int d = seg.first_dof; d < seg.first_dof + seg.dof_count; ++d)
        stressed |= stress(d) != 0.0;
      if (!stressed) continue;
      SmallMat A(seg.dof_count, cols);
      SmallVecR b(seg.dof_count);
      for (int r = 0; r < seg.dof_count; ++r) {
        const int d = seg.first_dof + r;
        A.row(r) = ws.torque_of_part.row(velocity_index(d)).leftCols(cols);
        b[r] = -stress(d);  // eq. 2.19: the torque change that removes the stress
      }
      const SmallVecC x = min_norm_solve(A, b, opt.pinv_damping);
      if (x.norm() > best_norm) {
        best_norm = x.norm(), best = x;
        result.reason = ControlReason::Comfort, result.joint_segment = s;
      }
    }
    if (!balanced()) {
      const PolygonPoint target = closest_point_in_polygon(polygon, zmp);
      SmallMat A = ws.zmp_of_part.leftCols(cols);
      SmallVecR b(2);
      b << target.point.x - zmp.x, target.point.y - zmp.y;
      const SmallVecC x = min_norm_solve(A, b, opt.pinv_damping);
      if (x.norm() > best_norm) {
        best_norm = x.norm(), best = x;
        result.reason = ControlReason::Balance, result.joint_segment = -1;
      }
    }
    if (result.reason == ControlReason::None) return result;
    const double trust = legs ? opt.max_pelvis_correction : opt.max_upper_correction;
    if (best.norm() > trust) best *= trust / best.norm();
    ws.delta.noalias() = D * best;
    // A part may not ask the ground to pull (e.g. a pelvis dropping faster than gravity to
    // unload the knees): the change is shortened to keep F_y >= min_fy.
    const double dfy = ws.force_row.dot(ws.delta);
    const double scale = push_limit(dfy);
    best *= scale;
    ws.delta *= scale;
    fy += scale * dfy;
    result.magnitude = best.norm();
    ws.a += ws.delta;
    ws.tau.noalias() += ws.torque_of_part.leftCols(cols) * best;
    zmp += glm::dvec2(ws.zmp_of_part.row(0).head(cols).dot(best),
                      ws.zmp_of_part.row(1).head(cols).dot(best));
    return result;
  }
};

}  // namespace

ControlDiagnostics::ControlDiagnostics(const Model& model) {
  const int n = model.dof_count(), N = kRootDofs + n;
  torque = stress = tau_max = tau_min = Eigen::VectorXd::Zero(n);
  delta_passive = delta_arms = delta_back = delta_pelvis = Eigen::VectorXd::Zero(N);
}

DynamicControlWorkspace::DynamicControlWorkspace(const Model& model)
    : dyn(model),
      acc(BodyAcceleration::zero(model)),
      footprint(model),
      footprint_segments(model.segments.size(), 0) {
  const int N = kRootDofs + model.dof_count();
  a = tau = bias = before = delta = tmp = force_row = Eigen::VectorXd::Zero(N);
  torque_of_part = Eigen::MatrixXd::Zero(N, 4);
  zmp_of_part = Eigen::MatrixXd::Zero(2, 4);
  directions = Eigen::MatrixXd::Zero(N, 4);
  for (int d = 0; d < model.dof_count(); ++d)
    (in_leg(model, model.dofs[d].segment) ? leg_dofs : upper_dofs).push_back(d);
  const char* arms[4] = {"r_shoulder_x", "r_shoulder_z", "l_shoulder_x", "l_shoulder_z"};
  for (int i = 0; i < 4; ++i) {
    arm_dofs[i] = model.find_dof(arms[i]);
    if (arm_dofs[i] < 0)
      throw Error(std::string("dynamic control: the model has no DOF ") + arms[i] +
                  " (2.5.2 arms control)");
  }
}

void dynamic_control(const Model& model, const BodyState& state, const BodyLoads* loads,
                     const std::array<bool, kLimbCount>& supporting,
                     const DynamicControlOptions& opt, DynamicControlWorkspace& ws,
                     BodyAcceleration& acc, ControlDiagnostics& diag) {
  const int n = model.dof_count();
  diag.passive = false;
  diag.arms = diag.back = diag.pelvis = PartControl{};
  diag.delta_passive.setZero(), diag.delta_arms.setZero(), diag.delta_back.setZero(),
      diag.delta_pelvis.setZero();

  // 2. Stresses and balance of θ̈_tracking.
  to_generalized(acc, ws.a);
  inverse_dynamics(model, state, acc, loads, Base::Floating, ws.dyn);
  ws.tau = ws.dyn.tau;  // floating-base τ; the legs' part is replaced by the split below
  BalanceOptions bo;
  bo.contact_height = opt.contact_height;
  bo.zmp_model = opt.zmp_model;
  // The ZMP's Jacobian (and the coordinates' momenta, H's columns) only if the control below
  // needs it: most figures are comfortable and balanced with θ̈_tracking, or not controlled
  // (lying, unsupported), and return before.
  bo.zmp_jacobian = false;
  const Balance b = evaluate_balance(model, state, acc, loads, bo, ws.dyn);
  ws.output_balance = b;
  diag.supported = b.supported;
  diag.zmp_tracking = diag.zmp = b.zmp.point;
  diag.mmp = b.mmp;
  diag.balanced_tracking = diag.balanced_output = b.balanced || !b.supported;
  for (int d = 0; d < n; ++d) {
    diag.tau_max[d] = max_torque(model.dofs[d].strength, state.q[d], state.qd[d]);
    diag.tau_min[d] = min_torque(model.dofs[d].strength, state.q[d], state.qd[d]);
  }
  if (b.supported) {
    ws.weights = support_weights(model, ws.dyn, b.polygon.contact_count, b.zmp.point);
    ws.dyn.tau = ws.tau;
    ws.tau = double_support_torques(model, ws.weights, ws.dyn);
  }
  diag.max_stress_ratio = 0.0;
  diag.stressed_dofs = 0;
  for (int d = 0; d < n; ++d) {
    const double t = ws.tau[velocity_index(d)];
    diag.stress[d] = stress_of(t, diag.tau_min[d], diag.tau_max[d]);
    const double avail = t >= 0 ? diag.tau_max[d] : -diag.tau_min[d];
    diag.max_stress_ratio =
        std::max(diag.max_stress_ratio, avail > 0 ? std::abs(t) / avail : (t != 0 ? 1e9 : 0));
    diag.stressed_dofs += diag.stress[d] != 0.0;
  }
  diag.torque = ws.tau.tail(n);
  // The polygon balance is judged against: the touching one, or the footprint of a figure
  // tipping on the edge of its soles.
  std::span<const glm::dvec2> polygon = b.polygon.vertices;
  bool balanced = b.balanced;
  ws.output_over_footprint = false;
  if (opt.footprint_support && b.supported) {
    std::fill(ws.footprint_segments.begin(), ws.footprint_segments.end(), 0);
    for (int li = 0; li < kLimbCount; ++li) {
      if (!supporting[li]) continue;
      const int end = model.limbs[li].segments[2];
      ws.footprint_segments[end] = 1;
      for (int c : model.segments[end].children) ws.footprint_segments[c] = 1;
    }
    sole_footprint(model, ws.dyn.kin, ws.footprint_segments, ws.footprint);
    if (ws.footprint.count > 0) {
      polygon = ws.footprint.polygon();
      balanced = closest_point_in_polygon(polygon, b.zmp.point).inside;
      ws.output_over_footprint = balanced;
    }
  }
  diag.balanced_tracking = diag.balanced_output = balanced || !b.supported;
  // Unsupported figures are left to the simulator's free-body motion; the supported and
  // comfortable and balanced ones keep θ̈_tracking.
  if (!opt.enabled || !b.supported || (diag.stressed_dofs == 0 && balanced)) return;

  // evaluate_balance (valid: the figure is supported) left the composite inertias of this
  // state and loads: the ZMP's Jacobian and the coordinates' momenta follow from them, and H's
  // entries from those.
  zmp_jacobian_of(model, b.zmp, opt.zmp_model, ws.dyn);
  assemble_mass_matrix(model, Base::Floating, ws.dyn);
  // C + G + F per coordinate (eq. 2.8) for passive control's first phase.
  ws.tmp.noalias() = ws.dyn.H * ws.a;
  ws.bias = ws.tau - ws.tmp;  // upper-body rows: the split leaves them as τ_float − H a
  Pass p{model, state, ws, opt, diag, b.zmp.point, polygon};
  // ∂F_y/∂a_k: the vertical momentum a unit rate of k gives its subtree (composite_inertia.hpp).
  for (int k = 0; k < p.N(); ++k) ws.force_row[k] = ws.dyn.momentum_linear[k].y;
  p.fy = b.zmp.force.y;
  double total_mass = 0.0;
  for (int sgm = 0; sgm < model.segment_count(); ++sgm)
    total_mass += segment_body(model, loads, sgm).mass;
  p.min_fy = opt.min_ground_force * total_mass * 9.81;

  // 3. Passive control of the upper body.
  p.passive(ws.delta);
  diag.delta_passive = ws.delta;
  p.apply(diag.delta_passive);

  // 4. Active control of the arms, then of the back.
  ws.directions.setZero();
  for (int c = 0; c < 4; ++c) ws.directions(velocity_index(ws.arm_dofs[c]), c) = 1.0;
  ws.before = ws.a;
  diag.arms = p.active(4, false);
  diag.delta_arms = ws.a - ws.before;
  ws.directions.setZero();
  for (int c = 0; c < 3; ++c) ws.directions(velocity_index(model.back_dofs[c]), c) = 1.0;
  ws.before = ws.a;
  diag.back = p.active(3, false);
  diag.delta_back = ws.a - ws.before;
  // Passive control recomputed on θ̈_tracking + Δθ̈_arms + Δθ̈_back.
  ws.delta = -diag.delta_passive;
  p.apply(ws.delta);
  p.passive(ws.delta);
  diag.delta_passive = ws.delta;
  p.apply(diag.delta_passive);
  diag.passive = diag.delta_passive.cwiseAbs().maxCoeff() > 0.0;

  // 5. The lower body through the pelvis' spatial acceleration, legs by J_p (eq. 2.22).
  ws.directions.setZero();
  for (int k = 0; k < 3; ++k) {
    ws.directions(k, k) = 1.0;
    Vec3 e(0.0);
    e[k] = -1.0;  // the supporting foot must cancel what the pelvis' acceleration gives it
    for (LimbId leg : {LimbId::RightLeg, LimbId::LeftLeg}) {
      if (!supporting[static_cast<int>(leg)]) continue;
      std::array<double, 7> rates{};
      limb_ik_relative_rates(model, leg, ws.dyn.kin, e, Vec3(0.0), 0.0, rates);
      for (int i = 0; i < 7; ++i)
        ws.directions(velocity_index(model.limb(leg).dofs[i]), k) = rates[i];
    }
  }
  ws.before = ws.a;
  diag.pelvis = p.active(3, true);
  diag.delta_pelvis = ws.a - ws.before;

  // 6. Output, and its exact balance for the simulator.
  from_generalized(ws.a, acc);
  diag.torque = ws.tau.tail(n);
  ws.output_balance = evaluate_balance(model, state, acc, loads, bo, ws.dyn);
  diag.zmp = ws.output_balance.zmp.point;
  diag.mmp = ws.output_balance.mmp;
  diag.balanced_output = ws.output_balance.balanced;
  if (opt.footprint_support && ws.footprint.count > 0 && ws.output_balance.supported) {
    // The footprint is of this state's positions, which the output's evaluation did not move.
    ws.output_over_footprint = closest_point_in_polygon(ws.footprint.polygon(), diag.zmp).inside;
    diag.balanced_output = ws.output_over_footprint;
  }
}

}  // namespace kinedyn
