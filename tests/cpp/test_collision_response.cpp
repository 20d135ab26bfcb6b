// The impulse response between figures and against the ground, through the whole collision
// stage (CollisionPipeline) on the shipped humanoid: linear (and angular) momentum of two
// floating figures conserved; restitution 0, ½ and 1 give a relative normal velocity of −e times
// the one before; no interpenetration left; a supported figure's feet stay still; a falling
// figure is stopped by the floor, with friction bounded by μ × the normal impulse; a figure
// lying on the floor gets its weight back as persisting reaction forces; determinism; settings.
// Every check recomputes what it checks (velocities, momenta, overlaps) from a fresh FK.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/common/error.hpp"
#include "core/sim/collision_reaction.hpp"
#include "test_collision_scenes.hpp"

using namespace kinedyn;
using test::SceneFigure;

namespace {

const Model& M() { return test::humanoid(); }

double model_mass(const Model& m) {
  double s = 0.0;
  for (const Segment& seg : m.segments) s += seg.body.mass;
  return s;
}

// The relative normal velocity at a contact, a's material point minus b's, from FK velocities.
// The figures may have been translated by the correction: each material point moved with them.
double relative_normal_velocity(const Contact& c, SceneFigure& a, SceneFigure* b, const Vec3& ta,
                                const Vec3& tb) {
  a.update();
  Vec3 u = point_velocity(a.kin, c.segment_a, c.point + ta);
  if (b) {
    b->update();
    u -= point_velocity(b->kin, c.segment_b, c.point + tb);
  }
  return glm::dot(u, c.normal);
}

// Two figures in the air, random poses and orientations, b placed along `dir` from a so that
// exactly their first touching capsules overlap by `overlap`.
void place_touching(SceneFigure& a, SceneFigure& b, const Vec3& dir, double overlap,
                    const Vec3& offset = Vec3(0.0)) {
  auto at = [&](double s) {
    b.state.root_position = a.state.root_position + offset + dir * s;
    return test::largest_capsule_overlap(a, b);
  };
  double near = 3.0;
  while (at(near) < overlap) near -= 0.1;
  double far = near + 0.1;
  for (int i = 0; i < 45; ++i) {  // bisection on the separation where the overlap is `overlap`
    const double mid = 0.5 * (far + near);
    (at(mid) < overlap ? far : near) = mid;
  }
  at(near);
}

struct Pair {
  SceneFigure a{M()}, b{M()};
  std::vector<CollisionFigure> refs() { return {a.ref(), b.ref()}; }
};

// A pair with exactly one contact (margin 0), closing: a moves towards b.
void single_contact_pair(Pair& p, unsigned seed, CollisionPipeline& pipeline) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (SceneFigure* f : {&p.a, &p.b}) {
    test::random_pose(M(), rng, 0.6, f->state);
    f->state.root_orientation = glm::normalize(Quat(1.0 + u(rng), u(rng), u(rng), u(rng)));
    for (int i = 0; i < M().dof_count(); ++i) f->state.qd[i] = u(rng);
    f->state.root_angular_velocity = Vec3(u(rng), u(rng), u(rng));
  }
  p.a.state.root_position = Vec3(0.0, 3.0, 0.0);
  const Vec3 dir = glm::normalize(Vec3(u(rng), 0.3 * u(rng), u(rng)));
  place_touching(p.a, p.b, dir, 0.002);
  p.a.state.root_linear_velocity = 1.5 * dir;
  p.b.state.root_linear_velocity = -0.5 * dir;
  p.a.update();
  p.b.update();
  auto refs = p.refs();
  pipeline.detect(refs);
}

CollisionSettings frictionless(double e) {
  CollisionSettings s;
  s.restitution = e;
  s.friction = 0.0;
  s.contact_margin = 0.0;
  return s;
}

