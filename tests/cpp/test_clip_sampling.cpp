// Clip sampling: interpolation of the frames, continuity of value, velocity and acceleration
// across frame boundaries, velocities and accelerations against finite differences (the root
// orientation's ω and α included), clamping, extremum points, constraints, and no allocation.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include "core/common/error.hpp"
#include "core/math/rotation.hpp"
#include "core/motion/clip.hpp"
#include "core/motion/clip_import.hpp"
#include "test_helpers.hpp"

// Counting allocations, to check that sampling allocates nothing.  (Not inlined, so that the
// compiler does not pair malloc/free with new/delete at call sites and warn.)
static std::atomic<long> g_allocations{0};
[[gnu::noinline]] void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new[](std::size_t n) { return operator new(n); }
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace kinedyn {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;

/// A clip from analytic trajectories, 30 Hz over `seconds`: the root turns by more than π
/// about Y (orientation hemispheres and rotation-vector wrap), the frames' quaternions
/// alternate sign.
Clip synthetic_clip(double seconds = 2.0, int dofs = 4) {
  Clip c;
  c.name = "synthetic";
  c.frame_time = 1.0 / 30.0;
  c.frame_count = static_cast<int>(std::lround(seconds * 30.0)) + 1;
  c.joint_angles.resize(c.frame_count, dofs);
  for (int f = 0; f < c.frame_count; ++f) {
    const double t = f * c.frame_time;
    c.root_position.push_back(Vec3(std::sin(t), 1.0 + 0.1 * std::cos(2 * t), 0.5 * t));
    Quat q = quat_from_rotation_vector(Vec3(0.3 * std::sin(t), 2.0 * t, 0.2 * std::cos(3 * t)));
    c.root_orientation.push_back(f % 2 ? -q : q);
    for (int j = 0; j < dofs; ++j)
      c.joint_angles(f, j) = 0.5 * std::sin(kTwoPi * (j + 1) * 0.5 * t + j);
  }
  build_clip(c);
  return c;
}

double angle_between(const Quat& a, const Quat& b) {
  return glm::length(rotation_vector(glm::conjugate(a) * b));
}

const Clip& walk() {
  static const Clip c = [] {
    ImportOptions o;
    o.skip_frames = 1;
    return import_clip(test::source_path("data/mocap/cmu/02_01.bvh"), o).clip;
  }();
  return c;
}

TEST(ClipSampling, PassesThroughEveryFrame) {
  for (const Clip* c : {new Clip(synthetic_clip()), new Clip(walk())}) {
    ClipSample s = ClipSample::for_clip(*c);
    for (int f = 0; f < c->frame_count; ++f) {
      sample_clip(*c, f * c->frame_time, s);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.root_position[k], c->root_position[f][k], 1e-12);
      EXPECT_LT(angle_between(s.root_orientation, c->root_orientation[f]), 1e-10)
          << c->name << " frame " << f;
      for (int j = 0; j < c->dof_count(); ++j) EXPECT_NEAR(s.q[j], c->joint_angles(f, j), 1e-12);
    }
    delete c;
  }
}

/// Value, velocity and acceleration just before and just after every interior frame: a jump
/// in any of them would show as a difference of the order of the value itself.
void expect_c2_across_frames(const Clip& c) {
  ClipSample a = ClipSample::for_clip(c), b = ClipSample::for_clip(c);
  const double eps = 1e-10;
  auto close = [](double x, double y) { return std::abs(x - y) <= 1e-6 * (1.0 + std::abs(x)); };
  auto close3 = [&](const Vec3& x, const Vec3& y) {
    return close(x.x, y.x) && close(x.y, y.y) && close(x.z, y.z);
  };
  for (int f = 1; f < c.frame_count - 1; ++f) {
    const double t = f * c.frame_time;
    sample_clip(c, t - eps, a);
    sample_clip(c, t + eps, b);
    EXPECT_TRUE(close3(a.root_position, b.root_position)) << c.name << " " << f;
    EXPECT_TRUE(close3(a.root_linear_velocity, b.root_linear_velocity)) << c.name << " " << f;
    EXPECT_TRUE(close3(a.root_linear_acceleration, b.root_linear_acceleration))
        << c.name << " " << f;
    EXPECT_LT(angle_between(a.root_orientation, b.root_orientation), 1e-8);
    EXPECT_TRUE(close3(a.root_angular_velocity, b.root_angular_velocity)) << c.name << " " << f;
    EXPECT_TRUE(close3(a.root_angular_acceleration, b.root_angular_acceleration))
        << c.name << " " << f;
    for (int j = 0; j < c.dof_count(); ++j) {
      EXPECT_TRUE(close(a.q[j], b.q[j]));
      EXPECT_TRUE(close(a.qd[j], b.qd[j])) << c.name << " frame " << f << " dof " << j;
      EXPECT_TRUE(close(a.qdd[j], b.qdd[j])) << c.name << " frame " << f << " dof " << j;
    }
  }
}

