#include "core/reaction/reaction_generator.hpp"

#include "core/reaction/root_motion_conditions.hpp"

namespace kinedyn {

ReactionState::ReactionState(const Model& model) : recovery(model.dof_count()) {}

Vec3 root_facing(const BodyState& s) {
  const Vec3 z = s.root_orientation * Vec3(0.0, 0.0, 1.0);
  const Vec3 h(z.x, 0.0, z.z);
  return glm::length(h) > 1e-9 ? glm::normalize(h) : Vec3(0.0, 0.0, 1.0);
}

Vec3 root_spatial_velocity(const CharacterSimulation& sim) {
  Vec3 v = sim.body.root_linear_velocity;
  if (sim.regime == SupportRegime::Tipping)
    v += glm::cross(sim.tip_velocity, sim.body.root_position - sim.tip_pivot);
  return v;
}

namespace {

glm::dvec2 ground(const Vec3& p) { return {p.x, p.z}; }

void start(ReactionState& st, ReactionDecision& d, ReactionKind kind) {
  d.kind = kind;
  st.active = kind;
  st.active_time = 0.0;
  reset(st.recovery);
}

}  // namespace

ReactionDecision check_reactions(const Model& /*model*/, const ReactionSettings& s,
                                 const CharacterSimulation& sim, const SimulationWorkspace& ws,
                                 double dt, ReactionState& st) {
  ReactionDecision d;
  const Vec3 v = root_spatial_velocity(sim);
  st.root_acceleration =
      st.has_previous && dt > 0.0 ? (v - st.previous_root_velocity) / dt : Vec3(0.0);
  st.previous_root_velocity = v;
  st.has_previous = true;
  st.active_time += dt;
  d.speed = glm::length(v);
  d.acceleration = glm::length(st.root_acceleration);
  if (!sim.fell) st.support_lost = false;  // standing again: a later loss is a new fall
  if (st.active == ReactionKind::Fall) return d;

  const LimbAnchor& right = sim.tracking.anchors[static_cast<int>(LimbId::RightLeg)];
  const LimbAnchor& left = sim.tracking.anchors[static_cast<int>(LimbId::LeftLeg)];
  const bool both_feet = right.active && left.active;
  const Vec3 facing = root_facing(sim.body);
  const ReactionKind motion = root_motion_reaction(s, v, st.root_acceleration, both_feet);
  const bool lost = sim.fell && !st.support_lost;
  if (motion == ReactionKind::Fall || lost) {
    st.support_lost |= sim.fell;
    d.support_lost = lost && motion != ReactionKind::Fall;
    d.fall = fall_direction(v, facing);
    start(st, d, ReactionKind::Fall);
    return d;
  }
  if (st.active != ReactionKind::None) return d;

  if (motion == ReactionKind::ProtectiveStep) {
    d.flying = flying_foot(ground(right.position), ground(left.position), ws.diagnostics.zmp);
    const LimbAnchor& base = d.flying == Foot::Right ? left : right;
    const LimbAnchor& fly = d.flying == Foot::Right ? right : left;
    d.step =
        protective_step_targets(s, sim.body.root_position, v, base.position, fly.position, facing);
    start(st, d, ReactionKind::ProtectiveStep);
    return d;
  }
  // Rocking on the edge of its soles (the simulator's Tipping regime) the figure's joints are
  // stressed by the rotation about the edge, not by a target they cannot follow: whether it
  // comes back down or falls is the simulator's (Figure 2.3) and eqs. 3.6/3.9's to say, and a
  // recovery action generated from the tipped posture would step from where the figure is not.
  if (sim.regime == SupportRegime::Tipping) {
    reset(st.recovery);
    return d;
  }
  d.recovery_dof = update_recovery_monitor(s, ws.diagnostics.stress, dt, st.recovery);
  if (d.recovery_dof >= 0) start(st, d, ReactionKind::Recovery);
  return d;
}

void finish_reaction(ReactionState& st) {
  st.active = ReactionKind::None;
  st.active_time = 0.0;
  reset(st.recovery);
}

}  // namespace kinedyn
