#include "core/sim/character_simulation.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/dynamics/composite_inertia.hpp"
#include "core/dynamics/inverse_dynamics.hpp"
#include "core/dynamics/mass_matrix.hpp"
#include "core/dynamics/zero_moment_point.hpp"
#include "core/kinematics/kinematics_cache.hpp"
#include "core/sim/integrate.hpp"
#include "core/sim/support_hold.hpp"

namespace kinedyn {

const char* regime_name(SupportRegime r) {
  switch (r) {
    case SupportRegime::Balanced:
      return "balanced";
    case SupportRegime::Tipping:
      return "tipping";
    case SupportRegime::Unsupported:
      return "unsupported";
    case SupportRegime::Lying:
      return "lying";
  }
  return "?";
}

CharacterSimulation::CharacterSimulation(const Model& model)
    : body(BodyState::standing(model)), loads(model) {}

SimulationWorkspace::SimulationWorkspace(const Model& model)
    : tracking(model),
      dynamic(model),
      diagnostics(model),
      kin(model),
      acc(BodyAcceleration::zero(model)),
      tracking_acc(BodyAcceleration::zero(model)),
      free_tau(Eigen::VectorXd::Zero(kRootDofs + model.dof_count())),
      velocity(Eigen::VectorXd::Zero(kRootDofs + model.dof_count())),
      free_rhs(Eigen::VectorXd::Zero(kRootDofs + model.dof_count())),
      free_acc(Eigen::VectorXd::Zero(kRootDofs + model.dof_count())),
      free_matrix(
          Eigen::MatrixXd::Zero(kRootDofs + model.dof_count(), kRootDofs + model.dof_count())),
      free_factor(model),
      free_solver(kRootDofs + model.dof_count()),
      inverse_inertia(model),
      before_impulse(BodyState::standing(model)),
      tip_state(BodyState::standing(model)) {}

void apply_external_impulse(const Model& model, CharacterSimulation& sim, int segment,
                            const Vec3& point, const Vec3& impulse, SimulationWorkspace& ws) {
  ws.before_impulse = sim.body;
  for (int attempt = 0; attempt <= kLimbCount; ++attempt) {
    SupportingSegments support;
    int segs[8];
    const int ns = supporting_segments(model, sim, segs, 8);
    for (int i = 0; i < ns && support.count < SupportingSegments::kMax; ++i) support.add(segs[i]);
    sim.body = ws.before_impulse;
    const ImpulseResult r =
        apply_impulse(model, sim.body, &sim.loads, segment, point, impulse, support,
                      ws.impulse_limits, ws.inverse_inertia, ws.impact_support.joint_impedance);
    // Release every anchored limb whose end the ground would have to pull.
    bool released = false;
    for (int g = 0; g < r.ground_count; ++g) {
      if (r.ground[g].force.y >= 0.0) continue;
      for (int li = 0; li < kLimbCount; ++li) {
        LimbAnchor& a = sim.tracking.anchors[li];
        const int end = model.limbs[li].segments[2];
        const int seg = r.ground[g].segment;
        if (a.active && (seg == end || model.segments[seg].parent == end))
          a.active = false, released = true;
      }
    }
    if (!released) {
      start_tipping(
          sim, tip_from_impulse(model, sim.body, &sim.loads, ws.inverse_inertia.generalized_impulse,
                                ws.impact_support, ws.inverse_inertia));
      return;
    }
  }
}

void start_tipping(CharacterSimulation& sim, const TippingImpulse& tip) {
  if (!tip.tips) return;
  if (sim.regime != SupportRegime::Tipping) {
    sim.tip_velocity = Vec3(0.0);
    sim.tip_angle = 0.0;
    sim.tip_axis = tip.axis;
  }
  sim.regime = SupportRegime::Tipping;
  sim.tip_pivot = tip.pivot;
  sim.tip_velocity += tip.rate * tip.axis;
}

int supporting_segments(const Model& model, const CharacterSimulation& sim, int* out, int max) {
  int n = 0;
  for (int li = 0; li < kLimbCount; ++li) {
    if (!sim.tracking.anchors[li].active) continue;
    // The end segment and what hangs from it (the toes of a supporting foot rest on the
    // ground with it).
    const int end = model.limbs[li].segments[2];
    if (n < max) out[n++] = end;
    for (int c : model.segments[end].children)
      if (n < max) out[n++] = c;
  }
  return n;
}

namespace {

/// Free-body motion by forward dynamics of the floating base: the joints' torques are what
/// would realise the controller's joint accelerations on the free body,
///   τ_j = H_j· [a_r; θ̈] + b_j  with  a_r = −H_rr⁻¹ (H_rj θ̈ + b_r),
/// each held to its strength (eq. 2.2), plus joint tissue damping; then H a = [0; τ] − b gives
/// every acceleration, the root's included.  Exact dynamics for the clamped torques: a limb
/// cannot swing faster than its muscles allow, and the root's reaction keeps the momentum.
/// The damping (c_j = λ H_jj) is implicit over the substep, (H + h C) a = [0; τ] − b − C q̇:
/// unconditionally stable whatever the ratio of a light limb's inertia to the step.
/// `h_current`: dyn.H already holds this state's floating-base H (the last substep's momentum
/// projection formed it, and only velocities have changed since).
void free_body_motion(const Model& model, CharacterSimulation& sim, SimulationWorkspace& ws,
                      double h_step, double joint_damping, bool h_current) {
  DynamicsWorkspace& dyn = ws.dynamic.dyn;
  const int n = model.dof_count();
  ws.acc.root_linear = Vec3(0.0);
  ws.acc.root_angular = Vec3(0.0);
  inverse_dynamics(model, sim.body, ws.acc, &sim.loads, Base::Floating, dyn);
  ws.free_tau = dyn.tau;  // H_·j θ̈ + b with a_r = 0
  if (!h_current) mass_matrix(model, sim.body, &sim.loads, Base::Floating, dyn);
  ws.root_inertia = dyn.H.topLeftCorner<6, 6>();
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> rr(ws.root_inertia);
  const Eigen::Matrix<double, 6, 1> a_r = rr.solve(-ws.free_tau.head<6>());
  // Right-hand side [0; τ] − b − C q̇ and the damped matrix H + h C, in place.
  ws.free_rhs.head<6>().setZero();
  ws.free_matrix = dyn.H;
  for (int d = 0; d < n; ++d) {
    const int j = velocity_index(d);
    const double tau = ws.free_tau[j] + dyn.H.block<1, 6>(j, 0).dot(a_r);
    const double hi = max_torque(model.dofs[d].strength, sim.body.q[d], sim.body.qd[d]);
    const double lo = min_torque(model.dofs[d].strength, sim.body.q[d], sim.body.qd[d]);
    const double bias = ws.free_tau[j] - dyn.H.row(j).tail(n).dot(ws.acc.qdd);
    const double c = joint_damping * dyn.H(j, j);
    ws.free_rhs[j] = std::clamp(tau, lo, hi) - bias - c * sim.body.qd[d];
    ws.free_matrix(j, j) += h_step * c;
  }
  // The root rows: 0 − b_r.
  // (The product into a fixed-size vector with noalias: evaluated in place, where the expression
  // above made Eigen allocate a temporary every free-flight step.)
  Eigen::Matrix<double, 6, 1> coupling;
  coupling.noalias() = dyn.H.topRightCorner(6, n) * ws.acc.qdd;
  ws.free_rhs.head<6>() = coupling - ws.free_tau.head<6>();
  // H + h C has H's sparsity (C is diagonal; two limbs share no inertia): its factorization
  // along the kinematic tree (collision_inertia_factorization.hpp) costs Σ depth², a tenth of
  // the dense LDLT it replaced, and solves the same system (to rounding, ~1e-15 relative).
  if (ws.free_factor.factorize(ws.free_matrix)) {
    ws.free_acc = ws.free_rhs;
    ws.free_factor.solve_in_place(ws.free_acc);
  } else {
    ws.free_solver.compute(ws.free_matrix);
    ws.free_acc = ws.free_solver.solve(ws.free_rhs);
  }
  ws.acc.root_linear = Vec3(ws.free_acc[0], ws.free_acc[1], ws.free_acc[2]);
  ws.acc.root_angular = Vec3(ws.free_acc[3], ws.free_acc[4], ws.free_acc[5]);
  ws.acc.qdd = ws.free_acc.tail(n);
}

/// Bounds of what a body can physically do, for free flight after extreme impulses: explicit
/// integration of light, fast-whipping limbs is not stable past them.  Each hit is counted
/// (CharacterSimulation::velocity_bound_hits) so that it is never silent.
int bound_joint_rates(const SimulationSettings& s, BodyState& b) {
  int hits = 0;
  for (int d = 0; d < b.qd.size(); ++d)
    if (std::abs(b.qd[d]) > s.max_joint_rate)
      b.qd[d] = std::copysign(s.max_joint_rate, b.qd[d]), ++hits;
  return hits;
}

int bound_root_velocity(const SimulationSettings& s, BodyState& b) {
  int hits = 0;
  const double w = glm::length(b.root_angular_velocity);
  if (w > s.max_root_rate) b.root_angular_velocity *= s.max_root_rate / w, ++hits;
  const double v = glm::length(b.root_linear_velocity);
  if (v > s.max_root_speed) b.root_linear_velocity *= s.max_root_speed / v, ++hits;
  return hits;
}

/// The commanded pelvis accelerations of a figure on the ground, bounded (SimulationSettings).
int bound_supported_root_acceleration(const SimulationSettings& s, BodyAcceleration& a) {
  int hits = 0;
  const double l = glm::length(a.root_linear);
  if (l > s.max_supported_root_acceleration)
    a.root_linear *= s.max_supported_root_acceleration / l, ++hits;
  const double w = glm::length(a.root_angular);
  if (w > s.max_supported_root_angular_acceleration)
    a.root_angular *= s.max_supported_root_angular_acceleration / w, ++hits;
  return hits;
}

/// The figure's linear momentum and angular momentum about the pelvis origin: the root rows
/// of H v (generalized_coordinates.hpp).
Eigen::Matrix<double, 6, 1> momentum(const Eigen::MatrixXd& H, const BodyState& s,
                                     Eigen::VectorXd& v) {
  for (int k = 0; k < 3; ++k)
    v[k] = s.root_linear_velocity[k], v[3 + k] = s.root_angular_velocity[k];
  v.tail(s.qd.size()) = s.qd;
  return H.topRows<6>() * v;
}

/// Rotates the whole figure and its anchors rigidly about `pivot` by rotation vector `r`, and
/// the tipping soles' frame with them.  The body's velocities are relative to that frame (the
/// tipping's own rotation is sim.tip_velocity): they turn with it.
void rotate_figure(const Vec3& pivot, const Vec3& r, CharacterSimulation& sim) {
  const Quat q = quat_from_rotation_vector(r);
  const Mat3 R = to_mat3(q);
  sim.body.root_position = pivot + R * (sim.body.root_position - pivot);
  sim.body.root_orientation = glm::normalize(q * sim.body.root_orientation);
  sim.body.root_linear_velocity = R * sim.body.root_linear_velocity;
  sim.body.root_angular_velocity = R * sim.body.root_angular_velocity;
  for (auto& a : sim.tracking.anchors) {
    if (!a.active) continue;
    a.position = pivot + R * (a.position - pivot);
    a.orientation = R * a.orientation;
  }
  sim.tip_frame_rotation = glm::normalize(q * sim.tip_frame_rotation);
  sim.tip_frame_translation = pivot + R * (sim.tip_frame_translation - pivot);
}

void reset_tip_frame(CharacterSimulation& sim) {
  sim.tip_frame_rotation = Quat(1.0, 0.0, 0.0, 0.0);
  sim.tip_frame_translation = Vec3(0.0);
}

/// θ̈_tracking of a tipping figure: the desired motion followed in the frame of its tipping
/// soles (CharacterSimulation::tip_frame_rotation), the accelerations then turned back into
/// the simulation's frame.  The figure's state and anchors are copied into that frame (no
/// allocation: the workspace's copies have the model's sizes).
void track_in_tip_frame(const Model& model, const Clip& clip, double t,
                        const SimulationSettings& settings, const CharacterSimulation& sim,
                        SimulationWorkspace& ws) {
  const Mat3 R = to_mat3(sim.tip_frame_rotation);
  const Mat3 Rt = glm::transpose(R);
  const Quat qt = glm::inverse(sim.tip_frame_rotation);
  BodyState& s = ws.tip_state;
  s.root_position = Rt * (sim.body.root_position - sim.tip_frame_translation);
  s.root_orientation = glm::normalize(qt * sim.body.root_orientation);
  s.root_linear_velocity = Rt * sim.body.root_linear_velocity;
  s.root_angular_velocity = Rt * sim.body.root_angular_velocity;
  s.q = sim.body.q;
  s.qd = sim.body.qd;
  for (int li = 0; li < kLimbCount; ++li) {
    const LimbAnchor& a = sim.tracking.anchors[li];
    LimbAnchor& b = ws.tip_tracking.anchors[li];
    b.active = a.active;
    b.position = Rt * (a.position - sim.tip_frame_translation);
    b.orientation = Rt * a.orientation;
  }
  track_motion(model, s, clip, t, ws.tip_tracking, settings.tracking, ws.tracking, ws.acc);
  ws.acc.root_linear = R * ws.acc.root_linear;
  ws.acc.root_angular = R * ws.acc.root_angular;
}

/// The tipping rotation's angular acceleration about the pivot, bounded by what gravity can
/// supply.  The ground acts at the support edge, so about the edge the only external moment is
/// gravity's, and the whole figure rotating rigidly about it is an inverted pendulum,
/// I_n θ̈ = m g r sin θ, at most m g r / I_n (r = |c − p|, I_n the inertia about the rotation's
/// axis n: ≈ g/r ≈ 10 rad/s² for a standing figure) (Figure 2.3 (b)).  The ZMP's moment
/// (balance.hpp) adds the reaction of the joints' own accelerations, which is internal: it turns
/// the figure only while its limbs swing and gives the rotation back when they stop, yet taken
/// whole into the rigid rotation about the edge it gave ~600 rad/s² in one step (an arm whipping
/// at 45 rad/s: the striker of docs/reactions.md session 9 launched at 15 m/s).  So |α| is held
/// to that bound, each hit counted.
Vec3 gravity_bounded_tipping(const DynamicsWorkspace& dyn, const Vec3& pivot, const Mat3& inertia,
                             const Vec3& alpha, long& hits) {
  const double a = glm::length(alpha);
  if (a == 0.0) return alpha;
  const double m = dyn.subtree_mass[0];
  const Vec3 c = dyn.kin.origin[0] + dyn.subtree_first_moment[0] / m;
  const Vec3 n = alpha / a;
  const double limit = m * -kGravity.y * glm::length(c - pivot) / glm::dot(n, inertia * n);
  if (a <= limit) return alpha;
  ++hits;
  return alpha * (limit / a);
}

/// Leaves the tipping regime for free flight: the rotation about the pivot, which the body's own
/// velocities do not hold (they are relative to the tipping soles' frame), becomes the body's,
/// v_root += ω × (x_root − p), ω_root += ω: every point keeps its velocity, so momentum and
/// kinetic energy are unchanged by the switch.  Dropping it (the support lost without passing
/// fall_angle) lost the motion, and the stale rate then came back on the next touchdown (+440 J
/// in one step, the 0.605 m fall of docs/reactions.md session 9).
void carry_tipping_into_flight(const SimulationSettings& settings, CharacterSimulation& sim) {
  sim.body.root_linear_velocity +=
      glm::cross(sim.tip_velocity, sim.body.root_position - sim.tip_pivot);
  sim.body.root_angular_velocity += sim.tip_velocity;
  sim.velocity_bound_hits += bound_root_velocity(settings, sim.body);  // free flight's
  sim.tip_velocity = Vec3(0.0);
  reset_tip_frame(sim);
}

/// The soles are back down (the tipping is over): the ground takes the rotation (an inelastic
/// landing) and what is left of the tilt (a step's rotation at most: the tip angle has come
/// back to zero, or the ZMP is inside a polygon of soles still within contact height of the
/// ground) goes with it: the figure and its anchors are put back in the frame they tipped
/// from (CharacterSimulation::tip_frame_rotation), so the feet lie flat where they stood and
/// the tracking, which followed the motion in that frame, sees no jump.  The foot anchors are
/// then laid exactly flat (rounding), and the polygon is the whole footprint again.
void land(const Model& model, CharacterSimulation& sim) {
  const Mat3 Rt = glm::transpose(to_mat3(sim.tip_frame_rotation));
  const Vec3 t = sim.tip_frame_translation;
  BodyState& b = sim.body;
  b.root_position = Rt * (b.root_position - t);
  b.root_orientation = glm::normalize(glm::inverse(sim.tip_frame_rotation) * b.root_orientation);
  b.root_linear_velocity = Rt * b.root_linear_velocity;
  b.root_angular_velocity = Rt * b.root_angular_velocity;
  for (auto& a : sim.tracking.anchors) {
    if (!a.active) continue;
    a.position = Rt * (a.position - t);
    a.orientation = Rt * a.orientation;
  }
  sim.tip_pivot = Rt * (sim.tip_pivot - t);
  reset_tip_frame(sim);
  for (int li = 0; li < kLimbCount; ++li)
    lay_foot_anchor_flat(model, model.limbs[li].id, sim.tip_pivot, sim.tracking.anchors[li]);
  sim.tip_velocity = Vec3(0.0);
  sim.tip_angle = 0.0;
  sim.regime = SupportRegime::Balanced;
}

}  // namespace

void simulate_step(const Model& model, const Clip& clip, const SimulationSettings& settings,
                   CharacterSimulation& sim, SimulationWorkspace& ws) {
  const double dt = settings.dt, t = sim.motion_time;
  ws.final_mass_matrix = false;
  sim.start_linear_velocity = sim.body.root_linear_velocity;
  sim.start_angular_velocity = sim.body.root_angular_velocity;
  sim.start_max_joint_rate = sim.body.qd.size() ? sim.body.qd.cwiseAbs().maxCoeff() : 0.0;
  // One Kinematics for the whole step (kinematics_cache.hpp): the anchors, tracking, inverse
  // dynamics, the ZMP and the mass matrix all see the same state, whose positions and
  // velocities are computed once (and not at all when the last step's support hold left them).
  Kinematics& kin = ws.dynamic.dyn.kin;
  cached_forward_kinematics(model, sim.body, kin);
  const bool lying = sim.fell && sim.lying;
  if (!sim.fell || lying) update_anchors(model, clip, t, kin, sim.tracking);

  // Controller: tracking (2.4), then dynamic control (2.5).  A tipping figure tracks its
  // motion relative to its tipping soles.
  if (sim.regime != SupportRegime::Tipping) reset_tip_frame(sim);
  if (sim.regime == SupportRegime::Tipping && !sim.fell)
    track_in_tip_frame(model, clip, t, settings, sim, ws);
  else
    track_motion(model, sim.body, clip, t, sim.tracking, settings.tracking, ws.tracking, kin,
                 ws.acc);
  ws.tracking_acc = ws.acc;
  std::array<bool, kLimbCount> supporting{};
  for (int li = 0; li < kLimbCount; ++li) supporting[li] = sim.tracking.anchors[li].active;
  DynamicControlOptions dyn_opt = settings.dynamic;
  dyn_opt.enabled = settings.dynamic_control && !lying;  // no balance to judge while lying
  // On the edge of its soles the figure's balance is judged against its feet's footprint:
  // a ZMP over it turns the soles back down (see the Tipping branch below).
  dyn_opt.footprint_support = sim.regime == SupportRegime::Tipping && !lying && !sim.fell;
  dynamic_control(model, sim.body, &sim.loads, supporting, dyn_opt, ws.dynamic, ws.acc,
                  ws.diagnostics);
  const Balance& balance = ws.dynamic.output_balance;

  // Simulator (2.3.3).
  // A fallen figure stays a free body (lying, sliding, rolling on the collision stage's ground
  // contacts) whatever its feet touch: the balanced and tipping regimes model a figure standing
  // on its feet, not one lying on the ground with a foot down.
  if (lying) {
    // Held by the ground at the lying contacts (see the header): the target motion is executed
    // as given, feet on their anchors.
    sim.regime = SupportRegime::Lying;
    sim.tip_velocity = Vec3(0.0);
    sim.velocity_bound_hits += bound_supported_root_acceleration(settings, ws.acc);
    // A push on a lying figure (Δq̇ = H⁻¹Jᵀp on a light segment: 65,000 rad/s in the impulse
    // storm) is bounded as in free flight, before it moves anything.
    sim.velocity_bound_hits += bound_joint_rates(settings, sim.body);
    sim.velocity_bound_hits += bound_root_velocity(settings, sim.body);
    integrate_euler(ws.acc, dt, sim.body);
    apply_joint_limits(model, sim.body);
    keep_supporting_feet_in_reach(model, sim.tracking, sim.body, kin);
    hold_supporting_limbs(model, sim.tracking, sim.body, kin);
  } else if (!balance.supported || sim.fell) {
    if (sim.regime == SupportRegime::Tipping) carry_tipping_into_flight(settings, sim);
    sim.regime = SupportRegime::Unsupported;
    if (!sim.fell) sim.lying = false;  // off the ground: the stand-up's stance is over
    for (auto& a : sim.tracking.anchors) a.active = false;
    // Substeps keep explicit integration of a fast tumble stable: no substep turns any part
    // by more than max_substep_rotation.
    double speed = glm::length(sim.body.root_angular_velocity);
    for (int d = 0; d < model.dof_count(); ++d) speed = std::max(speed, std::abs(sim.body.qd[d]));
    const int substeps =
        std::clamp(static_cast<int>(std::ceil(speed * dt / settings.max_substep_rotation)), 1,
                   settings.max_substeps);
    const double h = dt / substeps;
    for (int i = 0; i < substeps; ++i) {
      if (i > 0)
        track_motion(model, sim.body, clip, t + i * h, sim.tracking, settings.tracking, ws.tracking,
                     kin, ws.acc);
      free_body_motion(model, sim, ws, h, settings.free_joint_damping, i > 0);
      // The momentum the step must end with: what the figure had, plus gravity's impulse
      // (and nothing about its centre of mass); free_body_motion left H of this state.
      const Eigen::Matrix<double, 6, 1> p0 = momentum(ws.dynamic.dyn.H, sim.body, ws.velocity);
      const Vec3 o0 = sim.body.root_position;
      const Vec3 com0 = ws.dynamic.dyn.kin.body_com;
      double mass = 0.0;
      for (int sg = 0; sg < model.segment_count(); ++sg)
        mass += segment_body(model, &sim.loads, sg).mass;
      const Vec3 gravity_impulse = kGravity * (mass * h);
      integrate_euler(ws.acc, h, sim.body);
      apply_joint_limits(model, sim.body);
      // Joint rates are bounded before the projection, so that the root takes up the momentum
      // a bounded limb no longer carries.
      sim.velocity_bound_hits += bound_joint_rates(settings, sim.body);
      // Explicit integration of a tumbling body gains energy (the gyroscopic terms); projecting
      // the root's velocity back onto the momentum keeps the flight bounded and physical.
      mass_matrix(model, sim.body, &sim.loads, Base::Floating, ws.dynamic.dyn);
      Vec3 lin(p0[0], p0[1], p0[2]), ang(p0[3], p0[4], p0[5]);
      ang += glm::cross(com0 - o0, gravity_impulse);
      lin += gravity_impulse;
      ang -= glm::cross(sim.body.root_position - o0, lin);  // about the new pelvis origin
      const Eigen::Matrix<double, 6, 1> p1 = momentum(ws.dynamic.dyn.H, sim.body, ws.velocity);
      Eigen::Matrix<double, 6, 1> want;
      want << lin.x, lin.y, lin.z, ang.x, ang.y, ang.z;
      ws.root_inertia = ws.dynamic.dyn.H.topLeftCorner<6, 6>();
      const Eigen::Matrix<double, 6, 1> dv = ws.root_inertia.ldlt().solve(want - p1);
      sim.body.root_linear_velocity += Vec3(dv[0], dv[1], dv[2]);
      sim.body.root_angular_velocity += Vec3(dv[3], dv[4], dv[5]);
      sim.velocity_bound_hits += bound_root_velocity(settings, sim.body);
    }
    // Knocked over: the pelvis tilted past fall_tilt while nothing held the figure.
    const Vec3 up = to_mat3(sim.body.root_orientation) * Vec3(0.0, 1.0, 0.0);
    if (up.y < std::cos(settings.fall_tilt)) sim.fell = true;
    // The last substep's projection left H of this configuration (only velocities changed
    // after it).
    ws.final_mass_matrix = true;
  } else {
    // On its feet (again): a figure that has landed or stood up is balanced until it tips.
    if (sim.regime != SupportRegime::Tipping) sim.regime = SupportRegime::Balanced;
    if (!balance.balanced) {
      // Tipping about the MMP (Figure 2.3 (b)).
      if (sim.regime != SupportRegime::Tipping) {
        sim.tip_axis = glm::length(balance.tipping_acceleration) > 0
                           ? glm::normalize(balance.tipping_acceleration)
                           : Vec3(0.0);
        sim.tip_angle = 0.0;
        // The body's own velocities carry all of its motion (it was balanced, or in flight,
        // where carry_tipping_into_flight gave them the last tipping): the rotation about the
        // edge starts from rest (before session 9 a stale rate from before a flight came back).
        sim.tip_velocity = Vec3(0.0);
      }
      sim.regime = SupportRegime::Tipping;
      sim.tip_pivot = Vec3(balance.mmp.x, 0.0, balance.mmp.y);
      sim.tip_velocity +=
          gravity_bounded_tipping(ws.dynamic.dyn, sim.tip_pivot, balance.inertia_about_mmp,
                                  balance.tipping_acceleration, sim.velocity_bound_hits) *
          dt;
      // A figure tips no faster than it could tumble in free flight (max_root_rate): a support
      // shrunk to a sliver under an extreme push gave ~4e5 rad/s² in one step (the impulse
      // storm, docs/RELIABILITY.md), which the fall below carried into a 12,500 rad/s flight.
      if (const double w = glm::length(sim.tip_velocity); w > settings.max_root_rate) {
        sim.tip_velocity *= settings.max_root_rate / w;
        ++sim.velocity_bound_hits;
      }
    } else if (sim.regime == SupportRegime::Tipping && sim.tip_angle == 0.0 &&
               glm::dot(sim.tip_velocity, sim.tip_axis) > 0.0) {
      // Tipping just started by an impulse (impulse_tipping.hpp), the sole still flat: the ZMP
      // of the joint motion alone says nothing of it, so the rotation about the pivot goes on
      // for this step, driven by the moment the ground cannot supply there.  From the next
      // step the tilted sole's polygon judges it, as for any tipping.
      const Vec3 m = support_moment(balance.zmp, sim.tip_pivot);
      const Mat3 inertia = whole_body_inertia_about(ws.dynamic.dyn, sim.tip_pivot);
      sim.tip_velocity += gravity_bounded_tipping(ws.dynamic.dyn, sim.tip_pivot, inertia,
                                                  glm::inverse(inertia) * Vec3(-m.x, 0.0, -m.z),
                                                  sim.velocity_bound_hits) *
                          dt;
    } else if (sim.regime == SupportRegime::Tipping) {
      // Back inside the touching polygon: the ground takes the rotation.
      land(model, sim);
    }
    sim.velocity_bound_hits += bound_supported_root_acceleration(settings, ws.acc);
    integrate_euler(ws.acc, dt, sim.body);
    apply_joint_limits(model, sim.body);
    // Stood up (lying still set, fell cleared): a pelvis rising higher than the planted legs
    // reach stops there (the stand-up was placed on feet lying wider apart than its own, so
    // its final pelvis is higher than this stance allows, and would pull the feet off the
    // ground).  Otherwise a pelvis pushed out of reach is left to the legs' closest pose.
    if (sim.lying && sim.body.root_linear_velocity.y > 0.0)
      keep_supporting_feet_in_reach(model, sim.tracking, sim.body, kin);
    hold_supporting_limbs(model, sim.tracking, sim.body, kin);
    if (sim.regime == SupportRegime::Tipping) {
      const Vec3 r = sim.tip_velocity * dt;
      rotate_figure(sim.tip_pivot, r, sim);
      sim.tip_angle += glm::dot(r, sim.tip_axis);
      if (sim.tip_angle <= 0.0) {
        land(model, sim);
      } else if (sim.tip_angle > settings.fall_angle) {
        // The support is lost: the figure carries the tipping motion into free flight.
        carry_tipping_into_flight(settings, sim);
        for (auto& a : sim.tracking.anchors) a.active = false;
        sim.regime = SupportRegime::Unsupported;
        sim.fell = true;
      }
    }
  }
  sim.motion_time = std::min(t + dt, clip.t_total);
}

}  // namespace kinedyn
