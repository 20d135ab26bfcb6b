// The collision stage on a thread pool (CollisionPipeline::step with a runner and each figure's
// own inverse inertia workspace) gives bitwise the results of the serial stage: the same
// contacts, impulses, velocities, corrections and tipping, step after step, on a crowd with
// every kind of contact — figures lying on the floor (islands of their own), standing figures
// pushed into each other (islands of several figures, supported), floating figures meeting in
// the air.  The world's tick relies on it (frames do not depend on the thread count).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "core/world/thread_pool.hpp"
#include "test_collision_scenes.hpp"

using namespace kinedyn;
using test::SceneFigure;

namespace {

const Model& M() { return test::humanoid(); }

// A crowd of 24: 8 lying on the floor (on the back or the front, 1–2 cm into it, falling at up
// to 1.5 m/s), 8 standing on both feet 0.6 m apart in a row (neighbours overlap), 8 floating
// in pairs that touch.
std::deque<SceneFigure> mixed_crowd(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::deque<SceneFigure> crowd;
  for (int i = 0; i < 8; ++i) {
    SceneFigure& f = crowd.emplace_back(M());
    test::random_pose(M(), rng, 0.3, f.state);
    const double tilt = (i % 2 ? 1.0 : -1.0) * M_PI / 4;  // on the back or the front
    f.state.root_orientation = test::yaw(0.8 * i) * Quat(std::cos(tilt), std::sin(tilt), 0.0, 0.0);
    f.state.root_position = Vec3(3.0 * i, 0.0, 5.0);
    f.update();
    f.state.root_position.y += -test::lowest_capsule_surface(f) - 0.01 - 0.001 * i;
    f.state.root_linear_velocity = Vec3(0.5 * u(rng), -1.5 * (0.5 + 0.5 * u(rng)), 0.5 * u(rng));
    f.state.root_angular_velocity = Vec3(u(rng), u(rng), u(rng));
    for (int d = 0; d < M().dof_count(); ++d) f.state.qd[d] = 2.0 * u(rng);
    f.update();
  }
  for (int i = 0; i < 8; ++i) {
    SceneFigure& f = crowd.emplace_back(M());
    test::random_pose(M(), rng, 0.2, f.state);
    f.state.root_position = Vec3(0.6 * i, M().standing_root_height, 0.0);
    f.state.root_orientation = test::yaw(0.3 * u(rng));
    f.state.root_linear_velocity = Vec3(i % 2 ? -1.0 : 1.0, 0.0, 0.3 * u(rng));
    f.support.add(M().find_segment("r_foot"));
    f.support.add(M().find_segment("l_foot"));
    f.update();
  }
  for (int i = 0; i < 8; ++i) {
    SceneFigure& f = crowd.emplace_back(M());
    test::random_pose(M(), rng, 0.5, f.state);
    f.state.root_position = Vec3(2.5 * (i / 2), 3.0, -6.0 + 0.45 * (i % 2));
    f.state.root_orientation = glm::normalize(Quat(1.0 + u(rng), u(rng), u(rng), u(rng)));
    f.state.root_linear_velocity = Vec3(0.0, 0.0, i % 2 ? -1.0 : 1.0);
    f.update();
  }
  return crowd;
}

struct CrowdRun {
  std::deque<SceneFigure> crowd;
  std::vector<std::unique_ptr<InverseInertia>> inertias;
  CollisionPipeline pipeline;
  std::vector<std::vector<Contact>> contacts;  // per step
  std::vector<std::vector<Vec3>> corrections;
  std::vector<std::vector<TippingImpulse>> tipping;

  CrowdRun(unsigned seed, bool own_inertias) : crowd(mixed_crowd(seed)) {
    if (own_inertias)
      for (size_t i = 0; i < crowd.size(); ++i)
        inertias.push_back(std::make_unique<InverseInertia>(M()));
  }

