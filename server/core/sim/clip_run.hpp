#pragma once
// One character run through a clip under external input, frame by frame: the experiments of
// 2.6 (the squat under a load or an impulse) and the scenario CLI.  Every frame records the
// generated and the desired pose, the controller's diagnostics and the step's cost.
#include <chrono>
#include <vector>

#include "core/sim/character_simulation.hpp"
#include "core/sim/collision_pipeline.hpp"

namespace kinedyn {

struct TimedImpulse {
  int frame = 0;  // applied before this frame's step
  int segment = -1;
  Vec3 local_point{0.0};  // in the segment's frame
  Vec3 impulse{0.0};      // N·s, world
};

struct RunFrame {
  BodyState state;    // after the step
  BodyState desired;  // the clip at the same time
  double time = 0.0;
  SupportRegime regime = SupportRegime::Balanced;
  bool passive = false;
  PartControl arms, back, pelvis;
  Eigen::VectorXd torque, stress, tau_max, tau_min;                     // n
  Eigen::VectorXd delta_passive, delta_arms, delta_back, delta_pelvis;  // 6 + n
  double max_stress_ratio = 0.0;  // of θ̈_tracking (what the controller was asked)
  int stressed_dofs = 0;
  bool supported = true, balanced = true;
  glm::dvec2 zmp{0.0}, mmp{0.0};
  std::vector<glm::dvec2> support_polygon;
  double step_us = 0.0;  // controller + simulator + collision stage, this thread's CPU time
};

struct RunInput {
  const Clip* clip = nullptr;
  SimulationSettings settings;
  double hand_load_kg = 0.0;  // split between the hands, at the palms
  std::vector<TimedImpulse> impulses;
  int frames = -1;  // -1: the clip's length
};

/// Runs the character from the clip's first frame.  Throws kinedyn::Error for bad input.
std::vector<RunFrame> run_clip(const Model& model, const RunInput& input);

}  // namespace kinedyn
