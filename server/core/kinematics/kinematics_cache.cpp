#include "core/kinematics/kinematics_cache.hpp"

#include <cstring>

namespace kinedyn {

KinematicsStamp::KinematicsStamp(const Model& m)
    : pose(7 + m.dof_count(), 0.0),
      rates(6 + m.dof_count(), 0.0),
      acceleration(6 + m.dof_count(), 0.0),
      moved(m.segments.size(), 0) {}

namespace {

// Bitwise comparison and copy of the inputs (a NaN equals itself, +0 and -0 differ: exactly
// the inputs for which the passes give bitwise the same results).
class Inputs {
 public:
  explicit Inputs(std::vector<double>& v) : v_(v) {}
  bool same(const void* p, size_t bytes) {
    const bool s = std::memcmp(v_.data() + at_, p, bytes) == 0;
    at_ += bytes / sizeof(double);
    return s;
  }
  void put(const void* p, size_t bytes) {
    std::memcpy(v_.data() + at_, p, bytes);
    at_ += bytes / sizeof(double);
  }

 private:
  std::vector<double>& v_;
  size_t at_ = 0;
};

bool fits(const std::vector<double>& v, size_t fixed, const Eigen::VectorXd& x) {
  return v.size() == fixed + static_cast<size_t>(x.size());
}

bool same_pose(const KinematicsStamp& k, const BodyState& s) {
  Inputs in(const_cast<std::vector<double>&>(k.pose));
  return fits(k.pose, 7, s.q) && in.same(&s.root_position, sizeof(Vec3)) &&
         in.same(&s.root_orientation, sizeof(Quat)) &&
         in.same(s.q.data(), sizeof(double) * s.q.size());
}

// With positions recorded for a state with the same root as `s`: marks in k.moved the
// segments whose joint angles differ from the recorded ones and says whether any does not
// (false: the root differs, nothing is marked).
bool mark_moved_segments(const Model& model, KinematicsStamp& k, const BodyState& s) {
  Inputs in(k.pose);
  if (!fits(k.pose, 7, s.q) || !in.same(&s.root_position, sizeof(Vec3)) ||
      !in.same(&s.root_orientation, sizeof(Quat)))
    return false;
  const double* recorded = k.pose.data() + 7;
  k.moved[0] = 0;
  for (int i = 1; i < model.segment_count(); ++i) {
    const Segment& seg = model.segments[i];
    k.moved[i] = std::memcmp(recorded + seg.first_dof, s.q.data() + seg.first_dof,
                             sizeof(double) * seg.dof_count) != 0;
  }
  return true;
}

bool same_rates(const KinematicsStamp& k, const BodyState& s) {
  Inputs in(const_cast<std::vector<double>&>(k.rates));
  return fits(k.rates, 6, s.qd) && in.same(&s.root_linear_velocity, sizeof(Vec3)) &&
         in.same(&s.root_angular_velocity, sizeof(Vec3)) &&
         in.same(s.qd.data(), sizeof(double) * s.qd.size());
}

bool same_acceleration(const KinematicsStamp& k, const BodyAcceleration& a) {
  Inputs in(const_cast<std::vector<double>&>(k.acceleration));
  return fits(k.acceleration, 6, a.qdd) && in.same(&a.root_linear, sizeof(Vec3)) &&
         in.same(&a.root_angular, sizeof(Vec3)) &&
         in.same(a.qdd.data(), sizeof(double) * a.qdd.size());
}

}  // namespace

void cached_forward_kinematics(const Model& model, const BodyState& state, Kinematics& out) {
  KinematicsStamp& k = out.stamp;
  if (k.positions && k.model == &model) {
    if (same_pose(k, state)) return;
    // Only joint angles changed (a limb re-solved onto its anchor, say): the segments they
    // move, and nothing else, are placed anew; bitwise what the whole pass would give.
    if (k.moved.size() == model.segments.size() && mark_moved_segments(model, k, state))
      refresh_forward_kinematics(model, state, k.moved, out);  // clears the flags
    else
      forward_kinematics(model, state, out);
  } else {
    forward_kinematics(model, state, out);  // clears the flags
  }
  if (!fits(k.pose, 7, state.q)) return;  // another model's size: computed, not recorded
  Inputs in(k.pose);
  in.put(&state.root_position, sizeof(Vec3));
  in.put(&state.root_orientation, sizeof(Quat));
  in.put(state.q.data(), sizeof(double) * state.q.size());
  k.model = &model;
  k.positions = true;
}

void cached_forward_velocities(const Model& model, const BodyState& state, Kinematics& out) {
  KinematicsStamp& k = out.stamp;
  if (k.velocities && k.model == &model && same_pose(k, state) && same_rates(k, state)) return;
  const bool positions = k.positions;
  forward_velocities(model, state, out);  // clears velocities and accelerations
  // Recorded only on top of recorded positions (whose state the caller says this is).
  if (!positions || !fits(k.rates, 6, state.qd)) return;
  Inputs in(k.rates);
  in.put(&state.root_linear_velocity, sizeof(Vec3));
  in.put(&state.root_angular_velocity, sizeof(Vec3));
  in.put(state.qd.data(), sizeof(double) * state.qd.size());
  k.velocities = true;
}

void cached_forward_accelerations(const Model& model, const BodyState& state,
                                  const BodyAcceleration& acc, Kinematics& out) {
  KinematicsStamp& k = out.stamp;
  if (k.accelerations && k.model == &model && same_pose(k, state) && same_rates(k, state) &&
      same_acceleration(k, acc))
    return;
  const bool velocities = k.velocities;
  forward_accelerations(model, state, acc, out);  // clears accelerations
  if (!velocities || !fits(k.acceleration, 6, acc.qdd)) return;
  Inputs in(k.acceleration);
  in.put(&acc.root_linear, sizeof(Vec3));
  in.put(&acc.root_angular, sizeof(Vec3));
  in.put(acc.qdd.data(), sizeof(double) * acc.qdd.size());
  k.accelerations = true;
}

}  // namespace kinedyn