// Face to face, 3 cm into each other at the belly, closing at 2.5 m/s; random small poses.
void face_to_face(Pair& p, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (SceneFigure* f : {&p.a, &p.b}) {
    test::random_pose(M(), rng, 0.15, f->state);
    for (int i = 0; i < M().dof_count(); ++i) f->state.qd[i] = 0.5 * u(rng);
  }
  p.a.state.root_position = Vec3(0.0, 3.0, 0.0);
  p.b.state.root_orientation = test::yaw(M_PI + 0.1 * u(rng));
  // Side-stepped by 25 cm so that the toes pass each other and the bodies meet.
  place_touching(p.a, p.b, Vec3(0, 0, 1), 0.03, Vec3(0.25 + 0.02 * u(rng), 0.0, 0.0));
  p.a.state.root_linear_velocity = Vec3(0.0, 0.0, 2.0);
  p.b.state.root_linear_velocity = Vec3(0.1, 0.0, -0.5);
  p.a.update();
  p.b.update();
}

}  // namespace

TEST(CollisionResponse, RestitutionZeroHalfAndOneOnASingleContact) {
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    for (double e : {0.0, 0.5, 1.0}) {
      CollisionPipeline pipeline(frictionless(e));
      Pair p;
      single_contact_pair(p, seed, pipeline);
      ASSERT_EQ(pipeline.contacts().size(), 1u) << "seed " << seed;
      const Contact c0 = pipeline.contacts()[0];
      const double before = relative_normal_velocity(c0, p.a, &p.b, Vec3(0.0), Vec3(0.0));
      ASSERT_LT(before, -0.1);  // closing
      auto refs = p.refs();
      pipeline.step(refs);
      const Contact& c = pipeline.contacts()[0];
      EXPECT_NEAR(c.normal_velocity, before, 1e-9);
      const double after =
          relative_normal_velocity(c, p.a, &p.b, pipeline.correction(0), pipeline.correction(1));
      EXPECT_NEAR(after, -e * before, 1e-9 * std::abs(before)) << "seed " << seed << " e " << e;
      EXPECT_GT(c.normal_impulse, 0.0);
    }
  }
}

TEST(CollisionResponse, RestitutionHoldsWithFrictionToo) {
  CollisionSettings s = frictionless(0.5);
  s.friction = 0.6;
  s.iterations = 60;
  CollisionPipeline pipeline(s);
  Pair p;
  single_contact_pair(p, 3, pipeline);
  ASSERT_EQ(pipeline.contacts().size(), 1u);
  const double before =
      relative_normal_velocity(pipeline.contacts()[0], p.a, &p.b, Vec3(0.0), Vec3(0.0));
  auto refs = p.refs();
  pipeline.step(refs);
  const Contact& c = pipeline.contacts()[0];
  const double after =
      relative_normal_velocity(c, p.a, &p.b, pipeline.correction(0), pipeline.correction(1));
  EXPECT_NEAR(after, -0.5 * before, 1e-6 * std::abs(before));
  const Vec3 tangential = c.impulse - c.normal * glm::dot(c.impulse, c.normal);
  EXPECT_LE(glm::length(tangential), 0.6 * c.normal_impulse * (1.0 + 1e-12));
}

TEST(CollisionResponse, LinearAndAngularMomentumOfTwoFloatingFiguresAreConserved) {
  for (unsigned seed : {11u, 12u, 13u}) {
    for (const bool many_contacts : {false, true}) {
      CollisionPipeline pipeline;  // default settings: e = 0.2, μ = 0.4
      Pair p;
      if (many_contacts) {
        face_to_face(p, seed);
      } else {
        CollisionPipeline probe(frictionless(0.0));
        single_contact_pair(p, seed, probe);
      }
      const Vec3 P0 = test::linear_momentum(p.a) + test::linear_momentum(p.b);
      const Vec3 L0 = test::angular_momentum(p.a) + test::angular_momentum(p.b);
      const double scale =
          glm::length(test::linear_momentum(p.a)) + glm::length(test::linear_momentum(p.b));
      auto refs = p.refs();
      pipeline.step(refs);
      ASSERT_GE(pipeline.contacts().size(), many_contacts ? 3u : 1u);
      double total_impulse = 0.0;
      for (const Contact& c : pipeline.contacts()) total_impulse += glm::length(c.impulse);
      ASSERT_GT(total_impulse, 1.0);  // a real impact
      p.a.update();
      p.b.update();
      const Vec3 P1 = test::linear_momentum(p.a) + test::linear_momentum(p.b);
      EXPECT_LT(glm::length(P1 - P0), 1e-6 * scale) << "seed " << seed;
      // Angular momentum about a fixed point, at the positions of the impact (the correction's
      // translation moves mass, not momentum, so undo it for this check).
      for (int i = 0; i < 2; ++i) (i ? p.b : p.a).state.root_position -= pipeline.correction(i);
      p.a.update();
      p.b.update();
      const Vec3 L1 = test::angular_momentum(p.a) + test::angular_momentum(p.b);
      EXPECT_LT(glm::length(L1 - L0), 1e-6 * (glm::length(L0) + 3.0 * total_impulse))
          << "seed " << seed;
    }
  }
}

