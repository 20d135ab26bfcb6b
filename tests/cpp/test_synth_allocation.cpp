// The synthesizer's per-tick path allocates nothing (DESIGN.md): ticks inside an action, with
// requests queued and events reported, are stepped with every global allocation counted.  This
// binary replaces the global operator new for that reason.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "core/synth/action_library.hpp"
#include "core/synth/synthesizer.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;
using namespace kinedyn::synth;

TEST(SynthAllocation, TicksWithoutATransitionAllocateNothing) {
  const auto lib = load_action_library(std::make_shared<const Model>(test::humanoid()),
                                       test::source_path("data"));
  const Model& model = *lib->model();
  SynthesizerState s(model, lib->longest_action());
  SynthesizerWorkspace ws(model);
  double m = 0.0;
  start_synthesizer(model, s, ws, lib->find("still"), m);
  SynthRequest r;
  r.action = lib->find("kick");
  ASSERT_TRUE(request_action(model, s, ws, r, m).accepted);
  long transitions = s.transitions;
  g_allocations = 0;
  g_counting = true;
  int steps = 0;
  // Until still's terminal phase: every tick a step, events cleared (the world's order).
  while (m + 1.0 / 30.0 < 2.0 - 0.3) {
    clear_events(s);
    synthesizer_step(model, s, ws, m);
    m += 1.0 / 30.0;
    ++steps;
  }
  g_counting = false;
  EXPECT_GT(steps, 40);
  EXPECT_EQ(s.transitions, transitions);
  EXPECT_EQ(g_allocations.load(), 0);
  // The same after a transition (its buffers reused), inside the kick.
  m = 2.0 - 0.3;  // still's terminal phase: the blend into the kick starts
  clear_events(s);
  synthesizer_step(model, s, ws, m);
  ASSERT_EQ(s.transitions, transitions + 1);
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 30; ++i) {
    clear_events(s);
    synthesizer_step(model, s, ws, m);
    m = std::min(m + 1.0 / 30.0, target_motion(s).t_total);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}
