#include "core/reaction/reaction_scene.hpp"

#include "core/common/error.hpp"
#include "core/math/rotation.hpp"
#include "core/motion/clip_state.hpp"

namespace kinedyn {

namespace {

struct Figure {
  explicit Figure(const Model& m, double longest)
      : sim(m), sim_ws(m), synth(m, longest), synth_ws(m), state(m), ws(m), kin(m) {}
  CharacterSimulation sim;
  SimulationWorkspace sim_ws;
  synth::SynthesizerState synth;
  synth::SynthesizerWorkspace synth_ws;
  ReactionState state;
  ReactionProgress progress;
  ReactionWorkspace ws;
  Kinematics kin;
  ClipSample sample;
};

/// Moves the first action to the figure's place (a placement of its root in the ground plane).
void place_first(const SceneFigure& f, synth::SynthesizerState& s) {
  Clip& c = s.motion[s.active];
  const Vec3 start = c.root_position.front();
  synth::Placement2D p;
  p.yaw = f.heading;
  const Vec3 moved = p.rotation() * start;
  p.offset = Vec3(f.position.x - moved.x, 0.0, f.position.z - moved.z);
  for (int i = 0; i < c.frame_count; ++i) {
    c.root_position[i] = p.apply(c.root_position[i]);
    c.root_orientation[i] = p.apply(c.root_orientation[i]);
  }
  build_clip(c);
  s.placement = p;
}

std::string reason_text(synth::RejectReason r) { return synth::reason_code(r); }

}  // namespace

SceneRun run_reaction_scene(const Model& model, const SceneInput& in) {
  if (in.figures.empty()) throw Error("reaction scene: no figures");
  if (in.frames < 0) throw Error("reaction scene: frames must be >= 0");
  validate(in.reactions);
  double longest = 0.0;
  for (size_t i = 0; i < in.figures.size(); ++i) {
    const SceneFigure& f = in.figures[i];
    if (!f.first)
      throw Error("reaction scene: figure " + std::to_string(i) + " has no first action");
    if (!is_finite(f.position) || !is_finite(f.heading))
      throw Error("reaction scene: figure " + std::to_string(i) + " has a non-finite placement");
    longest = std::max(longest, f.first->clip.t_total);
    for (const SceneRequest& r : f.requests) {
      if (!r.action)
        throw Error("reaction scene: a request of figure " + std::to_string(i) + " has no action");
      longest = std::max(longest, r.action->clip.t_total);
    }
    for (const SceneImpulse& p : f.impulses)
      if (p.segment < 0 || p.segment >= model.segment_count() || !is_finite(p.impulse) ||
          !is_finite(p.local_point))
        throw Error("reaction scene: an impulse of figure " + std::to_string(i) +
                    " has a bad segment, point or vector");
  }
  if (in.prepared)
    for (const auto* a : {&in.prepared->fall_backward, &in.prepared->fall_forward,
                          &in.prepared->stand_up_from_back, &in.prepared->stand_up_from_front})
      if (*a) longest = std::max(longest, (*a)->clip.t_total);
  longest += 4.0;  // room for blends and connective actions in front of an action

  std::vector<std::unique_ptr<Figure>> figs;
  for (const SceneFigure& f : in.figures) {
    auto g = std::make_unique<Figure>(model, longest);
    start_synthesizer(model, g->synth, g->synth_ws, f.first, g->sim.motion_time, in.synthesizer);
    place_first(f, g->synth);
    g->sample = ClipSample::for_clip(synth::target_motion(g->synth));
    sample_clip(synth::target_motion(g->synth), 0.0, g->sample);
    assign_state(g->sample, g->sim.body);
    figs.push_back(std::move(g));
  }

  SceneRun run;
  run.frames.reserve(in.frames);
  CollisionPipeline collisions;
  std::vector<CollisionFigure> cf(figs.size());
  const double dt = in.simulation.dt;
  for (int frame = 0; frame < in.frames; ++frame) {
    SceneFrame out;
    out.figures.resize(figs.size());
    for (size_t i = 0; i < figs.size(); ++i) {
      Figure& g = *figs[i];
      const SceneFigure& f = in.figures[i];
      auto event = [&](std::string kind, std::string detail, double value = 0.0) {
        run.events.push_back(
            SceneEvent{frame, static_cast<int>(i), std::move(kind), std::move(detail), value});
      };
      for (const SceneRequest& r : f.requests) {
        if (r.frame != frame) continue;
        synth::SynthRequest q;
        q.action = r.action;
        q.transition = r.transition;
        q.timing = r.timing;
        const synth::SynthDecision d =
            request_action(model, g.synth, g.synth_ws, q, g.sim.motion_time, in.synthesizer);
        if (!d.accepted)
          event("action_rejected", r.action->name + ": " + reason_text(d.reason) + " " + d.message);
      }
      for (const SceneImpulse& p : f.impulses) {
        if (p.frame != frame) continue;
        forward_kinematics(model, g.sim.body, g.kin);
        update_anchors(model, synth::target_motion(g.synth), g.sim.motion_time, g.kin,
                       g.sim.tracking);
        apply_external_impulse(model, g.sim, p.segment,
                               world_point(g.kin, p.segment, p.local_point), p.impulse, g.sim_ws);
        event("impulse", model.segments[p.segment].name, glm::length(p.impulse));
      }
      synthesizer_step(model, g.synth, g.synth_ws, g.sim.motion_time, in.synthesizer);
      simulate_step(model, synth::target_motion(g.synth), in.simulation, g.sim, g.sim_ws);
      ReactionOutput ro;
      const bool reacts = in.reactions_enabled && f.reactions;
      if (reacts) {
        const ReactionCharacter c{&g.sim,   &g.sim_ws,   &g.synth, &g.synth_ws,
                                  &g.state, &g.progress, &g.ws};
        reaction_step(model, in.reactions, in.prepared, in.synthesizer, dt, c, ro);
      }
      for (int e = 0; e < g.synth.event_count; ++e) {
        const synth::SynthEvent& se = g.synth.events[e];
        std::string detail = se.action ? se.action->name : std::string();
        if (se.kind == synth::SynthEventKind::Rejected) detail += ": " + reason_text(se.reason);
        if (se.interrupted) detail += " (interrupted)";
        event(synth::synth_event_name(se.kind), detail);
      }
      synth::clear_events(g.synth);
      for (int e = 0; e < ro.event_count; ++e) {
        const ReactionEvent& re = ro.events[e];
        std::string detail = reaction_kind_name(re.reaction);
        if (*re.detail) detail += std::string(" ") + re.detail;
        if (re.kind == ReactionEventKind::Rejected) detail += ": " + reason_text(re.reason);
        event(reaction_event_name(re.kind), detail);
      }
      SceneFigureFrame& ff = out.figures[i];
      ff.regime = g.sim.regime;
      ff.root_speed = ro.decision.speed;
      ff.root_acceleration = ro.decision.acceleration;
      if (!reacts) {
        ff.root_speed = glm::length(g.sim.body.root_linear_velocity);
        ff.root_acceleration = 0.0;
      }
      ff.foot_supporting = {g.sim.tracking.anchors[0].active, g.sim.tracking.anchors[1].active};
      ff.action = g.synth.current ? g.synth.current->name : "";
      ff.motion_time = g.sim.motion_time;
      const Clip& target = synth::target_motion(g.synth);
      if (g.sample.q.size() != model.dof_count()) g.sample = ClipSample::for_clip(target);
      sample_clip(target, std::min(g.sim.motion_time, target.t_total), g.sample);
      ff.desired = BodyState::standing(model);
      assign_state(g.sample, ff.desired);
    }
    // Collisions between the figures and with the ground (2.3.3).
    for (size_t i = 0; i < figs.size(); ++i) {
      Figure& g = *figs[i];
      forward_kinematics(model, g.sim.body, g.kin);
      CollisionFigure& c = cf[i];
      c = CollisionFigure{};
      c.model = &model;
      c.state = &g.sim.body;
      c.loads = &g.sim.loads;
      c.kinematics = &g.kin;
      int segs[8];
      const int ns = supporting_segments(model, g.sim, segs, 8);
      for (int k = 0; k < ns && c.support.count < SupportingSegments::kMax; ++k)
        c.support.add(segs[k]);
    }
    collisions.step(cf);
    // Positional correction translated whole figures; a supported figure's anchors move with
    // its root (collision_position_correction.hpp), so its feet are held where they now are.
    for (size_t i = 0; i < figs.size(); ++i) {
      const Vec3 d = collisions.correction(i);
      for (LimbAnchor& a : figs[i]->sim.tracking.anchors)
        if (a.active) a.position += d;
      figs[i]->sim.tip_pivot += Vec3(d.x, 0.0, d.z);
    }
    for (const Contact& k : collisions.contacts()) {
      if (k.figure_b == kGround || k.normal_impulse <= 0.0) continue;
      const std::string detail =
          model.segments[k.segment_a].name + " / " + model.segments[k.segment_b].name;
      run.events.push_back(
          SceneEvent{frame, k.figure_a, "collision", detail, glm::length(k.impulse)});
    }
    for (size_t i = 0; i < figs.size(); ++i) out.figures[i].state = figs[i]->sim.body;
    run.frames.push_back(std::move(out));
  }
  return run;
}

}  // namespace kinedyn