TEST(CollisionResponse, NoInterpenetrationIsLeft) {
  for (unsigned seed = 20; seed < 30; ++seed) {
    CollisionPipeline pipeline;
    Pair p;
    face_to_face(p, seed);
    ASSERT_GT(test::largest_capsule_overlap(p.a, p.b), 0.029);
    auto refs = p.refs();
    pipeline.step(refs);
    EXPECT_LE(pipeline.remaining_overlap(), 1e-9);
    EXPECT_LE(test::largest_capsule_overlap(p.a, p.b), 1e-9) << "seed " << seed;
    // Split by mass (equal here) along the belly's normal: each moved about half of 3 cm.
    EXPECT_GT(glm::length(pipeline.correction(0)), 0.01);
    EXPECT_GT(glm::length(pipeline.correction(1)), 0.01);
    // And the figures now separate at the contacts (e > 0).
    for (const Contact& c : pipeline.contacts())
      if (c.normal_impulse > 0.0) {
        EXPECT_GT(
            relative_normal_velocity(c, p.a, &p.b, pipeline.correction(0), pipeline.correction(1)),
            -1e-3);
      }
  }
}

TEST(CollisionResponse, ASupportedFigureKeepsItsFeetAndIsHeavier) {
  // a stands on the floor; b flies into it at chest height.  The same scene twice: a supported
  // by both feet, then a floating.  Supported, a's feet stay still and a is heavier along any
  // push, so b loses more momentum.
  double b_momentum_change[2] = {0.0, 0.0};
  for (const bool supported : {true, false}) {
    CollisionPipeline pipeline;
    Pair p;
    if (supported)
      for (const char* s : {"r_foot", "l_foot", "r_toes", "l_toes"})
        p.a.support.add(M().find_segment(s));
    for (const char* leg : {"r", "l"}) {
      p.a.state.q[M().find_dof(std::string(leg) + "_hip_x")] = -0.3;
      p.a.state.q[M().find_dof(std::string(leg) + "_knee_x")] = 0.6;
      p.a.state.q[M().find_dof(std::string(leg) + "_ankle_x")] = -0.3;
    }
    p.a.update();
    p.a.state.root_position.y -= test::lowest_capsule_surface(p.a);  // on the floor
    if (!supported) p.a.state.root_position.y += 0.01;               // floating: just above it
    p.a.update();
    p.b.state.root_orientation = test::yaw(M_PI);
    for (const char* leg : {"r", "l"}) {  // b's legs folded back: torso first
      p.b.state.q[M().find_dof(std::string(leg) + "_hip_x")] = 0.5;
      p.b.state.q[M().find_dof(std::string(leg) + "_knee_x")] = 2.0;
    }
    place_touching(p.a, p.b, Vec3(0.0, 0.0, 1.0), 0.01, Vec3(0.0, 0.55, 0.0));
    p.b.state.root_linear_velocity = Vec3(0.0, 0.0, -3.0);
    p.b.update();
    const Vec3 Pb0 = test::linear_momentum(p.b);
    auto refs = p.refs();
    pipeline.step(refs);
    ASSERT_GE(pipeline.contacts().size(), 1u);
    for (const Contact& c : pipeline.contacts()) ASSERT_NE(c.figure_b, kGround);
    p.a.update();
    p.b.update();
    b_momentum_change[supported ? 0 : 1] = test::linear_momentum(p.b).z - Pb0.z;
    EXPECT_LT(test::linear_momentum(p.a).z, 0.0);  // a was pushed backwards
    EXPECT_LE(test::largest_capsule_overlap(p.a, p.b), 1e-9);
    if (supported) {
      for (const char* foot : {"r_foot", "l_foot"}) {
        const int s = M().find_segment(foot);
        EXPECT_LT(glm::length(p.a.kin.angular_velocity[s]), 1e-9);
        EXPECT_LT(glm::length(p.a.kin.linear_velocity[s]), 1e-9);
      }
      EXPECT_EQ(pipeline.correction(0).y, 0.0);  // horizontal: a's feet stay on the floor
    }
  }
  EXPECT_GT(b_momentum_change[1], 1.0);
  EXPECT_GT(b_momentum_change[0], b_momentum_change[1]);
}

