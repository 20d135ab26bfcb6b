#include "core/sim/collision_settings.hpp"

#include <string>

#include "core/common/error.hpp"
#include "core/math/types.hpp"

namespace kinedyn {

namespace {

void check_range(const char* field, double value, double lo, double hi) {
  if (!is_finite(value) || value < lo || value > hi)
    throw Error(std::string(field) + " is " + std::to_string(value) + ", must be finite and in [" +
                std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

void check_count(const char* field, int value, int lo, int hi) {
  if (value < lo || value > hi)
    throw Error(std::string(field) + " is " + std::to_string(value) + ", must be in [" +
                std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

}  // namespace

void CollisionSettings::validate() const {
  check_range("collision.restitution", restitution, 0.0, 1.0);
  check_range("collision.ground_restitution", ground_restitution, 0.0, 1.0);
  check_range("collision.friction", friction, 0.0, 1e6);
  check_range("collision.ground_friction", ground_friction, 0.0, 1e6);
  check_count("collision.iterations", iterations, 1, 1000);
  check_count("collision.position_passes", position_passes, 1, 1000);
  check_range("collision.contact_margin", contact_margin, 0.0, 1.0);
  check_range("collision.ground_joint_impedance", ground_joint_impedance, 0.0, 1e6);
  impact.validate();
}

void ImpactSupport::validate() const {
  check_range("impact.duration", duration, 0.0, 1.0);
  check_range("impact.contact_height", contact_height, 0.0, 0.1);
  check_range("impact.joint_impedance", joint_impedance, 0.0, 1e6);
  check_range("impact.strike_impedance", strike_impedance, 0.0, 1e6);
}

void ImpulseLimits::validate() const {
  if (!is_finite(max_impulse) || !(max_impulse > 0.0))
    throw Error("impulse limits: max_impulse is " + std::to_string(max_impulse) +
                ", must be finite and > 0");
  check_range("impulse limits: max_point_distance", max_point_distance, 0.0, 1e6);
}

}  // namespace kinedyn