  void steps(int count, ParallelRunner* runner) {
    for (int s = 0; s < count; ++s) {
      auto refs = test::refs(crowd);
      for (size_t i = 0; i < inertias.size(); ++i) refs[i].inertia = inertias[i].get();
      pipeline.step(refs, runner);
      contacts.emplace_back(pipeline.contacts().begin(), pipeline.contacts().end());
      corrections.emplace_back();
      tipping.emplace_back();
      for (size_t i = 0; i < crowd.size(); ++i) {
        corrections.back().push_back(pipeline.correction(static_cast<int>(i)));
        tipping.back().push_back(pipeline.tipping(static_cast<int>(i)));
      }
      for (SceneFigure& f : crowd) {
        f.state.root_linear_velocity += kGravity * (1.0 / 30.0) * (f.support.count ? 0.0 : 1.0);
        f.state.root_position += f.state.root_linear_velocity * (1.0 / 30.0);
        f.update();
      }
    }
  }
};

void expect_same(const CrowdRun& a, const CrowdRun& b) {
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (size_t s = 0; s < a.contacts.size(); ++s) {
    ASSERT_EQ(a.contacts[s].size(), b.contacts[s].size()) << "step " << s;
    for (size_t k = 0; k < a.contacts[s].size(); ++k) {
      const Contact &x = a.contacts[s][k], &y = b.contacts[s][k];
      EXPECT_EQ(x.key(), y.key());
      EXPECT_EQ(x.impulse, y.impulse) << "step " << s << " contact " << k;  // bit for bit
      EXPECT_EQ(x.normal_impulse, y.normal_impulse);
      EXPECT_EQ(x.normal_velocity, y.normal_velocity);
      EXPECT_EQ(x.persisting, y.persisting);
    }
    for (size_t i = 0; i < a.crowd.size(); ++i) {
      EXPECT_EQ(a.corrections[s][i], b.corrections[s][i]);
      EXPECT_EQ(a.tipping[s][i].tips, b.tipping[s][i].tips);
      EXPECT_EQ(a.tipping[s][i].rate, b.tipping[s][i].rate);
      EXPECT_EQ(a.tipping[s][i].axis, b.tipping[s][i].axis);
    }
  }
  for (size_t i = 0; i < a.crowd.size(); ++i) {
    const BodyState &x = a.crowd[i].state, &y = b.crowd[i].state;
    EXPECT_EQ(x.root_position, y.root_position) << "figure " << i;
    EXPECT_EQ(x.root_linear_velocity, y.root_linear_velocity) << "figure " << i;
    EXPECT_EQ(x.root_angular_velocity, y.root_angular_velocity) << "figure " << i;
    EXPECT_TRUE(x.qd == y.qd) << "figure " << i;
  }
}

TEST(CollisionParallel, ThePoolGivesBitwiseTheSerialStage) {
  CrowdRun serial(7, false), one(7, true), pooled(7, true);
  world::ThreadPool single(1), pool(3);
  serial.steps(6, nullptr);
  one.steps(6, &single);
  pooled.steps(6, &pool);
  // The scene has what it is for: lying figures on the floor, figures touching each other, a
  // standing figure struck hard enough to tip.
  size_t ground = 0, between = 0, tips = 0;
  for (const Contact& c : serial.contacts[0]) (c.figure_b == kGround ? ground : between) += 1;
  for (const auto& step : serial.tipping)
    for (const TippingImpulse& t : step) tips += t.tips;
  EXPECT_GT(ground, 20u);
  EXPECT_GT(between, 10u);
  EXPECT_GT(tips, 0u);
  expect_same(serial, one);
  expect_same(serial, pooled);
}

TEST(CollisionParallel, FiguresWithoutTheirOwnWorkspaceShareOneSerially) {
  // Some figures with a workspace and some without: the stage falls back to the serial
  // preparation, with the same results.
  CrowdRun serial(11, false), mixed(11, true);
  for (size_t i = 0; i < mixed.inertias.size(); i += 3) mixed.inertias[i].reset();
  world::ThreadPool pool(2);
  serial.steps(4, nullptr);
  mixed.steps(4, &pool);
  expect_same(serial, mixed);
}

}  // namespace
