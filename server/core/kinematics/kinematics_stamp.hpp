#pragma once
// What a Kinematics' passes were last computed from, bit for bit, so that a pass asked again
// for the same inputs can be skipped (kinematics_cache.hpp).  One step of a character runs
// tracking control, inverse dynamics, the ZMP and the mass matrix on the same state, and each
// used to recompute the same forward kinematics (41% of the step's instructions).  Sized once
// for a model; recording and comparing allocate nothing.
#include <cstdint>
#include <vector>

#include "core/model/model.hpp"

namespace kinedyn {

struct KinematicsStamp {
  explicit KinematicsStamp(const Model& model);

  // Which passes hold the recorded inputs.  A pass run without recording (the plain
  // forward_* functions) clears its flag and those of the passes after it.
  bool positions = false, velocities = false, accelerations = false;
  const Model* model = nullptr;
  std::vector<double> pose;          // root position (3), orientation (4), q (n)
  std::vector<double> rates;         // root linear and angular velocity (6), q̇ (n)
  std::vector<double> acceleration;  // root linear and angular (6), q̈ (n)
  std::vector<unsigned char> moved;  // per segment: scratch of the partial positions pass
};

}  // namespace kinedyn
