// The reaction generator in a character's step (dissertation 3.5): pushed figures start a
// protective step or a fall through the synthesizer, a fall is followed by its stand-up, and
// the events say so; bad scene input is an error.
#include <gtest/gtest.h>

#include <algorithm>

#include "core/common/error.hpp"
#include "core/reaction/reaction_scene.hpp"
#include "core/world/reaction_events.hpp"
#include "test_helpers.hpp"

namespace kinedyn {
namespace {

const synth::ActionLibrary& library() {
  static const std::shared_ptr<const synth::ActionLibrary> lib = synth::load_action_library(
      std::make_shared<Model>(test::humanoid()), test::source_path("data"));
  return *lib;
}

const PreparedReactions& prepared() {
  static const PreparedReactions p = prepared_reactions(library());
  return p;
}

/// One figure standing still, pushed from the front (−Z) at frame 5, on the chest or the pelvis.
SceneRun pushed(const char* segment, double impulse_ns, int frames) {
  SceneInput in;
  in.prepared = &prepared();
  in.frames = frames;
  SceneFigure f;
  f.first = library().find("still");
  SceneImpulse p;
  p.frame = 5;
  p.segment = test::humanoid().find_segment(segment);
  p.local_point = Vec3(0.0, segment == std::string("chest") ? 0.1 : 0.0, 0.12);
  p.impulse = Vec3(0.0, 0.0, -impulse_ns);
  f.impulses.push_back(p);
  in.figures.push_back(f);
  return run_reaction_scene(test::humanoid(), in);
}

std::vector<std::string> reaction_events(const SceneRun& r) {
  std::vector<std::string> out;
  for (const SceneEvent& e : r.events)
    if (e.kind == "reaction_started" || e.kind == "fell" || e.kind == "recovered" ||
        e.kind == "reaction_rejected")
      out.push_back(e.kind + " " + e.detail);
  return out;
}

int first_frame(const SceneRun& r, const std::string& kind) {
  for (const SceneEvent& e : r.events)
    if (e.kind == kind) return e.frame;
  return -1;
}

TEST(ReactionScene, ASmallPushIsLeftToDynamicControl) {
  const SceneRun r = pushed("chest", 5.0, 20);
  EXPECT_TRUE(reaction_events(r).empty());
  double vmax = 0.0;
  for (const SceneFrame& f : r.frames) vmax = std::max(vmax, f.figures[0].root_speed);
  EXPECT_LT(vmax, 0.5);
}

// The pelvis pushed at 10 N·s moves back at 0.5–1 m/s with both feet down (eq. 3.6): the
// protective step is generated and handed to the synthesizer at once (3.5.1).
TEST(ReactionScene, AMediumPushStartsAProtectiveStep) {
  const SceneRun r = pushed("pelvis", 10.0, 8);
  const std::vector<std::string> ev = reaction_events(r);
  ASSERT_FALSE(ev.empty());
  EXPECT_EQ(ev.front().rfind("reaction_started protective_step", 0), 0u) << ev.front();
  const int start = first_frame(r, "reaction_started");
  EXPECT_EQ(start, 5);
  const SceneFigureFrame& f = r.frames[start].figures[0];
  EXPECT_EQ(f.action, "protective_step");
  EXPECT_GT(f.root_speed, 0.5);
  EXPECT_LT(f.root_speed, 1.0);
  EXPECT_GT(f.root_acceleration, 10.0);
}

// Harder, the root moves faster than 1 m/s (eq. 3.9), backward: the prepared fall backward.
TEST(ReactionScene, AHardPushStartsTheFallBackward) {
  const SceneRun r = pushed("pelvis", 20.0, 7);
  const std::vector<std::string> ev = reaction_events(r);
  ASSERT_FALSE(ev.empty());
  EXPECT_EQ(ev.front(), "reaction_started fall backward");
  const int start = first_frame(r, "reaction_started");
  EXPECT_EQ(start, 5);
  EXPECT_EQ(r.frames[start].figures[0].action, "fall_backward");
}

TEST(ReactionScene, BadInputIsAnError) {
  SceneInput in;
  EXPECT_THROW(run_reaction_scene(test::humanoid(), in), Error);  // no figures
  in.figures.push_back(SceneFigure{});
  EXPECT_THROW(run_reaction_scene(test::humanoid(), in), Error);  // no first action
  in.figures[0].first = library().find("still");
  in.figures[0].impulses.push_back(SceneImpulse{0, 99, Vec3(0.0), Vec3(1.0)});
  EXPECT_THROW(run_reaction_scene(test::humanoid(), in), Error);  // no segment 99
  in.figures[0].impulses.clear();
  in.reactions.k_foot = -1.0;
  EXPECT_THROW(run_reaction_scene(test::humanoid(), in), Error);
}

TEST(ReactionEvents, ReachTheWorldsEventsWithTheirKindAndChoice) {
  ReactionOutput out;
  out.events[0] = ReactionEvent{ReactionEventKind::Started, ReactionKind::ProtectiveStep, "left",
                                synth::RejectReason::None, static_cast<int>(Foot::Left)};
  out.events[1] = ReactionEvent{ReactionEventKind::Rejected, ReactionKind::Fall, "backward",
                                synth::RejectReason::Falling, 0};
  out.events[2] =
      ReactionEvent{ReactionEventKind::Fell, ReactionKind::Fall, "forward",
                    synth::RejectReason::None, static_cast<int>(FallDirection::Forward)};
  out.events[3] = ReactionEvent{ReactionEventKind::Recovered, ReactionKind::Fall, "",
                                synth::RejectReason::None, -1};
  out.event_count = 4;
  std::vector<world::CharacterEvent> ev;
  world::append_reaction_events(out, 7, 42, ev);
  ASSERT_EQ(ev.size(), 3u);  // the refused one is not a world event
  EXPECT_EQ(ev[0].kind, world::EventKind::ReactionStarted);
  EXPECT_STREQ(ev[0].detail, "protective_step");
  EXPECT_EQ(ev[0].value, 1.0);
  EXPECT_EQ(ev[0].character, 7u);
  EXPECT_EQ(ev[0].tick, 42u);
  EXPECT_EQ(ev[1].kind, world::EventKind::Fell);
  EXPECT_EQ(ev[1].value, 1.0);
  EXPECT_EQ(ev[2].kind, world::EventKind::Recovered);
  EXPECT_STREQ(ev[2].detail, "fall");
  EXPECT_STREQ(world::event_kind_name(ev[0].kind), "reaction_started");
  EXPECT_STREQ(world::event_kind_name(ev[1].kind), "fell");
}

TEST(PreparedReactions, MissingActionsAreNamed) {
  const synth::ActionLibrary empty;
  try {
    prepared_reactions(empty);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fall_backward"), std::string::npos);
  }
}

}  // namespace
}  // namespace kinedyn
