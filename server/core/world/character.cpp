#include "core/world/character.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/cloth/stable_substeps.hpp"
#include "core/common/error.hpp"
#include "core/motion/clip_state.hpp"
#include "core/world/character_step.hpp"

namespace kinedyn::world {

namespace {
// Per-tick inputs rarely exceed a few per character; the vectors grow (once) only past this.
constexpr int kReservedInputs = 8;
constexpr int kReservedEvents = 16;

const Clip& checked_clip(const std::shared_ptr<const Clip>& clip, const Model& model) {
  if (!clip) throw Error("character: no clip to track");
  std::vector<std::string> dofs;
  for (const auto& d : model.dofs) dofs.push_back(d.name);
  check_clip_fits(*clip, dofs, model.name);
  return *clip;
}
}  // namespace

Garment::Garment(std::string name_, std::shared_ptr<const ClothModel> model,
                 const Model& body_model, const Kinematics& kinematics)
    : name(std::move(name_)) {
  capture_body_frame(body_model, kinematics, body);
  // As many substeps as the garment's lightest particles need (stable_substeps.hpp).
  const ClothStepSettings step =
      model ? stable_step_settings(*model, ClothStepSettings{}) : ClothStepSettings{};
  cloth = std::make_unique<ClothSimulation>(std::move(model), step, SmoothingSettings{},
                                            TessellationOptions{}, body);
}

BodyState clip_state(const Model& model, const Clip& clip, double t) {
  ClipSample s = ClipSample::for_clip(clip);
  sample_clip(clip, t, s);
  BodyState b = BodyState::standing(model);
  assign_state(s, b);
  return b;
}

Character::Character(CharacterId id_, std::shared_ptr<const Model> model_,
                     std::shared_ptr<const Clip> clip_)
    : id(id_),
      model(std::move(model_)),
      clip((checked_clip(clip_, *model), std::move(clip_))),
      sim(*model),
      ws(*model),
      state(BodyState::standing(*model)),
      kinematics(*model) {
  inputs.impulses.reserve(kReservedInputs);
  inputs.forces.reserve(kReservedInputs);
  inputs.action_requests.reserve(kReservedInputs);
  pose.rotation.assign(model->segments.size(), Quat(1.0, 0.0, 0.0, 0.0));
  events.reserve(kReservedEvents);
  rest.before = state;  // sized once: the per-tick copies into it allocate nothing
}

std::unique_ptr<Character> make_standing_character(
    CharacterId id, std::shared_ptr<const Model> model, std::shared_ptr<const Clip> clip,
    const Vec3& ground, double heading, std::shared_ptr<const ClothModel> garment,
    const std::string& garment_name, bool hold_at_end) {
  auto c = std::make_unique<Character>(id, std::move(model), std::move(clip));
  const Model& m = *c->model;
  c->sim.body = clip_state(m, *c->clip, 0.0);
  // The clip's first root point (x, z) stands on `ground`; the clip's frame turns by heading.
  const Vec3 start(c->sim.body.root_position.x, 0.0, c->sim.body.root_position.z);
  c->placement = Placement::from_heading(heading, Vec3(0.0));
  c->placement.offset = Vec3(ground.x, 0.0, ground.z) - c->placement.vector_to_world(start);
  state_to_world(c->placement, c->sim.body, c->state);
  forward_kinematics(m, c->state, c->kinematics);
  forward_kinematics(m, c->sim.body, c->ws.kin);
  update_anchors(m, *c->clip, 0.0, c->ws.kin, c->sim.tracking);
  if (hold_at_end) c->sim.motion_time = std::max(0.0, c->clip->t_total - kHoldHorizon);
  if (garment) {
    c->garment = std::make_unique<Garment>(garment_name.empty() ? garment->name : garment_name,
                                           std::move(garment), m, c->kinematics);
  }
  return c;
}

}  // namespace kinedyn::world
