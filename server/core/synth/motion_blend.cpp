#include "core/synth/motion_blend.hpp"

#include <algorithm>
#include <cmath>

#include "core/kinematics/limb_ik.hpp"
#include "core/synth/hermite.hpp"

namespace kinedyn::synth {

namespace {

ClipPart limb_part(int li) { return static_cast<ClipPart>(li + 1); }

Quat slerp_short(const Quat& a, const Quat& b, double u) {
  return glm::normalize(glm::slerp(a, glm::dot(a, b) < 0 ? -b : b, u));
}

void to_state(const ClipSample& s, BodyState& out) {
  out.root_position = s.root_position;
  out.root_orientation = s.root_orientation;
  out.q = s.q;
}

/// The end of the constraint interval of `part` that contains t.
double interval_end(const Clip& c, ClipPart part, double t) {
  for (const ConstraintInterval& iv : c.constraints[static_cast<int>(part)])
    if (t >= iv.begin && t < iv.end) return iv.end;
  return c.t_total;
}

struct Hold {
  bool active = false;  // B keeps the limb supporting (or is being released)
  bool releasing = false;
  double release_t0 = 0.0, release_T = 0.0;
  Vec3 position{0.0};  // where A left the end effector (updated while t1 < hold_until)
  Mat3 orientation{1.0};
  Vec3 offset{0.0};  // held − B's end effector when B lifts it
  Quat turn{1.0, 0.0, 0.0, 0.0};
};

}  // namespace

BlendWorkspace::BlendWorkspace(const Model& model)
    : pa(BodyState::standing(model)),
      pb(BodyState::standing(model)),
      p(BodyState::standing(model)),
      ka(model),
      kb(model),
      k(model) {
  a.q = a.qd = a.qdd = Eigen::VectorXd::Zero(model.dof_count());
  b.q = b.qd = b.qdd = Eigen::VectorXd::Zero(model.dof_count());
}

double blend_weight(const BlendParams& bp, double t2) {
  const double t1 = bp.start + t2;
  const double w1 = bp.fade > 0 ? std::clamp((bp.fade_end - t1) / bp.fade, 0.0, 1.0)
                                : (t1 < bp.fade_end ? 1.0 : 0.0);
  const double w2 = bp.t_init > 0 ? std::clamp(t2 / bp.t_init, 0.0, 1.0) : 1.0;
  return w1 + w2 > 0 ? w2 / (w1 + w2) : 1.0;
}

void bake_blend(const Model& model, const Clip& a, const Action& action, const Placement2D& pl,
                const BlendParams& bp, BlendWorkspace& ws, Clip& out) {
  ClipBuildScratch build;
  bake_blend(model, a, action, pl, bp, ws, out, build);
}

void bake_blend(const Model& model, const Clip& a, const Action& action, const Placement2D& pl,
                const BlendParams& bp, BlendWorkspace& ws, Clip& out, ClipBuildScratch& build) {
  const Clip& b = action.clip;
  const int n = model.dof_count();
  const double dt = bp.frame_time;
  const int frames = std::max(2, static_cast<int>(std::lround(b.t_total / dt)) + 1);

  out.name = action.name;
  out.source = action.source;
  out.model = b.model;
  out.dof_names = b.dof_names;
  out.loop = false;
  out.frame_time = dt;
  out.frame_count = frames;
  out.t_total = (frames - 1) * dt;
  out.t_init = std::min(b.t_init, out.t_total);
  out.t_term = std::min(b.t_term, out.t_total);
  out.import_report.clear();
  for (int p = 0; p < kClipPartCount; ++p) {
    out.constraints[p] = b.constraints[p];
    // B's frames are resampled to whole frames of dt: its timeline ends where they do.
    if (!out.constraints[p].empty()) out.constraints[p].back().end = out.t_total;
    auto& tl = out.constraints[p];
    tl.erase(std::remove_if(tl.begin(), tl.end(),
                            [](const ConstraintInterval& iv) { return !(iv.end > iv.begin); }),
             tl.end());
  }
  out.root_position.resize(frames);
  out.root_orientation.resize(frames);
  if (out.joint_angles.rows() != frames || out.joint_angles.cols() != n)
    out.joint_angles.resize(frames, n);

  // Where A leaves each limb that B keeps supporting (Figure 3.3 (a)).
  std::array<Hold, kLimbCount> hold{};
  const double t_hold = std::clamp(bp.hold_until, 0.0, a.t_total);
  sample_clip(a, t_hold, ws.a);
  to_state(ws.a, ws.pa);
  forward_kinematics(model, ws.pa, ws.ka);
  for (int li = 0; li < kLimbCount; ++li) {
    const ClipPart part = limb_part(li);
    hold[li].active = constraint_at(b, part, 0.0) == Constraint::Supporting &&
                      constraint_at(a, part, t_hold) == Constraint::Supporting;
    const int seg = model.limbs[li].segments[2];
    hold[li].position = ws.ka.origin[seg];
    hold[li].orientation = ws.ka.rotation[seg];
  }

  for (int f = 0; f < frames; ++f) {
    const double t2 = std::min(f * dt, b.t_total), t1 = bp.start + t2;
    const double alpha = blend_weight(bp, t2);
    sample_clip(b, t2, ws.b);
    placed_state(ws.b, pl, ws.pb);
    bool any_hold = false;
    for (const Hold& h : hold) any_hold |= h.active;
    if (alpha >= 1.0 && !any_hold) {  // B alone
      out.root_position[f] = ws.pb.root_position;
      out.root_orientation[f] = ws.pb.root_orientation;
      out.joint_angles.row(f) = ws.pb.q.transpose();
      continue;
    }
    forward_kinematics(model, ws.pb, ws.kb);
    const bool need_a = alpha < 1.0 || t1 < t_hold;
    if (need_a) {
      sample_clip(a, std::min(t1, a.t_total), ws.a);
      to_state(ws.a, ws.pa);
      forward_kinematics(model, ws.pa, ws.ka);
    }
    // Root and every joint angle (eq. 3.2); limbs under spatial or supporting constraints are
    // replaced by IK below.
    BodyState& p = ws.p;
    if (alpha >= 1.0) {
      p.root_position = ws.pb.root_position;
      p.root_orientation = ws.pb.root_orientation;
      p.q = ws.pb.q;
    } else {
      p.root_position = ws.pa.root_position + (ws.pb.root_position - ws.pa.root_position) * alpha;
      p.root_orientation = slerp_short(ws.pa.root_orientation, ws.pb.root_orientation, alpha);
      p.q = ws.pa.q + (ws.pb.q - ws.pa.q) * alpha;
    }
    bool base_known = false;
    for (int li = 0; li < kLimbCount; ++li) {
      const Limb& limb = model.limbs[li];
      const int seg = limb.segments[2];
      const ClipPart part = limb_part(li);
      const Constraint cb = constraint_at(b, part, t2);
      Hold& h = hold[li];
      LimbTarget target;
      const Vec3 pb_end = ws.kb.origin[seg];
      const Mat3 rb_end = ws.kb.rotation[seg];
      const double sw_b = limb_swivel(model, limb.id, ws.kb);
      const double sw_a = need_a ? limb_swivel(model, limb.id, ws.ka) : sw_b;
      target.swivel = sw_a + (sw_b - sw_a) * alpha;
      if (h.active) {
        if (t1 < t_hold && need_a) {  // A still moves it: follow A until A leaves it
          h.position = ws.ka.origin[seg];
          h.orientation = ws.ka.rotation[seg];
        }
        if (!h.releasing && cb != Constraint::Supporting) {
          // B lifts the limb: from here on B's trajectory, displaced by where the limb was held
          // relative to B's own lift-off pose, the displacement fading out.
          h.releasing = true;
          h.release_t0 = t2;
          h.release_T = std::min(interval_end(b, part, t2) - t2, bp.release_blend);
          h.offset = h.position - pb_end;
          h.turn = to_quat(h.orientation) * glm::inverse(to_quat(rb_end));
        }
        if (h.releasing) {
          const double beta = smoothstep(t2 - h.release_t0, h.release_T);
          target.position = pb_end + h.offset * (1.0 - beta);
          target.orientation =
              to_mat3(slerp_short(h.turn, Quat(1.0, 0.0, 0.0, 0.0), beta)) * rb_end;
          if (beta >= 1.0) h.active = false;
        } else {
          target.position = h.position;
          target.orientation = h.orientation;
        }
        // B's own limb where the held pose is B's (no IK noise).
        if (alpha >= 1.0 && glm::length(target.position - pb_end) < 1e-7 &&
            glm::length(glm::dvec3(target.orientation[0] - rb_end[0])) < 1e-7 &&
            glm::length(glm::dvec3(target.orientation[2] - rb_end[2])) < 1e-7)
          continue;
      } else if (cb == Constraint::Spatial && alpha < 1.0) {
        target.position = ws.ka.origin[seg] + (pb_end - ws.ka.origin[seg]) * alpha;
        target.orientation =
            to_mat3(slerp_short(to_quat(ws.ka.rotation[seg]), to_quat(rb_end), alpha));
      } else {
        continue;  // angular (blended angles), or B alone
      }
      if (!base_known) {
        forward_kinematics(model, p, ws.k);  // the base segments' poses (pelvis, chest)
        base_known = true;
      }
      const LimbIkResult ik = solve_limb_ik(model, limb.id, ws.k.rotation[limb.base_segment],
                                            ws.k.origin[limb.base_segment], target);
      for (int i = 0; i < 7; ++i) p.q[limb.dofs[i]] = ik.angles[i];
    }
    out.root_position[f] = p.root_position;
    out.root_orientation[f] = p.root_orientation;
    out.joint_angles.row(f) = p.q.transpose();
  }
  build_clip(out, build);
}

}  // namespace kinedyn::synth
