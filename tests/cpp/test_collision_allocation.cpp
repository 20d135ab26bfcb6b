// Nothing allocates on the per-tick path (DESIGN.md): steps of the collision stage on a crowd
// that keeps colliding (figures against figures, falling figures against the floor, supported
// figures), and external impulses, with every heap allocation counted.  This binary replaces
// malloc (malloc_counter.hpp: glibc's documented replacement by interposition, forwarding to
// glibc's own allocator), so Eigen's allocations are counted as well as operator new's (which calls
// malloc).  Under AddressSanitizer, which owns malloc, the replacement is left out and the test
// only checks the behaviour.
#include <gtest/gtest.h>

#include <cstddef>
#include <random>

#include "core/sim/impulse_response.hpp"
#include "malloc_counter.hpp"
#include "test_collision_scenes.hpp"

using namespace kinedyn;

namespace {

// Euler on root and joints, gravity on the root, so the scene keeps changing from step to step.
void integrate(test::SceneFigure& f, double dt) {
  BodyState& s = f.state;
  if (s.root_position.y > 1.2) s.root_linear_velocity += kGravity * dt;
  s.root_position += s.root_linear_velocity * dt;
  s.q += s.qd * dt;
  s.qd *= 0.8;
  forward_kinematics(*f.model, s, f.kin);
}

}  // namespace

TEST(CollisionAllocation, SteadyStepsAndImpulsesAllocateNothing) {
  const Model& m = test::humanoid();
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto crowd = test::random_crowd(32, 3.3, rng);
  for (size_t i = 0; i < crowd.size(); ++i) {
    test::SceneFigure& f = crowd[i];
    f.state.root_linear_velocity = Vec3(0.5 * u(rng), 0.0, 0.5 * u(rng));
    if (i % 3 == 0) {  // standing on both feet
      f.support.add(m.find_segment("r_foot"));
      f.support.add(m.find_segment("l_foot"));
    } else if (i % 3 == 1) {  // falling
      f.state.root_position.y += 0.2;
      f.state.root_linear_velocity.y = -2.0;
    }
    f.update();
  }
  auto refs = test::refs(crowd);
  CollisionPipeline pipeline;
  pipeline.reserve(m, 64, 4096);
  InverseInertia inv(m);
  const double dt = 1.0 / 30.0;
  long allocations = 0;
  size_t most_contacts = 0;
  for (int step = 0; step < 16; ++step) {
    for (test::SceneFigure& f : crowd) integrate(f, dt);
    allocations += allocations_in([&] {
      pipeline.step(refs);
      test::SceneFigure& hit = crowd[step % crowd.size()];
      forward_kinematics(m, hit.state, hit.kin);
      const int chest = m.find_segment("chest");
      apply_impulse(m, hit.state, nullptr, chest, hit.kin.origin[chest], Vec3(0.0, 0.0, 5.0),
                    hit.support, ImpulseLimits{}, inv);
    });
    most_contacts = std::max(most_contacts, pipeline.contacts().size());
  }
  EXPECT_GT(most_contacts, 30u);  // a crowd that really collides
  if (kMallocCounting) {
    EXPECT_EQ(allocations, 0);
  }
  for (const test::SceneFigure& f : crowd) {
    EXPECT_TRUE(f.state.qd.allFinite());
    EXPECT_TRUE(is_finite(f.state.root_position));
  }
}

TEST(CollisionAllocation, TheCounterSeesEigenAndVectorAllocations) {
  // The counting itself works (else the test above could not fail).
  if (!kMallocCounting) GTEST_SKIP() << "AddressSanitizer owns malloc";
  Eigen::VectorXd v;
  std::vector<int> w;
  EXPECT_GE(allocations_in([&] {
              v.resize(1000);
              w.resize(10);
            }),
            2);
  v.setZero();
  EXPECT_EQ(v.sum() + w.size(), 10.0);
}
