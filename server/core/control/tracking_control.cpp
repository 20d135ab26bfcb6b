#include "core/control/tracking_control.hpp"

#include <algorithm>
#include <cmath>

#include "core/control/ferguson.hpp"
#include "core/control/target_point.hpp"
#include "core/kinematics/kinematics_cache.hpp"
#include "core/kinematics/limb_ik.hpp"

namespace kinedyn {

namespace {

constexpr int kRootRotationCoordinate = 3;  // extremum coordinates: 3 position, 3 rotation, DOFs
constexpr int kFirstDofCoordinate = 6;
constexpr double kFootTouchHeight = 0.02;  // m: a sole this close to the ground can be anchored

/// The target time of an extremum coordinate: its next extremum, skipping ones closer than
/// the minimum horizon (they would demand huge accelerations for a negligible gain), and no
/// farther than `max_horizon` when that is > 0 (TrackingOptions::max_root_horizon: the desired
/// state that far ahead is then the target point).
double target_time(const Clip& clip, int coordinate, double t, double min_horizon,
                   double max_horizon = 0.0) {
  double te = next_extremum(clip, coordinate, t);
  while (te - t < min_horizon && te < clip.t_total) te = next_extremum(clip, coordinate, te);
  if (max_horizon > 0.0 && te - t > max_horizon) te = t + max_horizon;
  return te;
}

/// The Ferguson curve's duration to a target at te.  A target at the clip's end is held there
/// after it (the figure keeps the last posture), so its horizon never shrinks below
/// end_horizon: toward a resting target the curve is a spring-damper 6/h², 4/h, which the
/// simulator's semi-implicit Euler step at dt = 1/30 s holds only for h above about 0.09 s
/// (spectral radius 0.58 at h = 0.1 s, 8.4 at h = dt): a disturbed figure diverged once its
/// clip had ended.
double horizon(const TrackingOptions& o, const Clip& clip, double t, double te) {
  return std::max(te - t, te >= clip.t_total ? o.end_horizon : o.min_horizon);
}

double track_scalar(const TrackingOptions& o, double x, double xd, double target,
                    double target_rate, double T, double desired_now, double desired_rate_now) {
  if (o.law == TrackingLaw::Pd)
    return pd_acceleration(x, xd, desired_now, desired_rate_now, o.pd_kp, o.pd_kv);
  return ferguson_acceleration(x, xd, target, target_rate, T);
}

/// Ferguson curve on a rotation: the state is at angle 0 along the error axis, the target at
/// the rotation vector e of R_target R_nowᵀ (world).
Vec3 track_rotation(const TrackingOptions& o, const Quat& now, const Vec3& w, const Quat& target,
                    const Vec3& target_w, double T) {
  const Vec3 e = rotation_vector(target * glm::inverse(now));
  if (o.law == TrackingLaw::Pd) return e * o.pd_kp + (target_w - w) * o.pd_kv;
  return (6.0 * e - 4.0 * T * w - 2.0 * T * target_w) / (T * T);
}

double flat_foot_height(const Model& m, int foot_segment) {
  double lowest = 0.0;
  for (const auto& v : m.sole)
    if (v.segment == foot_segment) lowest = std::min(lowest, v.point.y);
  return -lowest;
}

}  // namespace

ClipPart limb_clip_part(LimbId limb) {
  switch (limb) {
    case LimbId::RightLeg:
      return ClipPart::RightFoot;
    case LimbId::LeftLeg:
      return ClipPart::LeftFoot;
    case LimbId::RightArm:
      return ClipPart::RightHand;
    case LimbId::LeftArm:
      return ClipPart::LeftHand;
  }
  return ClipPart::Root;
}

TrackingWorkspace::TrackingWorkspace(const Model& model)
    : lookahead_state(BodyState::standing(model)),
      lookahead_kin(model),
      kin(model),
      bias(BodyAcceleration::zero(model)) {
  target.q = target.qd = target.qdd = Eigen::VectorXd::Zero(model.dof_count());
  lookahead.q = lookahead.qd = lookahead.qdd = Eigen::VectorXd::Zero(model.dof_count());
  lookahead_chains.assign(model.segments.size(), 0);
}

namespace {

Mat3 heading_of(const Mat3& orientation) {
  const Vec3 forward = orientation * Vec3(0, 0, 1);
  return axis_rotation(Axis::Y, std::atan2(forward.x, forward.z));
}

}  // namespace

void lay_foot_anchor_flat(const Model& model, LimbId limb, const Vec3& pivot, LimbAnchor& a) {
  if (!a.active || (limb != LimbId::RightLeg && limb != LimbId::LeftLeg)) return;
  const Mat3 flat = heading_of(a.orientation);
  const Mat3 back = flat * glm::transpose(a.orientation);
  a.position = pivot + back * (a.position - pivot);
  a.orientation = flat;
  a.position.y = flat_foot_height(model, model.limb(limb).segments[2]);
}

void update_anchors(const Model& model, const Clip& clip, double t, const Kinematics& kin,
                    TrackingState& tracking) {
  for (int li = 0; li < kLimbCount; ++li) {
    const Limb& limb = model.limbs[li];
    LimbAnchor& a = tracking.anchors[li];
    const bool supporting =
        constraint_at(clip, limb_clip_part(limb.id), t) == Constraint::Supporting;
    if (!supporting) {
      a.active = false;
      continue;
    }
    if (a.active) continue;
    const int end = limb.segments[2];
    const bool foot = limb.id == LimbId::RightLeg || limb.id == LimbId::LeftLeg;
    if (foot) {
      // A foot is anchored only where it meets the ground (an airborne one lands first).
      double lowest = 1e300;
      for (const auto& v : model.sole)
        if (v.segment == end) lowest = std::min(lowest, world_point(kin, end, v.point).y);
      if (lowest > kFootTouchHeight) continue;
    }
    a.active = true;
    a.position = kin.origin[end];
    a.orientation = kin.rotation[end];
    if (foot) {
      a.orientation = heading_of(a.orientation);
      a.position.y = flat_foot_height(model, end);
    }
  }
}

void track_motion(const Model& model, const BodyState& state, const Clip& clip, double t,
                  const TrackingState& tracking, const TrackingOptions& o, TrackingWorkspace& ws,
                  BodyAcceleration& out) {
  track_motion(model, state, clip, t, tracking, o, ws, ws.kin, out);
}

void track_motion(const Model& model, const BodyState& state, const Clip& clip, double t,
                  const TrackingState& tracking, const TrackingOptions& o, TrackingWorkspace& ws,
                  Kinematics& kin, BodyAcceleration& out) {
  const int n = model.dof_count();
  // 1. Every joint DOF on its own Ferguson curve (eq. 2.6).
  for (int d = 0; d < n; ++d) {
    const double te = target_time(clip, kFirstDofCoordinate + d, t, o.min_horizon);
    double v, r, vn = 0.0, rn = 0.0;
    clip_coordinate_at(clip, 3 + d, te, v, r);
    if (o.law == TrackingLaw::Pd) clip_coordinate_at(clip, 3 + d, t + o.min_horizon, vn, rn);
    out.qdd[d] = track_scalar(o, state.q[d], state.qd[d], v, r, horizon(o, clip, t, te), vn, rn);
  }
  // 2. The root: each position coordinate to its own target point; the orientation to the
  // nearest of its three rotation coordinates' target points.
  for (int c = 0; c < 3; ++c) {
    const double te = target_time(clip, c, t, o.min_horizon, o.max_root_horizon);
    double v, r, vn = 0.0, rn = 0.0;
    clip_coordinate_at(clip, c, te, v, r);
    if (o.law == TrackingLaw::Pd) clip_coordinate_at(clip, c, t + o.min_horizon, vn, rn);
    out.root_linear[c] = track_scalar(o, state.root_position[c], state.root_linear_velocity[c], v,
                                      r, horizon(o, clip, t, te), vn, rn);
  }
  double te_rot = clip.t_total;
  for (int c = 0; c < 3; ++c)
    te_rot = std::min(te_rot, target_time(clip, kRootRotationCoordinate + c, t, o.min_horizon,
                                          o.max_root_horizon));
  if (o.law == TrackingLaw::Pd) te_rot = t + o.min_horizon;
  sample_clip(clip, std::max(te_rot, t), ws.target);
  out.root_angular =
      track_rotation(o, state.root_orientation, state.root_angular_velocity,
                     ws.target.root_orientation, ws.target.root_angular_velocity,
                     o.law == TrackingLaw::Pd ? o.min_horizon : horizon(o, clip, t, te_rot));

  // 3. Constrained limbs (2.4.2) through the pelvis and the swivel angle.
  bool any = false;
  for (int li = 0; li < kLimbCount; ++li) {
    const Constraint c = constraint_at(clip, limb_clip_part(model.limbs[li].id), t);
    ws.constrained[li] =
        (c == Constraint::Supporting && tracking.anchors[li].active) || c == Constraint::Spatial;
    any = any || ws.constrained[li];
  }
  if (!any) return;
  // The desired pose a short horizon ahead: swivel targets and spatial end-effector targets.
  const double th = std::min(t + o.limb_horizon, clip.t_total);
  const double T = horizon(o, clip, t, th);
  sample_clip(clip, th, ws.lookahead);
  ws.lookahead_state.root_position = ws.lookahead.root_position;
  ws.lookahead_state.root_orientation = ws.lookahead.root_orientation;
  ws.lookahead_state.root_linear_velocity = ws.lookahead.root_linear_velocity;
  ws.lookahead_state.root_angular_velocity = ws.lookahead.root_angular_velocity;
  ws.lookahead_state.q = ws.lookahead.q;
  ws.lookahead_state.qd = ws.lookahead.qd;
  // Only the constrained limbs' ends, swivels and base frames are read from it below.
  std::fill(ws.lookahead_chains.begin(), ws.lookahead_chains.end(), 0);
  for (int li = 0; li < kLimbCount; ++li)
    if (ws.constrained[li])  // the limb's end up to the root
      for (int s = model.limbs[li].segments[2]; s > 0; s = model.segments[s].parent)
        ws.lookahead_chains[s] = 1;
  forward_kinematics_of_chains(model, ws.lookahead_state, ws.lookahead_chains, ws.lookahead_kin);

  // Bias kinematics: the figure's accelerations with the constrained limbs' q̈ = 0.
  ws.bias.root_linear = out.root_linear;
  ws.bias.root_angular = out.root_angular;
  ws.bias.qdd = out.qdd;
  for (int li = 0; li < kLimbCount; ++li)
    if (ws.constrained[li])
      for (int d : model.limbs[li].dofs) ws.bias.qdd[d] = 0.0;
  cached_forward_kinematics(model, state, kin);
  cached_forward_velocities(model, state, kin);
  cached_forward_accelerations(model, state, ws.bias, kin);

  for (int li = 0; li < kLimbCount; ++li) {
    if (!ws.constrained[li]) continue;
    const Limb& limb = model.limbs[li];
    const int end = limb.segments[2];
    const Vec3 p = kin.origin[end];
    const Vec3 v = kin.linear_velocity[end];
    const Vec3 w = kin.angular_velocity[end];
    Vec3 a, alpha;
    const LimbAnchor& anchor = tracking.anchors[li];
    if (anchor.active) {
      // Supporting: stay on the anchor (the feedback only removes numerical drift).
      a = (anchor.position - p) * o.anchor_stiffness - v * o.anchor_damping;
      const Vec3 e =
          rotation_vector(to_quat(anchor.orientation * glm::transpose(kin.rotation[end])));
      alpha = e * o.anchor_stiffness - w * o.anchor_damping;
    } else {
      // Spatial: a Ferguson curve to the desired end-effector pose at the horizon.
      const Vec3 pt = ws.lookahead_kin.origin[end], vt = ws.lookahead_kin.linear_velocity[end];
      for (int k = 0; k < 3; ++k) a[k] = ferguson_acceleration(p[k], v[k], pt[k], vt[k], T);
      alpha =
          track_rotation(o, to_quat(kin.rotation[end]), w, to_quat(ws.lookahead_kin.rotation[end]),
                         ws.lookahead_kin.angular_velocity[end], T);
    }
    const double sw = limb_swivel(model, limb.id, kin);
    const double swd = limb_swivel_rate(model, limb.id, state, kin);
    const double sw_t =
        sw + std::remainder(limb_swivel(model, limb.id, ws.lookahead_kin) - sw, 2 * M_PI);
    const double swd_t = limb_swivel_rate(model, limb.id, ws.lookahead_state, ws.lookahead_kin);
    const double sw_acc = ferguson_acceleration(sw, swd, sw_t, swd_t, T);
    std::array<double, 7> qdd{};
    limb_ik_acceleration(model, limb.id, state, kin, a, alpha, sw_acc, qdd);
    for (int i = 0; i < 7; ++i) out.qdd[limb.dofs[i]] = qdd[i];
  }
}

}  // namespace kinedyn
