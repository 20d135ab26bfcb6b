#include "core/synth/action.hpp"

#include <algorithm>
#include <cmath>

#include "core/common/error.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/motion/clip_state.hpp"

namespace kinedyn::synth {

namespace {

// Profile samples per frame: the splines' velocity peaks can lie between frames.
constexpr int kSamplesPerFrame = 2;

void compute_profile(const Clip& clip, const Model& model, ActionScratch& scratch,
                     VelocityProfile& p) {
  p.joint.assign(model.dof_count(), 0.0);
  p.root_linear = 0.0;
  p.root_angular = 0.0;
  p.limb.fill(0.0);
  ClipSample& s = scratch.sample;
  BodyState& b = scratch.body;
  Kinematics& k = scratch.kin;
  const int samples = std::max(1, (clip.frame_count - 1) * kSamplesPerFrame);
  for (int i = 0; i <= samples; ++i) {
    sample_clip(clip, clip.t_total * i / samples, s);
    for (int d = 0; d < model.dof_count(); ++d)
      p.joint[d] = std::max(p.joint[d], std::abs(s.qd[d]));
    p.root_linear = std::max(p.root_linear, glm::length(s.root_linear_velocity));
    p.root_angular = std::max(p.root_angular, glm::length(s.root_angular_velocity));
    assign_state(s, b);
    forward_kinematics(model, b, k);
    forward_velocities(model, b, k);
    for (int li = 0; li < kLimbCount; ++li)
      p.limb[li] =
          std::max(p.limb[li], glm::length(k.linear_velocity[model.limbs[li].segments[2]]));
  }
}

}  // namespace

bool action_fits(const Action& action, const Model& model, std::string* why) {
  const Clip& c = action.clip;
  if (c.dof_count() != model.dof_count()) {
    if (why)
      *why = "action " + action.name + " has " + std::to_string(c.dof_count()) +
             " joint angles; the model " + model.name + " has " +
             std::to_string(model.dof_count()) + " DOFs";
    return false;
  }
  for (int i = 0; i < static_cast<int>(c.dof_names.size()) && i < model.dof_count(); ++i)
    if (c.dof_names[i] != model.dofs[i].name) {
      if (why)
        *why = "action " + action.name + ": DOF " + std::to_string(i) + " is '" + c.dof_names[i] +
               "', the model " + model.name + " has '" + model.dofs[i].name + "'";
      return false;
    }
  return true;
}

std::shared_ptr<const Action> make_action(Clip clip, std::string source, std::string path,
                                          const Model& model) {
  auto a = std::make_shared<Action>();
  a->name = clip.name;
  a->source = std::move(source);
  a->path = std::move(path);
  a->model = clip.model;
  a->clip = std::move(clip);
  if (a->clip.frame_count < 2 || a->clip.spline.empty())
    throw Error("action " + a->name + ": the clip is not built (build_clip)");
  std::string why;
  if (!action_fits(*a, model, &why)) throw Error(why);
  ActionScratch scratch(model);
  compute_profile(a->clip, model, scratch, a->profile);
  return a;
}

ActionScratch::ActionScratch(const Model& model) : body(BodyState::standing(model)), kin(model) {
  sample.q = sample.qd = sample.qdd = Eigen::VectorXd::Zero(model.dof_count());
}

void remake_action(Action& a, const char* source, const Model& model, ActionScratch& scratch) {
  a.name = a.clip.name;
  a.source = source;
  a.path.clear();
  a.model = a.clip.model;
  if (a.clip.frame_count < 2 || a.clip.spline.empty())
    throw Error("action " + a.name + ": the clip is not built (build_clip)");
  std::string why;
  if (!action_fits(a, model, &why)) throw Error(why);
  compute_profile(a.clip, model, scratch, a.profile);
}

}  // namespace kinedyn::synth