TEST(GroundContact, AFallingFigureIsStoppedWithFrictionWithinTheCone) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 8; ++trial) {
    CollisionSettings s;
    s.ground_friction = trial % 2 ? 0.1 : 0.8;
    CollisionPipeline pipeline(s);
    SceneFigure f(M());
    test::random_pose(M(), rng, 0.4, f.state);
    f.state.root_orientation = glm::normalize(Quat(1.0 + u(rng), u(rng), u(rng), u(rng)));
    f.update();
    f.state.root_position.y += -test::lowest_capsule_surface(f) - 0.03;  // 3 cm into the floor
    f.state.root_linear_velocity = Vec3(1.5 * u(rng), -3.0, 1.5 * u(rng));
    f.state.root_angular_velocity = Vec3(u(rng), u(rng), u(rng));
    f.update();
    std::vector<CollisionFigure> refs{f.ref()};
    const Kinematics before = f.kin;
    pipeline.step(refs);
    ASSERT_GE(pipeline.contacts().size(), 1u);
    EXPECT_GE(test::lowest_capsule_surface(f), -1e-3);  // the spec: nothing below −1 mm
    EXPECT_GE(test::lowest_capsule_surface(f), -1e-9);
    bool clamped = false;
    double largest_normal_impulse = 0.0;
    for (const Contact& c : pipeline.contacts()) {
      EXPECT_EQ(c.figure_b, kGround);
      const Vec3 tangential(c.impulse.x, 0.0, c.impulse.z);
      EXPECT_NEAR(c.impulse.y, c.normal_impulse, 1e-12);
      EXPECT_LE(glm::length(tangential),
                s.ground_friction * c.normal_impulse * (1.0 + 1e-12) + 1e-15);
      clamped |= c.normal_impulse > 0.1 &&
                 glm::length(tangential) > s.ground_friction * c.normal_impulse * (1.0 - 1e-9);
      largest_normal_impulse = std::max(largest_normal_impulse, c.normal_impulse);
      // The contacts no longer move into the floor (e = 0).
      // The contact's material point where the step left it: the free figure was taken out of
      // the floor through its joints (ground_depenetration.hpp), then translated.
      const int sg = c.segment_a;
      const Vec3 local = glm::transpose(before.rotation[sg]) * (c.point - before.origin[sg]);
      const Vec3 v = point_velocity(f.kin, sg, f.kin.origin[sg] + f.kin.rotation[sg] * local);
      if (c.normal_impulse > 0.0) {
        EXPECT_GT(v.y, -0.01) << "trial " << trial;
      }
    }
    EXPECT_GT(largest_normal_impulse, 1.0);
    if (s.ground_friction < 0.5) {
      EXPECT_TRUE(clamped) << "trial " << trial;  // sliding: on the cone
    }
  }
}

