#include "core/synth/generated_actions.hpp"

#include <atomic>

namespace kinedyn::synth {

namespace {
// Constraint intervals a generated action has per part: a connective action sets at most two
// (supporting until lift-off, then spatial; connective_action.cpp).
constexpr int kIntervals = 4;
}  // namespace

GeneratedActions::GeneratedActions(const Model& model, int frames)
    : model_(&model), frames_(frames), scratch_(model) {
  for (auto& s : slots_) s = make_slot();
}

std::shared_ptr<Action> GeneratedActions::make_slot() const {
  auto a = std::make_shared<Action>();
  reserve_clip(a->clip, frames_, model_->dof_count(), kIntervals);
  a->profile.joint.reserve(model_->dof_count());
  // The strings a generated action is given (model and DOF names: build_clip's input); short
  // ones fit in place, long ones get their room now.
  a->clip.model.reserve(model_->name.size());
  a->model.reserve(model_->name.size());
  a->clip.dof_names.resize(model_->dof_count());
  for (int d = 0; d < model_->dof_count(); ++d) a->clip.dof_names[d] = model_->dofs[d].name;
  return a;
}

std::shared_ptr<Action> GeneratedActions::acquire() {
  for (auto& slot : slots_) {
    if (slot.use_count() == 1) {
      // The last other holder's release (an acq_rel decrement, possibly on another thread)
      // happens before the slot is written again.
      std::atomic_thread_fence(std::memory_order_acquire);
      return slot;
    }
  }
  ++overflows_;
  return make_slot();
}

}  // namespace kinedyn::synth
