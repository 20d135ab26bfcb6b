#include "core/action/keyframed_action.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "core/common/json_util.hpp"
#include "core/kinematics/limb_ik.hpp"
#include "core/math/bspline.hpp"

namespace kinedyn {

namespace {

using json_util::Json;
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kFrameRate = 30.0;
constexpr double kMaxDuration = 600.0;  // s: the longest keyframed action baked

std::string shortest(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// Channels: 0..2 root offset, 3..5 root rotation (pitch x, yaw y, roll z; R = Ry Rx Rz),
// then one per model DOF.
constexpr int kRootChannels = 6;

Mat3 root_rotation(double pitch, double yaw, double roll) {
  return axis_rotation(Axis::Y, yaw) * axis_rotation(Axis::X, pitch) * axis_rotation(Axis::Z, roll);
}

/// "l_"/"r_" counterpart of a joint-level name ("shoulder_z" → l_shoulder_z / r_shoulder_z).
void set_both(const Model& m, const json_util::Reader& r, const std::string& path,
              const std::string& name, double value, std::vector<double>& pose) {
  const int l = m.find_dof("l_" + name), rr = m.find_dof("r_" + name);
  if (l < 0 || rr < 0) r.fail(path, "no DOF pair l_" + name + " / r_" + name + " in the model");
  // Mirror across the sagittal plane: flexion (x) keeps its sign, twist (y) and
  // abduction (z) flip.
  const bool flips = m.dofs[l].axis != Axis::X;
  pose[kRootChannels + l] = value;
  pose[kRootChannels + rr] = flips ? -value : value;
}

}  // namespace

Clip build_keyframed_action(const std::string& text, const std::string& source,
                            const Model& model) {
  const Json j = json_util::parse(text, source);
  const json_util::Reader r{source};
  if (!j.is_object()) r.fail("(top)", "expected an object");
  const std::string format = r.string(j, "format", "(top)");
  if (format != "kinedyn-keyframes/1")
    r.fail("format", "unsupported format '" + format + "' (expected kinedyn-keyframes/1)");

  Clip clip;
  clip.name = r.string(j, "name", "(top)");
  if (clip.name.empty()) r.fail("name", "empty name");
  clip.source = source;
  clip.model = model.name;
  for (const auto& d : model.dofs) clip.dof_names.push_back(d.name);

  const int channels = kRootChannels + model.dof_count();
  const Json& keys = r.member(j, "keys", "(top)");
  if (!keys.is_array() || keys.size() < 2) r.fail("keys", "expected at least 2 keys");
  std::vector<double> times;
  std::vector<std::vector<double>> poses;
  for (size_t k = 0; k < keys.size(); ++k) {
    const std::string path = "keys[" + std::to_string(k) + "]";
    const Json& key = keys[k];
    const double t = r.number(key, "t", path);
    if (k == 0 && t != 0.0) r.fail(path + ".t", "the first key is at t = 0");
    if (k > 0 && !(t > times.back())) r.fail(path + ".t", "key times must increase");
    // An action is seconds long; a key at t = 1e9 would bake 3e10 frames before any check.
    if (!(t <= kMaxDuration))
      r.fail(path + ".t", "at most " + std::to_string(static_cast<int>(kMaxDuration)) + " s");
    std::vector<double> pose(channels, 0.0);
    if (key.contains("root_offset")) {
      const Vec3 o = r.vec3(key, "root_offset", path);
      pose[0] = o.x, pose[1] = o.y, pose[2] = o.z;
    }
    if (key.contains("root_rotation_deg")) {
      const Vec3 a = r.vec3(key, "root_rotation_deg", path) * kDeg;
      pose[3] = a.x, pose[4] = a.y, pose[5] = a.z;
    }
    if (key.contains("joints_deg")) {
      const Json& jd = key["joints_deg"];
      if (!jd.is_object()) r.fail(path + ".joints_deg", "expected an object of DOF name → degrees");
      for (auto it = jd.begin(); it != jd.end(); ++it) {
        const int d = model.find_dof(it.key());
        if (d < 0) r.fail(path + ".joints_deg", "unknown DOF '" + it.key() + "'");
        pose[kRootChannels + d] = r.number(jd, it.key(), path + ".joints_deg") * kDeg;
      }
    }
    if (key.contains("both_deg")) {
      const Json& jd = key["both_deg"];
      if (!jd.is_object())
        r.fail(path + ".both_deg", "expected an object of joint DOF name → degrees");
      for (auto it = jd.begin(); it != jd.end(); ++it)
        set_both(model, r, path + ".both_deg", it.key(),
                 r.number(jd, it.key(), path + ".both_deg") * kDeg, pose);
    }
    times.push_back(t);
    poses.push_back(std::move(pose));
  }

  const double duration = times.back();
  const int intervals = static_cast<int>(std::lround(duration * kFrameRate));
  if (intervals < 1 || std::abs(intervals / kFrameRate - duration) > 1e-9)
    r.fail("keys", "the last key time must be a whole number of 1/30 s frames");
  clip.frame_time = 1.0 / kFrameRate;
  clip.frame_count = intervals + 1;
  clip.t_total = duration;
  clip.t_init = r.number_or(j, "t_init", std::min(0.3, duration / 3), "(top)");
  clip.t_term = r.number_or(j, "t_term", std::min(0.3, duration / 3), "(top)");
  clip.loop = false;

  // Constraint timelines, as given (build_clip validates coverage and order).
  if (j.contains("constraints")) {
    const Json& cs = j["constraints"];
    if (!cs.is_object()) r.fail("constraints", "expected an object of part → intervals");
    for (auto it = cs.begin(); it != cs.end(); ++it) {
      ClipPart part;
      if (!parse_clip_part(it.key(), part))
        r.fail("constraints", "unknown part '" + it.key() + "'");
      const Json& list = it.value();
      if (!list.is_array()) r.fail("constraints." + it.key(), "expected [[begin, end, kind], ...]");
      for (size_t i = 0; i < list.size(); ++i) {
        const std::string path = "constraints." + it.key() + "[" + std::to_string(i) + "]";
        const Json& iv = list[i];
        if (!iv.is_array() || iv.size() != 3 || !iv[0].is_number() || !iv[1].is_number() ||
            !iv[2].is_string())
          r.fail(path, "expected [begin, end, \"angular\"|\"spatial\"|\"supporting\"]");
        ConstraintInterval c;
        c.begin = iv[0].get<double>();
        c.end = iv[1].get<double>();
        // Within the action: the support IK below indexes frames by these times.
        if (!(c.begin >= 0.0 && c.begin < c.end && c.end <= duration + 1e-9))
          r.fail(path, "expected 0 <= begin < end <= " + shortest(duration) + " (the last key)");
        if (!parse_constraint(iv[2].get<std::string>(), c.kind))
          r.fail(path, "unknown constraint kind");
        clip.constraints[static_cast<int>(part)].push_back(c);
      }
    }
  }

  // One spline per channel through the keys; sample every frame.
  std::vector<CubicBSpline> splines;
  std::vector<double> values(times.size());
  for (int c = 0; c < channels; ++c) {
    for (size_t k = 0; k < times.size(); ++k) values[k] = poses[k][c];
    splines.push_back(CubicBSpline::interpolate(times, values));
  }
  clip.root_position.resize(clip.frame_count);
  clip.root_orientation.resize(clip.frame_count);
  clip.joint_angles.resize(clip.frame_count, model.dof_count());
  const Vec3 rest_root(0.0, model.standing_root_height, 0.0);
  for (int f = 0; f < clip.frame_count; ++f) {
    const double t = f * clip.frame_time;
    clip.root_position[f] =
        rest_root + Vec3(splines[0].value(t), splines[1].value(t), splines[2].value(t));
    clip.root_orientation[f] =
        to_quat(root_rotation(splines[3].value(t), splines[4].value(t), splines[5].value(t)));
    for (int d = 0; d < model.dof_count(); ++d)
      clip.joint_angles(f, d) = splines[kRootChannels + d].value(t);
  }

  // Supporting limbs: hold the end segment where it was when the support began (IK).  A foot
  // is put flat on the ground there (its rest height, its keyed heading); a hand is held
  // where the keyed pose puts it.
  static constexpr ClipPart kLimbPart[kLimbCount] = {ClipPart::RightFoot, ClipPart::LeftFoot,
                                                     ClipPart::RightHand, ClipPart::LeftHand};
  BodyState s = BodyState::standing(model);
  Kinematics k(model);
  forward_kinematics(model, s, k);
  std::array<double, kLimbCount> rest_height{};
  for (int li = 0; li < kLimbCount; ++li) rest_height[li] = k.origin[model.limbs[li].segments[2]].y;
  for (int li = 0; li < kLimbCount; ++li) {
    const Limb& limb = model.limbs[li];
    const auto& timeline = clip.constraints[static_cast<int>(kLimbPart[li])];
    for (const ConstraintInterval& iv : timeline) {
      if (iv.kind != Constraint::Supporting) continue;
      const int f0 = static_cast<int>(std::ceil(iv.begin * kFrameRate - 1e-9));
      const int f1 =
          std::min(clip.frame_count - 1, static_cast<int>(std::floor(iv.end * kFrameRate + 1e-9)));
      LimbTarget anchor;
      for (int f = f0; f <= f1; ++f) {
        s.root_position = clip.root_position[f];
        s.root_orientation = clip.root_orientation[f];
        s.q = clip.joint_angles.row(f).transpose();
        forward_kinematics(model, s, k);
        if (f == f0) {
          anchor.position = k.origin[limb.segments[2]];
          anchor.orientation = k.rotation[limb.segments[2]];
          if (li <= static_cast<int>(LimbId::LeftLeg)) {
            const Vec3 forward = anchor.orientation * Vec3(0, 0, 1);
            anchor.position.y = rest_height[li];
            anchor.orientation = axis_rotation(Axis::Y, std::atan2(forward.x, forward.z));
          }
        }
        anchor.swivel = limb_swivel(model, limb.id, k);
        const LimbIkResult ik = solve_limb_ik(model, limb.id, k.rotation[limb.base_segment],
                                              k.origin[limb.base_segment], anchor);
        if (!ik.reachable)
          r.fail("constraints", std::string(limb_name(limb.id)) +
                                    " cannot stay on its support at t = " +
                                    std::to_string(f * clip.frame_time) + " s (out of reach)");
        for (int i = 0; i < 7; ++i) clip.joint_angles(f, limb.dofs[i]) = ik.angles[i];
      }
    }
  }
  build_clip(clip);
  return clip;
}

Clip load_keyframed_action(const std::string& path, const Model& model) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw input_error(path, 0, "cannot open action file");
  std::stringstream ss;
  ss << in.rdbuf();
  return build_keyframed_action(ss.str(), path, model);
}

}  // namespace kinedyn