TEST(GroundContact, FallingFigureComesToRestOnTheFloorAndFeelsItsWeight) {
  // A crude integrator for a passive figure (no controller): Euler on the root and the joints,
  // gravity on the root (exact for a free articulated body: H⁻¹ G = [g, 0, …]), joint damping
  // so the limbs settle.  The collision stage is all that holds it up.
  const double dt = 1.0 / 30.0;
  const double mass = model_mass(M());
  CollisionPipeline pipeline;
  SceneFigure f(M());
  f.state.root_orientation =
      Quat(std::cos(-M_PI / 4), std::sin(-M_PI / 4), 0.0, 0.0);  // on its back
  f.update();
  f.state.root_position.y += 0.6 - test::lowest_capsule_surface(f);  // 60 cm up
  f.update();
  double lowest_seen = INFINITY;
  Vec3 reaction(0.0);
  int persisting = 0;
  for (int step = 0; step < 75; ++step) {
    BodyState& s = f.state;
    s.root_linear_velocity += kGravity * dt;
    s.root_position += s.root_linear_velocity * dt;
    s.root_orientation = glm::normalize(quat_from_rotation_vector(s.root_angular_velocity * dt) *
                                        s.root_orientation);
    s.q += s.qd * dt;
    s.qd *= 0.7;
    s.root_angular_velocity *= 0.9;
    f.update();
    std::vector<CollisionFigure> refs{f.ref()};
    pipeline.step(refs);
    lowest_seen = std::min(lowest_seen, test::lowest_capsule_surface(f));
    std::vector<ExternalForce> forces, through_pipeline;
    append_reaction_forces(pipeline.contacts(), 0, dt, forces);
    pipeline.append_reaction_forces(0, dt, through_pipeline);
    ASSERT_EQ(forces.size(), through_pipeline.size());
    for (size_t k = 0; k < forces.size(); ++k)
      EXPECT_EQ(forces[k].force, through_pipeline[k].force);
    reaction = Vec3(0.0);
    for (const ExternalForce& e : forces) reaction += e.force;
    persisting = static_cast<int>(forces.size());
  }
  EXPECT_GE(lowest_seen, -1e-3);
  f.update();
  EXPECT_LT(std::abs(test::linear_momentum(f).y) / mass, 0.05);  // at rest
  EXPECT_GT(f.kin.body_com.y, 0.05);                             // on the floor, not in it
  // Lying still, the floor's persisting reaction carries the weight.
  EXPECT_GT(persisting, 2);
  EXPECT_NEAR(reaction.y, mass * 9.81, 0.05 * mass * 9.81);
  EXPECT_LT(std::hypot(reaction.x, reaction.z), 0.05 * mass * 9.81);
}

TEST(CollisionReaction, OnlyPersistingContactsGiveForcesOppositeOnTheTwoFigures) {
  std::vector<Contact> contacts(2);
  contacts[0].figure_a = 0, contacts[0].figure_b = 1, contacts[0].segment_a = 2,
  contacts[0].segment_b = 5;
  contacts[0].impulse = Vec3(0.0, 0.0, 0.3);
  contacts[0].point = Vec3(1.0, 1.2, 0.0);
  contacts[0].persisting = true;
  contacts[1] = contacts[0];
  contacts[1].persisting = false;  // a new impact: no sustained force
  contacts.push_back(contacts[0]);
  contacts[2].impulse = Vec3(0.0);  // persisting but separating: nothing carried
  std::vector<ExternalForce> fa, fb;
  EXPECT_EQ(append_reaction_forces(contacts, 0, 0.1, fa), 1);
  EXPECT_EQ(append_reaction_forces(contacts, 1, 0.1, fb), 1);
  EXPECT_EQ(fa[0].segment, 2);
  EXPECT_EQ(fb[0].segment, 5);
  EXPECT_NEAR(fa[0].force.z, 3.0, 1e-12);
  EXPECT_NEAR(fb[0].force.z, -3.0, 1e-12);
  EXPECT_EQ(fa[0].point, contacts[0].point);
  EXPECT_THROW(append_reaction_forces(contacts, 0, 0.0, fa), Error);
  EXPECT_THROW(append_reaction_forces(contacts, 0, NAN, fa), Error);
}

