#include "core/reaction/reaction_settings.hpp"

#include "core/common/error.hpp"
#include "core/math/types.hpp"

namespace kinedyn {

namespace {

void require(bool ok, const char* field, const char* what) {
  if (!ok) throw Error(std::string("reaction settings: ") + field + " must be " + what);
}

}  // namespace

void validate(const ReactionSettings& s) {
  const struct {
    double v;
    const char* name;
  } nonneg[] = {{s.step_speed_min, "step_speed_min"},       {s.step_speed_max, "step_speed_max"},
                {s.step_acceleration, "step_acceleration"}, {s.fall_speed, "fall_speed"},
                {s.fall_acceleration, "fall_acceleration"}, {s.k_root, "k_root"}};
  for (const auto& f : nonneg) require(is_finite(f.v) && f.v >= 0.0, f.name, "finite and >= 0");
  require(s.step_speed_min < s.step_speed_max, "step_speed_min", "below step_speed_max");
  require(is_finite(s.k_foot) && s.k_foot > 0.0, "k_foot", "finite and > 0");
  require(is_finite(s.t_recovery) && s.t_recovery > 0.0, "t_recovery", "finite and > 0 s");
  require(is_finite(s.step_zmp_excursion) && s.step_zmp_excursion > 0.0, "step_zmp_excursion",
          "finite and > 0 m");
  require(is_finite(s.step_settle) && s.step_settle >= 0.0, "step_settle", "finite and >= 0 s");
  require(is_finite(s.rest_speed) && s.rest_speed > 0.0, "rest_speed", "finite and > 0 m/s");
  require(is_finite(s.rest_rate) && s.rest_rate > 0.0, "rest_rate", "finite and > 0 rad/s");
  require(is_finite(s.rest_joint_rate) && s.rest_joint_rate > 0.0, "rest_joint_rate",
          "finite and > 0 rad/s");
  require(is_finite(s.rest_timeout) && s.rest_timeout > 0.0, "rest_timeout", "finite and > 0 s");
}

}  // namespace kinedyn
