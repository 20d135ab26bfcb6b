// A character's synthesizer in the world (server/core/world/character_synth.hpp): the request
// thread's prediction from the published snapshot agrees with the tick's decision, start ticks
// are where the actions really start, and a request the tick rejects later is an event.
#include <gtest/gtest.h>

#include "core/world/action_libraries.hpp"
#include "core/world/character_synth.hpp"
#include "test_helpers.hpp"

namespace kinedyn::world {
namespace {

constexpr double kDt = 1.0 / 30.0;

struct Fixture {
  std::shared_ptr<const Model> model = std::make_shared<const Model>(test::humanoid());
  ActionLibraries libraries{test::source_path("data")};
  std::shared_ptr<synth::SharedActionLibrary> lib = libraries.for_model(model);
  CharacterSynth cs{*model, lib->current()->find("still"), lib->current()->longest_action()};
  double m = 0.0;
  Tick tick = 0;
  std::vector<CharacterEvent> events;
  std::vector<SynthRequestInput> pending;
  std::uint64_t applied = 0;  // requests the ticks have applied

  std::shared_ptr<const synth::Action> act(const char* name) {
    std::string problem;
    auto a = libraries.resolve(model, name, problem);
    EXPECT_TRUE(a) << name << ": " << problem;
    return a;
  }
  /// One tick as the world runs it: requests, synthesizer, (simulator: motion time + dt), snapshot.
  void step() {
    ++tick;
    step_character_synth(*model, cs, pending.data(), static_cast<int>(pending.size()), m, 1, tick,
                         events);
    applied += pending.size();
    pending.clear();
    m = std::min(m + kDt, synth::target_motion(cs.state).t_total);
    publish_synth_snapshot(cs, m, tick, applied);
  }
  ActionPrediction ask(const char* name, synth::Transition t,
                       synth::Timing timing = synth::Timing::AfterCurrent) {
    const auto a = act(name);
    const ActionPrediction p =
        predict_action_request(cs.cell->read(), *model, *a, t, timing, tick + 1, kDt);
    if (p.accepted) {
      pending.push_back({a, t, timing});
      cs.cell->record_accepted(a, t, timing);
    }
    return p;
  }
  Tick started(const std::string& name) const {
    for (const auto& e : events)
      if (e.kind == EventKind::ActionStarted && e.action && e.action->name == name) return e.tick;
    return 0;
  }
};

TEST(CharacterSynth, PredictedStartTicksAreWhereActionsStart) {
  Fixture f;
  f.step();
  const ActionPrediction a = f.ask("step_forward", synth::Transition::Blend);
  ASSERT_TRUE(a.accepted) << a.reason;
  f.step();
  const ActionPrediction b = f.ask("kick", synth::Transition::Connect);
  ASSERT_TRUE(b.accepted) << b.reason;
  for (int i = 0; i < 200; ++i) f.step();
  EXPECT_EQ(f.started("step_forward"), a.start_tick);
  // The connection starts when the step ends; the prediction cannot know more exactly than a
  // tick (the step's last frame).
  EXPECT_NEAR(static_cast<double>(f.started("kick")), static_cast<double>(b.start_tick), 1.0);
  for (const auto& e : f.events) EXPECT_NE(e.kind, EventKind::ActionRejected);
}

// Requests faster than the tick: each prediction sees those accepted before it, so a burst
// fills the queue of four and the fifth is rejected at once (not accepted, then rejected as an
// event), and a chain's start ticks add up.
TEST(CharacterSynth, ABurstOfRequestsIsJudgedInOrder) {
  Fixture f;
  f.step();
  std::vector<Tick> predicted;
  for (int i = 0; i < 4; ++i) {
    const ActionPrediction p = f.ask("squat", synth::Transition::Blend);
    ASSERT_TRUE(p.accepted) << i << ": " << p.reason;
    predicted.push_back(p.start_tick);
  }
  const ActionPrediction fifth = f.ask("squat", synth::Transition::Blend);
  EXPECT_FALSE(fifth.accepted);
  EXPECT_EQ(fifth.reason.rfind("queue_full: 4 requests", 0), 0u) << fifth.reason;
  // Each squat (3 s, Tterm 0.3 s) blends in where the one before it enters its terminal phase.
  for (int i = 1; i < 4; ++i) EXPECT_GT(predicted[i], predicted[i - 1] + 60) << i;
  // Once the tick has applied them the snapshot alone says the same: still full.
  f.step();
  EXPECT_FALSE(f.ask("squat", synth::Transition::Blend).accepted);
  for (int i = 0; i < 4 * 95 && f.started("squat") == 0; ++i) f.step();
  EXPECT_NEAR(static_cast<double>(f.started("squat")), static_cast<double>(predicted[0]), 1.0);
  // No request the prediction accepted was rejected by the tick.
  for (const auto& e : f.events) EXPECT_NE(e.kind, EventKind::ActionRejected) << e.detail;
}

TEST(CharacterSynth, RejectionsCarryTheReasonCode) {
  Fixture f;
  f.step();
  ActionPrediction p = f.ask("deepmimic_getup_faceup", synth::Transition::Blend);
  EXPECT_FALSE(p.accepted);
  EXPECT_EQ(p.reason.rfind("constraint_mismatch: ", 0), 0u) << p.reason;
  p = f.ask("deepmimic_getup_faceup", synth::Transition::Connect);
  EXPECT_EQ(p.reason.rfind("root_mismatch: ", 0), 0u) << p.reason;
  std::string problem;
  EXPECT_EQ(f.libraries.resolve(f.model, "no_such_action", problem), nullptr);
  // Decided again on the tick: a request that a reaction made impossible is an event.
  f.cs.state.falling = true;
  f.pending.push_back({f.act("squat"), synth::Transition::Blend, synth::Timing::Immediate});
  f.step();
  ASSERT_FALSE(f.events.empty());
  const CharacterEvent& e = f.events.back();
  EXPECT_EQ(e.kind, EventKind::ActionRejected);
  EXPECT_STREQ(e.detail, "falling");
  EXPECT_EQ(e.action->name, "squat");
  // And predicted so while the snapshot says it falls.
  p = f.ask("squat", synth::Transition::Blend);
  EXPECT_EQ(p.reason.rfind("falling: ", 0), 0u) << p.reason;
}

TEST(CharacterSynth, UploadsBecomeActionsOfFittingModels) {
  Fixture f;
  auto clip = std::make_shared<Clip>(f.act("still")->clip);
  clip->name = "uploaded_still";
  f.libraries.add_upload(clip);
  std::string problem;
  auto a = f.libraries.resolve(f.model, "uploaded_still", problem);
  ASSERT_TRUE(a) << problem;
  EXPECT_EQ(a->source, "upload");
}

}  // namespace
}  // namespace kinedyn::world