TEST(CollisionPipeline, ContactIndicesListEachFiguresContacts) {
  CollisionPipeline pipeline;
  Pair p;
  face_to_face(p, 41);
  auto refs = p.refs();
  pipeline.step(refs);
  ASSERT_GE(pipeline.contacts().size(), 2u);
  for (int f = 0; f < 2; ++f) {
    size_t expected = 0;
    for (const Contact& c : pipeline.contacts()) expected += c.figure_a == f || c.figure_b == f;
    const auto idx = pipeline.contact_indices(f);
    EXPECT_EQ(idx.size(), expected);
    for (int k : idx)
      EXPECT_TRUE(pipeline.contacts()[k].figure_a == f || pipeline.contacts()[k].figure_b == f);
  }
  EXPECT_TRUE(pipeline.contact_indices(7).empty());
}

TEST(CollisionPipeline, ContactsPersistFromOneStepToTheNext) {
  CollisionPipeline pipeline;
  Pair p;
  face_to_face(p, 40);
  p.a.state.root_linear_velocity = Vec3(0.0);  // leaning on each other, no impact
  p.b.state.root_linear_velocity = Vec3(0.0);
  auto refs = p.refs();
  pipeline.step(refs);
  for (const Contact& c : pipeline.contacts()) EXPECT_FALSE(c.persisting);
  p.a.update();
  p.b.update();
  pipeline.step(refs);  // still touching (margin): the same contacts, now persisting
  ASSERT_GE(pipeline.contacts().size(), 1u);
  for (const Contact& c : pipeline.contacts()) EXPECT_TRUE(c.persisting);
}

TEST(CollisionPipeline, StepsAreDeterministic) {
  auto run = [](std::vector<BodyState>& out) {
    std::mt19937 rng(51);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto crowd = test::random_crowd(20, 2.5, rng);
    for (SceneFigure& f : crowd) {
      f.state.root_linear_velocity = Vec3(u(rng), 0.0, u(rng));
      f.update();
    }
    CollisionPipeline pipeline;
    for (int step = 0; step < 3; ++step) {
      auto refs = test::refs(crowd);
      pipeline.step(refs);
      for (SceneFigure& f : crowd) f.update();
    }
    for (SceneFigure& f : crowd) out.push_back(f.state);
    return pipeline.contacts().size();
  };
  std::vector<BodyState> a, b;
  const size_t na = run(a), nb = run(b);
  EXPECT_GT(na, 15u);
  EXPECT_EQ(na, nb);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].root_position, b[i].root_position);
    EXPECT_EQ(a[i].root_linear_velocity, b[i].root_linear_velocity);
    EXPECT_TRUE(a[i].qd == b[i].qd);  // bit for bit
  }
}

TEST(CollisionPipeline, BadSettingsAndMisuseAreClearErrors) {
  auto message = [](auto&& call) {
    try {
      call();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CollisionSettings s;
  s.restitution = 1.5;
  EXPECT_NE(message([&] { CollisionPipeline p(s); }).find("collision.restitution"),
            std::string::npos);
  s = {};
  s.ground_friction = -0.1;
  EXPECT_NE(message([&] { CollisionPipeline p(s); }).find("collision.ground_friction"),
            std::string::npos);
  s = {};
  s.iterations = 0;
  EXPECT_NE(message([&] { CollisionPipeline p(s); }).find("collision.iterations"),
            std::string::npos);
  s = {};
  s.contact_margin = NAN;
  EXPECT_NE(message([&] { CollisionPipeline p(s); }).find("collision.contact_margin"),
            std::string::npos);

  CollisionPipeline pipeline;
  SceneFigure f(M());
  f.update();
  std::vector<CollisionFigure> refs{f.ref()};
  refs[0].kinematics = nullptr;
  EXPECT_NE(message([&] { pipeline.step(refs); }).find("collision figure 0"), std::string::npos);
  refs[0] = f.ref();
  f.state.root_position.x += 1.0;  // moved after FK
  EXPECT_NE(message([&] { pipeline.step(refs); }).find("forward_kinematics"), std::string::npos);
  f.state.root_position.y = NAN;
  EXPECT_NE(message([&] { pipeline.step(refs); }).find("NaN"), std::string::npos);
  f.state.root_position.y = 1.0;
  f.update();
  refs[0].support.add(77);
  EXPECT_NE(message([&] { pipeline.step(refs); }).find("out of range"), std::string::npos);
}