TEST(ClipSampling, ContinuousUpToAccelerationAcrossFrames) {
  expect_c2_across_frames(synthetic_clip());
  expect_c2_across_frames(walk());
}

TEST(ClipSampling, AccelerationsActuallyChangeAtFrames) {
  // The check above could pass for a clip sampled as a constant; this one shows the
  // accelerations are not: they differ between neighbouring frames of the walk.
  const Clip& c = walk();
  ClipSample a = ClipSample::for_clip(c), b = ClipSample::for_clip(c);
  sample_clip(c, 10 * c.frame_time, a);
  sample_clip(c, 11 * c.frame_time, b);
  EXPECT_GT((a.qdd - b.qdd).cwiseAbs().maxCoeff(), 1.0);
  EXPECT_GT(glm::length(a.root_angular_acceleration - b.root_angular_acceleration), 0.01);
}

/// Derivatives against central differences at random times inside frames.
void expect_derivatives_match_differences(const Clip& c, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, c.t_total);
  ClipSample s = ClipSample::for_clip(c), lo = ClipSample::for_clip(c),
             hi = ClipSample::for_clip(c);
  const double h = 1e-5;
  for (int n = 0; n < 50; ++n) {
    double t = u(rng);
    const double phase = std::fmod(t, c.frame_time);
    if (phase < 2 * h || phase > c.frame_time - 2 * h || t < 2 * h || t > c.t_total - 2 * h)
      continue;
    sample_clip(c, t, s);
    sample_clip(c, t - h, lo);
    sample_clip(c, t + h, hi);
    const Vec3 v_fd = (hi.root_position - lo.root_position) / (2 * h);
    const Vec3 a_fd = (hi.root_linear_velocity - lo.root_linear_velocity) / (2 * h);
    EXPECT_LT(glm::length(v_fd - s.root_linear_velocity), 1e-6 * (1 + glm::length(v_fd)));
    EXPECT_LT(glm::length(a_fd - s.root_linear_acceleration), 1e-4 * (1 + glm::length(a_fd)));
    // ω (world) from the orientation: rotation vector of q(t+h) q(t−h)⁻¹ over 2h.
    const Vec3 w_fd =
        rotation_vector(hi.root_orientation * glm::conjugate(lo.root_orientation)) / (2 * h);
    const Vec3 al_fd = (hi.root_angular_velocity - lo.root_angular_velocity) / (2 * h);
    EXPECT_LT(glm::length(w_fd - s.root_angular_velocity), 1e-5 * (1 + glm::length(w_fd)))
        << c.name << " t " << t;
    EXPECT_LT(glm::length(al_fd - s.root_angular_acceleration), 1e-4 * (1 + glm::length(al_fd)))
        << c.name << " t " << t;
    for (int j = 0; j < c.dof_count(); ++j) {
      const double qd_fd = (hi.q[j] - lo.q[j]) / (2 * h), qdd_fd = (hi.qd[j] - lo.qd[j]) / (2 * h);
      EXPECT_NEAR(s.qd[j], qd_fd, 1e-6 * (1 + std::abs(qd_fd)));
      EXPECT_NEAR(s.qdd[j], qdd_fd, 1e-4 * (1 + std::abs(qdd_fd)));
    }
  }
}

TEST(ClipSampling, DerivativesMatchFiniteDifferences) {
  expect_derivatives_match_differences(synthetic_clip(), 1);
  expect_derivatives_match_differences(walk(), 2);
}

TEST(ClipSampling, FollowsTheAnalyticTrajectoryBetweenFrames) {
  // Between frames the spline stays close to the curve the frames came from (30 Hz samples of
  // smooth functions): a C2 interpolant, not a step or a polyline.
  const Clip c = synthetic_clip();
  ClipSample s = ClipSample::for_clip(c);
  for (double t = 0.2; t < 1.8; t += 0.0371) {
    sample_clip(c, t, s);
    EXPECT_NEAR(s.root_position.x, std::sin(t), 1e-5);
    EXPECT_NEAR(s.root_linear_velocity.x, std::cos(t), 1e-3);
    const Quat q =
        quat_from_rotation_vector(Vec3(0.3 * std::sin(t), 2.0 * t, 0.2 * std::cos(3 * t)));
    EXPECT_LT(angle_between(s.root_orientation, q), 1e-4) << t;
    EXPECT_NEAR(s.q[0], 0.5 * std::sin(kTwoPi * 0.5 * t), 1e-4);
  }
}

