#pragma once
// The actions a character generates while it ticks — recoveries (dissertation 3.5.3) and
// protective steps (3.5.1), connective actions of 3.4.3 wrapped as actions — from a few
// preallocated slots, so that generating one allocates nothing (DESIGN.md: nothing allocates on
// the per-tick path).
//
// A generated action is shared like any other (std::shared_ptr<const Action>): the synthesizer
// plays it, events name it, the snapshot request threads read holds it until the next tick.  A
// slot is reused only once nobody but the pool holds it (use_count() == 1: a count that only the
// ticking thread can raise, since every other holder got its copy from the synthesizer).  What
// is generated does not depend on which slot it lands in, so a replay gives the same frames
// whatever the other threads held.  Should every slot still be held (a request thread kept a
// snapshot across several reactions), a new action is allocated for that one reaction and counted
// (overflows()): a cost, never a different motion.
#include <array>
#include <memory>

#include "core/synth/action.hpp"

namespace kinedyn::synth {

class GeneratedActions {
 public:
  static constexpr int kSlots = 4;  // current, a blend's previous, last tick's snapshot, spare

  /// Slots whose clips hold `frames` frames of the model's DOFs (the longest connective action,
  /// ConnectiveOptions::max_duration).
  GeneratedActions(const Model& model, int frames);

  /// An action to generate into (its clip reserved): the first free slot, or a new one when
  /// none is (counted).  Dropping it unused frees the slot again.  The first, not the next:
  /// memory a slot has written stays resident, so the fewer slots in use, the less of the
  /// reservation a character ever touches (mostly slot 0, slot 1 while a blend fades the
  /// previous one out).
  std::shared_ptr<Action> acquire();

  long overflows() const { return overflows_; }
  int frames() const { return frames_; }
  ActionScratch& scratch() { return scratch_; }

 private:
  std::shared_ptr<Action> make_slot() const;

  const Model* model_;
  int frames_;
  std::array<std::shared_ptr<Action>, kSlots> slots_;
  long overflows_ = 0;
  ActionScratch scratch_;
};

}  // namespace kinedyn::synth
