#include "core/synth/connective_action.hpp"

#include <algorithm>
#include <cmath>

#include "core/kinematics/limb_ik.hpp"
#include "core/synth/hermite.hpp"

namespace kinedyn::synth {

namespace {

ClipPart foot_part(int leg) { return leg == 0 ? ClipPart::RightFoot : ClipPart::LeftFoot; }
ClipPart limb_part(int limb) { return static_cast<ClipPart>(limb + 1); }

double heading_of(const Mat3& r) {
  const Vec3 f = r * Vec3(0, 0, 1);
  return std::atan2(f.x, f.z);
}

/// The point of the base foot's sole (shrunk by `margin`) closest to `target`, on the ground
/// plane: the sole's rectangle in the foot's heading frame (the foot is flat on its support).
Vec3 closest_on_sole(const Model& m, const Kinematics& k, int foot_segment, const Vec3& target,
                     double margin) {
  const double h = heading_of(k.rotation[foot_segment]);
  const double c = std::cos(h), s = std::sin(h);
  const Vec3 o = k.origin[foot_segment];
  // Heading frame: forward (s, 0, c), left (c, 0, −s).
  double fmin = 1e9, fmax = -1e9, lmin = 1e9, lmax = -1e9;
  for (const SoleVertex& v : m.sole) {
    if (v.segment != foot_segment && m.segments[v.segment].parent != foot_segment) continue;
    const Vec3 p = world_point(k, v.segment, v.point) - o;
    const double f = p.x * s + p.z * c, l = p.x * c - p.z * s;
    fmin = std::min(fmin, f), fmax = std::max(fmax, f), lmin = std::min(lmin, l),
    lmax = std::max(lmax, l);
  }
  if (fmin > fmax) return Vec3(o.x, 0.0, o.z);
  auto shrink = [margin](double& lo, double& hi) {
    const double mid = 0.5 * (lo + hi), half = std::max(0.0, 0.5 * (hi - lo) - margin);
    lo = mid - half, hi = mid + half;
  };
  shrink(fmin, fmax);
  shrink(lmin, lmax);
  const Vec3 d = target - o;
  const double f = std::clamp(d.x * s + d.z * c, fmin, fmax),
               l = std::clamp(d.x * c - d.z * s, lmin, lmax);
  return Vec3(o.x + f * s + l * c, 0.0, o.z + f * c - l * s);
}

Quat nlerp_slerp(const Quat& a, const Quat& b, double u) {
  Quat bb = glm::dot(a, b) < 0 ? -b : b;
  return glm::normalize(glm::slerp(a, bb, u));
}

double angle_between(const Quat& a, const Quat& b) {
  return glm::length(rotation_vector(glm::inverse(a) * b));
}

void set_interval(Clip& c, ClipPart part, double begin, double end, Constraint kind) {
  if (!(end > begin)) return;
  auto& tl = c.constraints[static_cast<int>(part)];
  if (!tl.empty() && tl.back().kind == kind && std::abs(tl.back().end - begin) < 1e-12) {
    tl.back().end = end;
    return;
  }
  tl.push_back({begin, end, kind});
}

bool has_sole(const Model& m, int foot_segment) {
  for (const SoleVertex& v : m.sole)
    if (v.segment == foot_segment || m.segments[v.segment].parent == foot_segment) return true;
  return false;
}

}  // namespace

int connective_frame_bound(const ConnectiveOptions& o) {
  // As the duration is rounded up to whole frames below, plus the frame at t = 0.
  return std::max(1, static_cast<int>(std::ceil(o.max_duration / o.frame_time - 1e-9))) + 1;
}

ConnectiveWorkspace::ConnectiveWorkspace(const Model& model)
    : kin_from(model),
      kin_to(model),
      kin(model),
      build(connective_frame_bound()),
      pose(BodyState::standing(model)),
      v_limit(Eigen::VectorXd::Zero(model.dof_count())) {
  forward_kinematics(model, pose, kin);
  for (int leg = 0; leg < 2; ++leg) ankle_height[leg] = kin.origin[model.limbs[leg].segments[2]].y;
}

ConnectiveResult generate_connective_action(const Model& model, const ConnectiveInput& in,
                                            const ConnectiveOptions& o, ConnectiveWorkspace& ws,
                                            Clip& out) {
  ConnectiveResult r;
  const int n = model.dof_count();
  if (in.from.q.size() != n || in.to.q.size() != n || in.from.qd.size() != n ||
      in.to.qd.size() != n) {
    r.reason = RejectReason::InvalidRequest;
    r.message = "connective action: a posture does not have the model's DOF count";
    return r;
  }
  if (!is_finite(in.from.root_position) || !is_finite(in.to.root_position) ||
      !in.from.q.allFinite() || !in.to.q.allFinite() || !in.from.qd.allFinite() ||
      !in.to.qd.allFinite() || !is_finite(in.from.root_linear_velocity) ||
      !is_finite(in.to.root_linear_velocity)) {
    r.reason = RejectReason::InvalidRequest;
    r.message = "connective action: a posture is NaN or Inf";
    return r;
  }
  if (!(o.frame_time > 0) || !(o.c_angular > 0) || !(o.c_spatial > 0) ||
      !(o.max_duration >= o.min_duration) || !is_finite(o.max_duration)) {
    r.reason = RejectReason::InvalidRequest;
    r.message =
        "connective action: frame_time, c_angular and c_spatial must be > 0, max_duration finite "
        "and >= min_duration";
    return r;
  }
  forward_kinematics(model, in.from, ws.kin_from);
  forward_kinematics(model, in.to, ws.kin_to);
  forward_velocities(model, in.from, ws.kin_from);
  forward_velocities(model, in.to, ws.kin_to);

  // Base and flying foot (3.4.3): the base foot is supporting at both ends and stays put.
  auto supporting_both = [&](int leg) {
    const int p = static_cast<int>(foot_part(leg));
    return in.from_constraints[p] == Constraint::Supporting &&
           in.to_constraints[p] == Constraint::Supporting;
  };
  auto foot_move = [&](int leg) {
    const int seg = model.limbs[leg].segments[2];
    return glm::length(ws.kin_to.origin[seg] - ws.kin_from.origin[seg]);
  };
  int base = in.base_limb, flying = in.flying_limb;
  if (base >= 0 && (base > 1 || !has_sole(model, model.limbs[base].segments[2]))) {
    r.reason = RejectReason::InvalidRequest;
    r.message = "connective action: the base limb must be a foot";
    return r;
  }
  if (base < 0) {
    const bool s0 = supporting_both(0), s1 = supporting_both(1);
    if (s0 && s1)
      base = foot_move(0) <= foot_move(1) ? 0 : 1;
    else if (s0)
      base = 0;
    else if (s1)
      base = 1;
  }
  if (base < 0) {
    bool any = false;
    for (int p = 0; p < kClipPartCount; ++p)
      any |= in.from_constraints[p] == Constraint::Supporting &&
             in.to_constraints[p] == Constraint::Supporting;
    if (!any) {
      r.reason = RejectReason::NoCommonSupport;
      r.message = "connective action: no limb is supporting at both ends (3.4.3)";
      return r;
    }
  }
  if (flying < 0 && base >= 0) {
    const int other = 1 - base;
    if (!supporting_both(other) || foot_move(other) > o.move_threshold) flying = other;
  }
  if (flying >= 0 && (flying > 1 || flying == base)) {
    r.reason = RejectReason::InvalidRequest;
    r.message = "connective action: the flying limb must be the other foot";
    return r;
  }
  r.base_limb = base;
  r.flying_limb = flying;

  // Velocity bounds (eq. 3.5): max(terminal velocity of the current action, the next action's
  // maximum, C).
  const VelocityProfile* next = in.next;
  for (int d = 0; d < n; ++d)
    ws.v_limit[d] = std::max({std::abs(in.from.qd[d]), next ? next->joint[d] : 0.0, o.c_angular});
  const double v_root = std::max(
      {glm::length(in.from.root_linear_velocity), next ? next->root_linear : 0.0, o.c_spatial});
  const double w_root = std::max(
      {glm::length(in.from.root_angular_velocity), next ? next->root_angular : 0.0, o.c_angular});

  // Joints that the legs' IK does not drive are interpolated.
  auto ik_driven = [&](int d) {
    for (int leg = 0; leg < 2; ++leg) {
      if (leg != base && leg != flying && !(base >= 0 && supporting_both(leg))) continue;
      for (int k : model.limbs[leg].dofs)
        if (k == d) return true;
    }
    return false;
  };
  for (int d = 0; d < n; ++d) {
    if (ik_driven(d)) continue;
    const double T =
        hermite_duration(in.to.q[d] - in.from.q[d], in.from.qd[d], in.to.qd[d], ws.v_limit[d]);
    if (T > r.joint_duration) r.joint_duration = T, r.limiting_dof = d;
  }
  const double T_rot =
      1.5 * angle_between(in.from.root_orientation, in.to.root_orientation) / w_root;

  // Keyframes of the root and the flying foot (Figure 3.4).
  const Vec3 root_a = in.from.root_position, root_d = in.to.root_position;
  Vec3 root_b = root_a, foot_a(0.0), foot_c(0.0), foot_d(0.0);
  Mat3 foot_ra(1.0), foot_rd(1.0);
  double T_ab = 0, T_bc = 0, T_cd = 0;
  if (flying >= 0) {
    const int fseg = model.limbs[flying].segments[2], bseg = model.limbs[base].segments[2];
    foot_a = ws.kin_from.origin[fseg];
    foot_d = ws.kin_to.origin[fseg];
    foot_ra = ws.kin_from.rotation[fseg];
    foot_rd = ws.kin_to.rotation[fseg];
    const Vec3 over = closest_on_sole(model, ws.kin_from, bseg, foot_a, o.polygon_margin);
    root_b = Vec3(over.x, std::min(root_a.y, root_d.y) - o.root_mid_drop, over.z);
    const double foot_y = std::max(foot_a.y, foot_d.y) + o.foot_lift;
    const double D = glm::length(root_d - foot_d), dy = root_b.y - foot_y;
    Vec3 dir(foot_d.x - root_b.x, 0.0, foot_d.z - root_b.z);
    const double reach = glm::length(dir);
    const double dh = std::min(std::sqrt(std::max(0.0, D * D - dy * dy)), reach);
    dir = reach > 1e-9 ? dir / reach : Vec3(0.0);
    foot_c = Vec3(root_b.x + dir.x * dh, foot_y, root_b.z + dir.z * dh);
    T_ab = hermite_duration(root_b - root_a, in.from.root_linear_velocity, Vec3(0.0), v_root);
    const double v_foot = std::max({glm::length(ws.kin_from.linear_velocity[fseg]),
                                    next ? next->limb[flying] : 0.0, o.c_spatial});
    T_bc = hermite_duration(foot_c - foot_a, Vec3(0.0), Vec3(0.0), v_foot);
    T_cd =
        std::max(hermite_duration(root_d - root_b, Vec3(0.0), in.to.root_linear_velocity, v_root),
                 hermite_duration(foot_d - foot_c, Vec3(0.0), Vec3(0.0), v_foot));
    r.root_duration =
        T_ab + hermite_duration(root_d - root_b, Vec3(0.0), in.to.root_linear_velocity, v_root);
    r.foot_duration = T_bc + hermite_duration(foot_d - foot_c, Vec3(0.0), Vec3(0.0), v_foot);
  } else {
    T_ab = hermite_duration(root_d - root_a, in.from.root_linear_velocity,
                            in.to.root_linear_velocity, v_root);
    r.root_duration = T_ab;
  }
  r.root_duration = std::max(r.root_duration, T_rot);
  const double phases = T_ab + T_bc + T_cd;
  double T = std::max({r.joint_duration, r.root_duration, phases, o.min_duration});
  if (!(T <= o.max_duration + 1e-9)) {
    // Refused, not shortened: a faster motion would break eq. 3.5's velocity bounds.
    r.reason = RejectReason::Unreachable;
    r.message =
        "connective action: eq. 3.5 needs longer than its bound (ConnectiveOptions::max_duration, "
        "4 s by default): the postures are too far apart";
    r.duration = T;
    return r;
  }
  const int frames = std::max(1, static_cast<int>(std::ceil(T / o.frame_time - 1e-9)));
  T = frames * o.frame_time;
  // The phases share the whole duration in proportion (slower keeps every bound).
  const double scale = phases > 0 ? T / phases : 0.0;
  if (flying >= 0) {
    if (phases > 0) {
      T_ab *= scale, T_bc *= scale, T_cd = T - T_ab - T_bc;
    } else {
      T_ab = 0, T_bc = 0.5 * T, T_cd = 0.5 * T;
    }
  } else {
    T_ab = T;
  }
  r.duration = T;
  r.key_times = {0.0, T_ab, T_ab + T_bc, T};
  r.landing_time = T;

  // Frames.
  out.name = "connective";
  out.source = "generated";
  out.model = model.name;
  out.dof_names.resize(n);
  for (int d = 0; d < n; ++d) out.dof_names[d] = model.dofs[d].name;
  out.frame_time = o.frame_time;
  out.frame_count = frames + 1;
  out.t_total = T;
  out.t_init = flying >= 0 ? r.landing_time : T / 3;
  out.t_term = 0.0;
  out.loop = false;
  out.import_report.clear();
  for (auto& tl : out.constraints) tl.clear();
  out.root_position.resize(out.frame_count);
  out.root_orientation.resize(out.frame_count);
  if (out.joint_angles.rows() != out.frame_count || out.joint_angles.cols() != n)
    out.joint_angles.resize(out.frame_count, n);

  // Swivel angles at both ends, interpolated for the IK-driven legs.
  std::array<double, 2> sw_from{}, sw_to{};
  for (int leg = 0; leg < 2; ++leg) {
    sw_from[leg] = limb_swivel(model, static_cast<LimbId>(leg), ws.kin_from);
    sw_to[leg] = limb_swivel(model, static_cast<LimbId>(leg), ws.kin_to);
  }
  bool reachable = true;
  BodyState& p = ws.pose;
  const Quat foot_qa = to_quat(foot_ra), foot_qd = to_quat(foot_rd);
  for (int f = 0; f < out.frame_count; ++f) {
    const double t = std::min(f * o.frame_time, T);
    {
      // The Hermite basis once per frame (every joint shares s = t / T).
      const double s1 = std::clamp(t / T, 0.0, 1.0), s2 = s1 * s1, s3 = s2 * s1;
      const double h00 = 2 * s3 - 3 * s2 + 1, h10 = (s3 - 2 * s2 + s1) * T, h01 = -2 * s3 + 3 * s2,
                   h11 = (s3 - s2) * T;
      const double *q0 = in.from.q.data(), *q1 = in.to.q.data(), *v0 = in.from.qd.data(),
                   *v1 = in.to.qd.data();
      double* q = p.q.data();
      for (int d = 0; d < n; ++d) q[d] = h00 * q0[d] + h10 * v0[d] + h01 * q1[d] + h11 * v1[d];
    }
    Vec3 root;
    if (flying >= 0) {
      if (t <= r.key_times[1])
        root = hermite(root_a, root_b, in.from.root_linear_velocity, Vec3(0.0), T_ab, t);
      else if (t <= r.key_times[2])
        root = root_b;
      else
        root = hermite(root_b, root_d, Vec3(0.0), in.to.root_linear_velocity, T_cd,
                       t - r.key_times[2]);
    } else {
      root =
          hermite(root_a, root_d, in.from.root_linear_velocity, in.to.root_linear_velocity, T, t);
    }
    p.root_position = root;
    p.root_orientation =
        nlerp_slerp(in.from.root_orientation, in.to.root_orientation, smoothstep(t, T));
    const Mat3 root_r = to_mat3(p.root_orientation);
    for (int leg = 0; leg < 2; ++leg) {
      const bool held = leg == base || (leg != flying && base >= 0 && supporting_both(leg));
      if (!held && leg != flying) continue;
      const Limb& limb = model.limbs[leg];
      const int seg = limb.segments[2];
      LimbTarget target;
      if (held) {
        target.position = ws.kin_from.origin[seg];
        target.orientation = ws.kin_from.rotation[seg];
      } else if (t <= r.key_times[1]) {
        target.position = foot_a;
        target.orientation = foot_ra;
      } else {
        if (t <= r.key_times[2])
          target.position = hermite(foot_a, foot_c, Vec3(0.0), Vec3(0.0), T_bc, t - r.key_times[1]);
        else
          target.position = hermite(foot_c, foot_d, Vec3(0.0), Vec3(0.0), T_cd, t - r.key_times[2]);
        const double u = smoothstep(t - r.key_times[1], T - r.key_times[1]);
        target.orientation = to_mat3(nlerp_slerp(foot_qa, foot_qd, u));
      }
      target.swivel = sw_from[leg] + (sw_to[leg] - sw_from[leg]) * smoothstep(t, T);
      // The legs hang from the pelvis: the root's pose is their base.
      const LimbIkResult ik = solve_limb_ik(model, limb.id, root_r, root, target);
      reachable &= ik.reachable;
      for (int i = 0; i < 7; ++i) p.q[limb.dofs[i]] = ik.angles[i];
    }
    out.root_position[f] = p.root_position;
    out.root_orientation[f] = p.root_orientation;
    out.joint_angles.row(f) = p.q.transpose();
  }
  (void)reachable;  // a leg at full stretch is given its closest pose (the tracker copes)

  // Constraints.
  const int root_p = static_cast<int>(ClipPart::Root);
  set_interval(out, ClipPart::Root, 0.0, T, in.from_constraints[root_p]);
  for (int leg = 0; leg < 2; ++leg) {
    const ClipPart part = foot_part(leg);
    if (leg == base || (leg != flying && base >= 0 && supporting_both(leg))) {
      set_interval(out, part, 0.0, T, Constraint::Supporting);
    } else if (leg == flying) {
      const bool starts_supporting =
          in.from_constraints[static_cast<int>(part)] == Constraint::Supporting;
      if (starts_supporting && r.key_times[1] > 0)
        set_interval(out, part, 0.0, r.key_times[1], Constraint::Supporting);
      set_interval(out, part, starts_supporting ? r.key_times[1] : 0.0, T, Constraint::Spatial);
    } else {
      const Constraint c = in.from_constraints[static_cast<int>(part)];
      set_interval(out, part, 0.0, T, c == Constraint::Supporting ? Constraint::Spatial : c);
    }
  }
  for (int hand = 2; hand < 4; ++hand) {
    const Constraint c = in.from_constraints[static_cast<int>(limb_part(hand))];
    set_interval(out, limb_part(hand), 0.0, T,
                 c == Constraint::Supporting ? Constraint::Spatial : c);
  }
  if (o.build) build_clip(out, ws.build);
  r.ok = true;
  return r;
}

bool step_terminal_posture(const Model& model, const BodyState& current,
                           const BodyState& upper_body, LimbId flying_leg,
                           const Vec3& root_position, const Quat& root_orientation,
                           const Vec3& foot_position, double foot_heading, ConnectiveWorkspace& ws,
                           BodyState& out) {
  const int fl = static_cast<int>(flying_leg);
  if (fl > 1) return false;
  forward_kinematics(model, current, ws.kin_from);
  out = upper_body;
  out.root_position = root_position;
  out.root_orientation = root_orientation;
  out.root_linear_velocity = Vec3(0.0);
  out.root_angular_velocity = Vec3(0.0);
  out.qd.setZero();
  const Mat3 root_r = to_mat3(root_orientation);
  bool ok = true;
  for (int leg = 0; leg < 2; ++leg) {
    const Limb& limb = model.limbs[leg];
    const int seg = limb.segments[2];
    LimbTarget t;
    if (leg == fl) {
      t.position = Vec3(foot_position.x, ws.ankle_height[leg], foot_position.z);
      t.orientation = axis_rotation(Axis::Y, foot_heading);
    } else {
      t.position = ws.kin_from.origin[seg];
      t.orientation = ws.kin_from.rotation[seg];
    }
    t.swivel = limb_swivel(model, limb.id, ws.kin_from);
    const LimbIkResult ik = solve_limb_ik(model, limb.id, root_r, root_position, t);
    ok &= ik.reachable;
    for (int i = 0; i < 7; ++i) out.q[limb.dofs[i]] = ik.angles[i];
  }
  return ok;
}

}  // namespace kinedyn::synth
