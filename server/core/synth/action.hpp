#pragma once
// An action of the action library (dissertation 3.3): a clip — θi(t), p_root(t), q_root(t),
// Ttotal, Tinit, Tterm and the per-part constraint timelines C_l(t), l ∈ {root, right_foot,
// left_foot, right_hand, left_hand} (core/motion/clip.hpp) — plus what the synthesizer needs
// from it that does not change: where it came from and its velocity profile (the maxima over
// the action of every joint rate, the root speed and each end-effector speed: "the maximum
// velocity in the following action" of eq. 3.5).
//
// Immutable once made and shared (std::shared_ptr<const Action>): a world that plays an action
// keeps it alive however the library changes.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/model/model.hpp"
#include "core/motion/clip.hpp"

namespace kinedyn::synth {

/// Maxima of |velocity| over an action (eq. 3.5), from its continuous samples.
struct VelocityProfile {
  std::vector<double> joint;              // per DOF, rad/s
  double root_linear = 0.0;               // m/s, pelvis origin
  double root_angular = 0.0;              // rad/s
  std::array<double, kLimbCount> limb{};  // m/s of each limb's end joint (ankle / wrist)
};

struct Action {
  std::string name;    // what requests name
  std::string source;  // "actions" (keyframed file), "clips" (clip file), "upload", "generated"
  std::string path;    // the file it was loaded from ("" when none)
  std::string model;   // the model it was built for (Clip::model)
  Clip clip;           // frames, durations, constraints (built)
  VelocityProfile profile;
};

/// Makes an action of a built clip for `model`: checks that the clip fits the model (DOF
/// names and order; kinedyn::Error "action NAME: ..." otherwise) and computes its profile.
std::shared_ptr<const Action> make_action(Clip clip, std::string source, std::string path,
                                          const Model& model);

/// What computing an action's profile needs (sized once for a model): generated actions are
/// made on the tick path (generated_actions.hpp) and must not allocate.
struct ActionScratch {
  explicit ActionScratch(const Model& model);
  ClipSample sample;
  BodyState body;
  Kinematics kin;
};

/// make_action in place, for an action whose clip (built, in `action.clip`) was just generated:
/// names it after its clip, sets its source and model, checks that it fits and computes its
/// profile — without allocating once `action` has held one of the model's actions (its strings and
/// profile keep their room).  Throws kinedyn::Error as make_action.
void remake_action(Action& action, const char* source, const Model& model, ActionScratch& scratch);

/// Whether `action` can drive a character of `model` (its DOF names and order); when not,
/// `why` says what differs.
bool action_fits(const Action& action, const Model& model, std::string* why = nullptr);

}  // namespace kinedyn::synth
