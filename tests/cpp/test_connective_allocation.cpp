// Connective actions on the tick path allocate nothing (DESIGN.md): a tick in which a character
// makes a protective step (3.5.1: a connective action generated into a preallocated slot and
// blended in), a connect transition (3.4.3: a connective action baked in front of the next
// action) and recoveries (3.5.3), run as the world runs a character (synthesizer, simulator,
// reaction generator: core/world/character_reactions.hpp), with every heap allocation counted —
// malloc itself, so Eigen's buffers are counted as well as operator new's.  Skipped under
// AddressSanitizer, which owns malloc.
#include <gtest/gtest.h>

#include "world_character_fixture.hpp"

// After every header that declares the allocation functions (mm_malloc.h through Eigen).
#include "malloc_counter.hpp"

namespace kinedyn::world {
namespace {

struct Fixture : WorldCharacterFixture {
  int count(EventKind k, const char* detail = nullptr) const {
    int n = 0;
    for (const CharacterEvent& e : events)
      n += e.kind == k && (!detail || std::string(e.detail) == detail);
    return n;
  }
};

TEST(ConnectiveAllocation, TheCounterSeesMallocAndOperatorNew) {
  if (!kMallocCounting) GTEST_SKIP() << "AddressSanitizer owns malloc";
  EXPECT_GE(allocations_in([] {
              Eigen::MatrixXd m(40, 40);  // Eigen: malloc
              m.setZero();
            }),
            1);
  std::vector<double>* volatile v = nullptr;
  EXPECT_GE(allocations_in([&] { v = new std::vector<double>(100); }), 2);  // operator new
  delete v;
}

// The pelvis pushed at 10 N·s from the front starts a protective step (test_world_character_
// reactions.cpp): the tick that generates it, and the ticks that play it, allocate nothing.
TEST(ConnectiveAllocation, ATickWithAProtectiveStepAllocatesNothing) {
  if (!kMallocCounting) GTEST_SKIP() << "AddressSanitizer owns malloc";
  Fixture f;
  for (int t = 0; t < 3; ++t) f.step();
  f.push_pelvis(10.0);  // the command, applied before the tick (as the world does)
  const long reacting = allocations_in([&] { f.step(); });
  ASSERT_EQ(f.count(EventKind::ReactionStarted, "protective_step"), 1);
  ASSERT_EQ(f.cs.state.current->name, "protective_step");
  EXPECT_EQ(f.cs.state.current->source, "generated");
  EXPECT_EQ(reacting, 0);
  // Played to its end and beyond (the step's events, its end, the recovery of the posture).
  // Played to its end and beyond: the step's events, its end, and here the fall that follows
  // (the simulator's free flight, whose one per-step allocation this test found).
  const long playing = allocations_in([&] {
    for (int t = 0; t < 60; ++t) f.step();
  });
  EXPECT_EQ(playing, 0);
  EXPECT_EQ(f.cs.ws.generated.overflows(), 0);
}

// A connect transition (IMMEDIATE, from still into the kick): the connective action from the
// current posture is generated into the workspace's clip and baked in front of the kick in the
// state's spare buffer — in the tick, without allocating.  Then a BLEND back to still.
TEST(ConnectiveAllocation, ATickWithAConnectTransitionAllocatesNothing) {
  if (!kMallocCounting) GTEST_SKIP() << "AddressSanitizer owns malloc";
  Fixture f;
  for (int t = 0; t < 5; ++t) f.step();
  SynthRequestInput kick{f.lib->current()->find("kick"), synth::Transition::Connect,
                         synth::Timing::Immediate};
  const long transitions = f.cs.state.transitions;
  const long connecting = allocations_in([&] { f.step(&kick, 1); });
  ASSERT_EQ(f.cs.state.transitions, transitions + 1);
  ASSERT_EQ(f.cs.state.current->name, "kick");
  EXPECT_GT(f.cs.state.current_start, 0.0);  // the kick starts after the connective action
  EXPECT_EQ(f.count(EventKind::ActionRejected), 0);
  EXPECT_EQ(connecting, 0);
  SynthRequestInput still{f.lib->current()->find("still"), synth::Transition::Blend,
                          synth::Timing::AfterCurrent};
  const long blending = allocations_in([&] {
    f.step(&still, 1);
    for (int t = 0; t < 300 && f.cs.state.transitions < transitions + 2; ++t) f.step();
  });
  EXPECT_EQ(f.cs.state.transitions, transitions + 2);
  EXPECT_EQ(blending, 0);
}

// Recoveries (3.5.3) back to the current action's initial posture, one after another: each is
// generated into a slot of the character's own, which the previous one frees once nothing holds
// it any more (the synthesizer's events are cleared each tick, as the world clears them).
TEST(ConnectiveAllocation, RecoveriesAllocateNothing) {
  if (!kMallocCounting) GTEST_SKIP() << "AddressSanitizer owns malloc";
  Fixture f;
  for (int t = 0; t < 5; ++t) f.step();
  BodyState posture = f.sim.body;
  posture.q[f.model->find_dof("r_elbow_x")] -= 0.8;
  posture.q[f.model->find_dof("l_shoulder_x")] += 0.5;
  long recovering = 0;
  std::uint32_t last_id = 0;
  double first_duration = 0.0;
  for (int k = 0; k < 12; ++k) {
    recovering += allocations_in([&] {
      const synth::SynthDecision d = synth::request_recovery(*f.model, f.cs.state, f.cs.ws, posture,
                                                             f.sim.motion_time, f.cs.options);
      ASSERT_TRUE(d.accepted) << d.message;
      last_id = d.id;
      f.step();
    });
    ASSERT_EQ(f.cs.state.current->name, "recovery");
    ASSERT_EQ(f.cs.state.current_id, last_id);
    if (k == 0) first_duration = f.cs.state.current->clip.t_total;
  }
  EXPECT_EQ(recovering, 0);
  EXPECT_EQ(f.cs.ws.generated.overflows(), 0);
  // What a recovery is: a generated action from the posture back to the current action's first
  // posture — still's for the first (0.8 rad at 1.5 rad/s: 0.8 s), the previous recovery's (the
  // posture itself: the shortest connective action) for the others.
  EXPECT_EQ(f.cs.state.current->source, "generated");
  EXPECT_NEAR(first_duration, 0.8, 0.05);
  EXPECT_NEAR(f.cs.state.current->clip.t_total, 2.0 / 30.0, 1e-9);
}

}  // namespace
}  // namespace kinedyn::world
