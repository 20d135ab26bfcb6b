#pragma once
// Shared helpers for the C++ tests.
#include <random>
#include <string>

#include "core/common/data_dir.hpp"
#include "core/model/model.hpp"
#include "core/model/state.hpp"

namespace kinedyn::test {

inline std::string source_path(const std::string& rel) { return kinedyn::source_dir() + "/" + rel; }

inline const Model& humanoid() {
  static const Model m = load_model_file(source_path("data/models/humanoid.json"));
  return m;
}

/// A random state: angles uniform within limits, rates and root velocities in [-2, 2].
inline BodyState random_state(const Model& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BodyState s = BodyState::standing(m);
  for (int i = 0; i < m.dof_count(); ++i) {
    const auto& d = m.dofs[i];
    s.q[i] = d.lower + (d.upper - d.lower) * 0.5 * (u(rng) + 1.0);
    s.qd[i] = 2.0 * u(rng);
  }
  s.root_position = Vec3(u(rng), 1.0 + 0.2 * u(rng), u(rng));
  s.root_orientation = glm::normalize(Quat(1.0 + u(rng), u(rng), u(rng), u(rng)));
  s.root_linear_velocity = Vec3(u(rng), u(rng), u(rng));
  s.root_angular_velocity = Vec3(u(rng), u(rng), u(rng));
  return s;
}

}  // namespace kinedyn::test