TEST(ClipSampling, ClampsTimeButRejectsNaN) {
  const Clip c = synthetic_clip();
  ClipSample s = ClipSample::for_clip(c), e = ClipSample::for_clip(c);
  sample_clip(c, -5.0, s);
  sample_clip(c, 0.0, e);
  EXPECT_EQ(s.root_position, e.root_position);
  sample_clip(c, c.t_total + 3.0, s);
  sample_clip(c, c.t_total, e);
  EXPECT_EQ(s.q, e.q);
  EXPECT_NEAR(s.q[1], c.joint_angles(c.frame_count - 1, 1), 1e-12);
  EXPECT_THROW(sample_clip(c, std::nan(""), s), Error);
  EXPECT_THROW(sample_clip(c, INFINITY, s), Error);
  EXPECT_THROW(constraint_at(c, ClipPart::Root, std::nan("")), Error);
}

TEST(ClipSampling, AllocatesNothing) {
  const Clip& c = walk();
  ClipSample s = ClipSample::for_clip(c);
  double sum = 0.0;
  const long before = g_allocations.load();
  for (int n = 0; n < 1000; ++n) {
    sample_clip(c, n * 0.00283, s);
    sum += s.q[0] +
           static_cast<double>(constraint_at(c, ClipPart::LeftFoot, n * 0.003) ==
                               Constraint::Supporting) +
           next_extremum(c, 7, n * 0.002);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

// ---- extremum points (2.4.1) ---------------------------------------------------------------

TEST(ClipExtrema, TurningPointsOfSmoothTrajectories) {
  Clip c;
  c.name = "waves";
  c.frame_count = 31;  // 1 s
  c.joint_angles.resize(31, 2);
  for (int f = 0; f < 31; ++f) {
    const double t = f / 30.0;
    c.root_position.push_back(Vec3(std::sin(kTwoPi * t), 1.0, 0.0));
    c.root_orientation.push_back(
        quat_from_rotation_vector(Vec3(0.0, 0.6 * std::sin(kTwoPi * t), 0.0)));
    c.joint_angles(f, 0) = 0.5 * std::cos(kTwoPi * t);       // extremum at 0.5 (and the ends)
    c.joint_angles(f, 1) = 0.2 + 1e-5 * std::sin(40.0 * t);  // ripples under the threshold
  }
  build_clip(c);
  ASSERT_EQ(c.extremum_ranges.size(), 8u);
  auto expect_times = [&](int coord, std::vector<double> times, double tol) {
    ASSERT_EQ(c.extrema(coord).size(), times.size()) << "coordinate " << coord;
    for (size_t k = 0; k < times.size(); ++k)
      EXPECT_NEAR(c.extrema(coord)[k], times[k], tol) << coord;
  };
  expect_times(0, {0.25, 0.75, 1.0}, 2e-3);  // root x
  expect_times(1, {1.0}, 0.0);               // root y constant
  expect_times(4, {0.25, 0.75, 1.0}, 2e-3);  // root rotation about Y
  expect_times(3, {1.0}, 0.0);
  expect_times(6, {0.5, 1.0}, 2e-3);
  expect_times(7, {1.0}, 0.0);
  EXPECT_NEAR(next_extremum(c, 0, 0.1), 0.25, 2e-3);
  EXPECT_NEAR(next_extremum(c, 0, 0.3), 0.75, 2e-3);
  EXPECT_DOUBLE_EQ(next_extremum(c, 0, 0.8), 1.0);
  EXPECT_DOUBLE_EQ(next_extremum(c, 0, 5.0), 1.0);
  EXPECT_NEAR(next_extremum(c, 6, 0.0), 0.5, 2e-3);
  EXPECT_THROW(next_extremum(c, 8, 0.1), Error);
  EXPECT_THROW(next_extremum(c, -1, 0.1), Error);
}

TEST(ClipExtrema, RotationCoordinateStaysContinuousPastPi) {
  // Yaw 0 → 4 rad and back: the rotation vector relative to frame 0 wraps at π, the
  // coordinate must not (one turning point, at the top).
  Clip c;
  c.name = "spin";
  c.frame_count = 61;
  c.joint_angles.resize(61, 0);
  for (int f = 0; f < 61; ++f) {
    const double t = f / 30.0;
    c.root_position.push_back(Vec3(0.0, 1.0, 0.0));
    c.root_orientation.push_back(
        quat_from_rotation_vector(Vec3(0.0, 4.0 * std::sin(M_PI * t / 2.0), 0.0)));
  }
  build_clip(c);
  ASSERT_EQ(c.extrema(4).size(), 2u);
  EXPECT_NEAR(c.extrema(4)[0], 1.0, 2e-3);
  EXPECT_DOUBLE_EQ(c.extrema(4)[1], 2.0);
}

TEST(ClipExtrema, EveryCoordinateOfAnImportedClipEndsAtTtotal) {
  const Clip& c = walk();
  ASSERT_EQ(static_cast<int>(c.extremum_ranges.size()), c.extremum_coordinate_count());
  for (int k = 0; k < c.extremum_coordinate_count(); ++k) {
    const std::span<const double> e = c.extrema(k);
    ASSERT_FALSE(e.empty());
    EXPECT_DOUBLE_EQ(e.back(), c.t_total);
    EXPECT_TRUE(std::is_sorted(e.begin(), e.end()));
  }
  // A walk's hip flexion turns twice per stride (about 1.1 s): several turning points.
  const auto it = std::find(c.dof_names.begin(), c.dof_names.end(), "r_hip_x");
  ASSERT_NE(it, c.dof_names.end());
  const int hip_x = 6 + static_cast<int>(it - c.dof_names.begin());
  EXPECT_GE(c.extrema(hip_x).size(), 4u);
}

// ---- constraints ---------------------------------------------------------------------------

TEST(ClipConstraints, LookupAndValidation) {
  Clip c = synthetic_clip(1.0);
  c.constraints[static_cast<int>(ClipPart::RightFoot)] = {{0.0, 0.4, Constraint::Supporting},
                                                          {0.4, 1.0, Constraint::Angular}};
  build_clip(c);
  EXPECT_EQ(constraint_at(c, ClipPart::RightFoot, 0.2), Constraint::Supporting);
  EXPECT_EQ(constraint_at(c, ClipPart::RightFoot, 0.4), Constraint::Angular);
  EXPECT_EQ(constraint_at(c, ClipPart::RightFoot, -1.0), Constraint::Supporting);
  EXPECT_EQ(constraint_at(c, ClipPart::RightFoot, 9.0), Constraint::Angular);
  EXPECT_EQ(constraint_at(c, ClipPart::Root, 0.5), Constraint::Spatial);  // default
  EXPECT_EQ(constraint_at(c, ClipPart::LeftHand, 0.5), Constraint::Angular);

  Clip gap = synthetic_clip(1.0);
  gap.constraints[1] = {{0.0, 0.4, Constraint::Supporting}, {0.5, 1.0, Constraint::Angular}};
  EXPECT_THROW(build_clip(gap), Error);
  Clip short_cover = synthetic_clip(1.0);
  short_cover.constraints[2] = {{0.0, 0.9, Constraint::Supporting}};
  EXPECT_THROW(build_clip(short_cover), Error);
}

TEST(ClipBuild, RejectsBadFrameData) {
  Clip one = synthetic_clip(1.0);
  one.frame_count = 1;
  EXPECT_THROW(build_clip(one), Error);
  Clip sizes = synthetic_clip(1.0);
  sizes.root_position.pop_back();
  EXPECT_THROW(build_clip(sizes), Error);
  Clip nan = synthetic_clip(1.0);
  nan.joint_angles(3, 1) = std::nan("");
  EXPECT_THROW(build_clip(nan), Error);
  Clip zero_q = synthetic_clip(1.0);
  zero_q.root_orientation[2] = Quat(0.0, 0.0, 0.0, 0.0);
  EXPECT_THROW(build_clip(zero_q), Error);
  Clip phases = synthetic_clip(1.0);
  phases.t_init = 2.0;
  EXPECT_THROW(build_clip(phases), Error);
}

TEST(ClipBuild, AnglesLoseTheir2PiJumps) {
  Clip c = synthetic_clip(1.0, 1);
  for (int f = 10; f < c.frame_count; ++f) c.joint_angles(f, 0) += kTwoPi;  // a wrap in the data
  c.extremum_times.clear();
  c.extremum_ranges.clear();
  build_clip(c);
  const Clip ref = synthetic_clip(1.0, 1);
  for (int f = 0; f < c.frame_count; ++f)
    EXPECT_NEAR(c.joint_angles(f, 0), ref.joint_angles(f, 0), 1e-12);
}

}  // namespace
}  // namespace kinedyn
