// Retargeting (retarget.hpp).
#include "core/motion/retarget.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/common/error.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/kinematics/limb_ik.hpp"
#include "core/math/rotation.hpp"

namespace kinedyn {

namespace {

constexpr double kPi = std::numbers::pi;

/// The shortest rotation taking unit vector a onto unit vector b.
Quat rotation_between(const Vec3& a, const Vec3& b) {
  const double d = glm::dot(a, b);
  if (d < -1.0 + 1e-12) {  // opposite: any perpendicular axis
    Vec3 axis = glm::cross(a, Vec3(1, 0, 0));
    if (glm::length(axis) < 1e-6) axis = glm::cross(a, Vec3(0, 1, 0));
    axis = glm::normalize(axis);
    return Quat(0.0, axis.x, axis.y, axis.z);
  }
  const Vec3 c = glm::cross(a, b);
  return glm::normalize(Quat(1.0 + d, c.x, c.y, c.z));
}

/// The closest rotation about one coordinate axis to R (Frobenius): the angle of the 2×2 block.
double closest_axis_angle(const Mat3& r, Axis axis) {
  const int i = static_cast<int>(axis), j = (i + 1) % 3, k = (i + 2) % 3;
  return std::atan2(at(r, k, j) - at(r, j, k), at(r, j, j) + at(r, k, k));
}

/// A segment's joint angles that best produce the local rotation `local`.
void decompose_joint(const Model& m, int seg, const Mat3& local, Eigen::VectorXd& q) {
  const Segment& s = m.segments[seg];
  if (s.dof_count == 3) {
    Vec3 a;
    decompose_tait_bryan(
        local,
        {m.dofs[s.first_dof].axis, m.dofs[s.first_dof + 1].axis, m.dofs[s.first_dof + 2].axis}, a);
    for (int k = 0; k < 3; ++k) q[s.first_dof + k] = a[k];
  } else if (s.dof_count == 2) {
    const Axis a0 = m.dofs[s.first_dof].axis, a1 = m.dofs[s.first_dof + 1].axis;
    const Axis a2 = static_cast<Axis>(3 - static_cast<int>(a0) - static_cast<int>(a1));
    Vec3 a;
    decompose_tait_bryan(local, {a0, a1, a2}, a);  // the third rotation is dropped
    q[s.first_dof] = a[0];
    q[s.first_dof + 1] = a[1];
  } else if (s.dof_count == 1) {
    q[s.first_dof] = closest_axis_angle(local, m.dofs[s.first_dof].axis);
  }
}

/// Swivel of a limb (limb_ik.hpp's convention): the hinge axis direction `a` about the
/// root→end direction `n`, both in the base frame, from u = n × (−Z), v = n × u.
double swivel_angle(const Vec3& n, const Vec3& a) {
  Vec3 u = glm::cross(n, Vec3(0.0, 0.0, -1.0));
  const double len = glm::length(u);
  if (len < 1e-12) return 0.0;
  u /= len;
  const Vec3 v = glm::cross(n, u);
  return std::atan2(glm::dot(a, v), glm::dot(a, u));
}

int limb_of_upper(const Model& m, int seg) {
  for (int l = 0; l < kLimbCount; ++l)
    if (m.limbs[l].segments[0] == seg) return l;
  return -1;
}

bool is_limb_lower_or_end(const Model& m, int seg) {
  for (const Limb& l : m.limbs)
    if (l.segments[1] == seg || l.segments[2] == seg) return true;
  return false;
}

bool is_leg(LimbId id) { return id == LimbId::RightLeg || id == LimbId::LeftLeg; }

}  // namespace

double facing_angle(const SourceSkeleton& skeleton, int left_hip, int right_hip) {
  const std::vector<Vec3> rest = source_rest_positions(skeleton);
  const Vec3 left = rest[left_hip] - rest[right_hip];
  const Vec3 forward = glm::cross(Vec3(left.x, 0.0, left.z), Vec3(0.0, 1.0, 0.0));
  if (glm::length(forward) < 1e-9) return 0.0;
  return -std::atan2(forward.x, forward.z);
}

void make_joint_angles_continuous(const Model& model, Eigen::MatrixXd& q) {
  const double two_pi = 2.0 * kPi;
  auto nearest = [&](double x, double ref) { return x - two_pi * std::round((x - ref) / two_pi); };
  auto excess = [&](int dof, double x) {
    const Dof& d = model.dofs[dof];
    return std::max(0.0, std::max(d.lower - x, x - d.upper));
  };
  // Frame to frame: the nearest equivalent triple.
  for (const Segment& s : model.segments) {
    if (s.dof_count != 3) continue;
    const int d = s.first_dof;
    for (int f = 1; f < q.rows(); ++f) {
      const Vec3 prev(q(f - 1, d), q(f - 1, d + 1), q(f - 1, d + 2));
      const Vec3 a(q(f, d), q(f, d + 1), q(f, d + 2));
      const Vec3 b(a.x + kPi, kPi - a.y, a.z + kPi);
      Vec3 best(0.0);
      double best_dist = 1e300;
      for (const Vec3& cand : {a, b}) {
        const Vec3 c(nearest(cand.x, prev.x), nearest(cand.y, prev.y), nearest(cand.z, prev.z));
        const double dist = glm::length(c - prev);
        if (dist < best_dist) best_dist = dist, best = c;
      }
      for (int k = 0; k < 3; ++k) q(f, d + k) = best[k];
    }
  }
  // Whole trajectories: the equivalent that stays inside the limits best (still continuous):
  // a shift by 2π per DOF, and for a 3-DOF joint the other Tait–Bryan branch as a whole.
  auto shift_into_limits = [&](int dof) {
    const Dof& d = model.dofs[dof];
    const double centre = 0.5 * (d.lower + d.upper);
    q.col(dof).array() -= two_pi * std::round((q.col(dof).mean() - centre) / two_pi);
  };
  auto cost = [&](int first, int count) {
    double c = 0.0;
    for (int f = 0; f < q.rows(); ++f)
      for (int k = first; k < first + count; ++k) c += excess(k, q(f, k));
    return c;
  };
  for (const Segment& s : model.segments) {
    if (s.dof_count == 0) continue;
    const int d = s.first_dof;
    for (int k = 0; k < s.dof_count; ++k) shift_into_limits(d + k);
    if (s.dof_count != 3) continue;
    const Eigen::MatrixXd kept = q.middleCols(d, 3);
    const double kept_cost = cost(d, 3);
    q.col(d).array() += kPi;
    q.col(d + 1) = (kPi - q.col(d + 1).array()).matrix();
    q.col(d + 2).array() += kPi;
    for (int k = 0; k < 3; ++k) shift_into_limits(d + k);
    if (cost(d, 3) >= kept_cost) q.middleCols(d, 3) = kept;
  }
}

SourceFloor fit_source_floor(const std::vector<std::array<Vec3, 2>>& ankles, double dt) {
  SourceFloor floor;
  const int n = static_cast<int>(ankles.size());
  // Planted samples: ankle speed under 0.15 m/s (central differences).
  struct Planted {
    int side;
    Vec3 p;
  };
  std::vector<Planted> planted;
  for (int f = 0; f < n; ++f) {
    const int f0 = std::max(0, f - 1), f1 = std::min(n - 1, f + 1);
    if (f1 == f0) continue;
    for (int side = 0; side < 2; ++side) {
      const double speed = glm::length(ankles[f1][side] - ankles[f0][side]) / ((f1 - f0) * dt);
      if (speed < 0.15) planted.push_back({side, ankles[f][side]});
    }
  }
  // The slope is fitted only along horizontal directions the planted points span (0.5 m or
  // more): along a straight walk, not across it, where two feet side by side say nothing.
  if (planted.size() >= 10) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& pp : planted) mean += Eigen::Vector2d(pp.p.x, pp.p.z);
    mean /= static_cast<double>(planted.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& pp : planted) {
      const Eigen::Vector2d d(pp.p.x - mean[0], pp.p.z - mean[1]);
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    std::vector<Eigen::Vector2d> dirs;
    for (int k = 1; k >= 0; --k) {  // major direction first
      const Eigen::Vector2d e = eig.eigenvectors().col(k);
      double lo = 1e300, hi = -1e300;
      for (const auto& pp : planted) {
        const double s1 = e.dot(Eigen::Vector2d(pp.p.x - mean[0], pp.p.z - mean[1]));
        lo = std::min(lo, s1), hi = std::max(hi, s1);
      }
      if (hi - lo >= 0.5) dirs.push_back(e);
    }
    if (!dirs.empty()) {
      const int m = 2 + static_cast<int>(dirs.size());
      Eigen::MatrixXd a = Eigen::MatrixXd::Zero(static_cast<int>(planted.size()), m);
      Eigen::VectorXd b(static_cast<int>(planted.size()));
      for (size_t i = 0; i < planted.size(); ++i) {
        const Eigen::Vector2d d(planted[i].p.x - mean[0], planted[i].p.z - mean[1]);
        a(static_cast<int>(i), planted[i].side) = 1.0;
        for (size_t k = 0; k < dirs.size(); ++k)
          a(static_cast<int>(i), 2 + static_cast<int>(k)) = dirs[k].dot(d);
        b[static_cast<int>(i)] = planted[i].p.y;
      }
      // Both feet must be present for two intercepts; else one shared.
      if (a.col(0).sum() < 1 || a.col(1).sum() < 1) {
        a.col(0) += a.col(1);
        a.col(1).setZero();
        a(0, 1) = 1e-9;  // keeps the system regular; the column carries no data
      }
      const Eigen::VectorXd sol = a.colPivHouseholderQr().solve(b);
      Eigen::Vector2d slope = Eigen::Vector2d::Zero();
      for (size_t k = 0; k < dirs.size(); ++k) slope += sol[2 + static_cast<int>(k)] * dirs[k];
      if (sol.allFinite() && slope.norm() < std::tan(5.0 * kPi / 180.0)) {
        floor.slope_x = slope[0];
        floor.slope_z = slope[1];
        floor.planted_points = static_cast<int>(planted.size());
      }
    }
  }
  for (int side = 0; side < 2; ++side) {
    double lo = 1e300;
    for (int f = 0; f < n; ++f) lo = std::min(lo, floor.height(ankles[f][side]));
    floor.ankle_floor[side] = lo;
  }
  return floor;
}

RetargetedMotion retarget_motion(const SourceMotion& src, const Model& model, const BoundMap& map,
                                 const RetargetOptions& options, RetargetReport& report,
                                 const std::vector<std::array<double, 2>>* foot_lift) {
  if (!(options.frame_time > 0)) throw Error("retarget: frame_time must be > 0");
  const SourceSkeleton& sk = src.skeleton;
  const auto& bind = map.segments;
  const int nseg = model.segment_count();
  report = RetargetReport{};
  report.map = map.name;

  auto src_joint = [&](int seg) { return bind[seg].source_joint; };
  const Limb& rleg = model.limb(LimbId::RightLeg);
  const Limb& lleg = model.limb(LimbId::LeftLeg);

  // 1. Facing.
  report.facing_angle = facing_angle(sk, src_joint(lleg.segments[0]), src_joint(rleg.segments[0]));
  const Quat facing = quat_from_rotation_vector(Vec3(0.0, report.facing_angle, 0.0));

  // 2. Rest-pose alignment per segment, in the model's world frame.
  std::vector<Quat> align(nseg, Quat(1.0, 0.0, 0.0, 0.0));
  for (int s = 0; s < nseg; ++s)
    if (bind[s].align)
      align[s] = rotation_between(bind[s].model_direction, facing * bind[s].source_direction);

  // Lengths: model and source limb lengths, the model's standing ankle heights.
  const std::vector<Vec3> src_rest = source_rest_positions(sk);
  std::vector<Vec3> model_rest(nseg, Vec3(0.0));
  for (int s = 1; s < nseg; ++s)
    model_rest[s] = model_rest[model.segments[s].parent] + model.segments[s].joint_offset;
  auto limb_lengths = [&](const Limb& l, double& model_len, double& src_len) {
    model_len = glm::length(model.segments[l.segments[1]].joint_offset) +
                glm::length(model.segments[l.segments[2]].joint_offset);
    const Vec3 a = src_rest[src_joint(l.segments[0])], b = src_rest[src_joint(l.segments[1])],
               c = src_rest[src_joint(l.segments[2])];
    src_len = glm::length(b - a) + glm::length(c - b);
  };
  // Legs share one scale (the root and both feet are placed in one scaled world); each arm,
  // placed relative to its shoulder, has its own, so that a straight source arm is a straight
  // model arm.
  double legs_m = 0, legs_s = 0, arms_m = 0, arms_s = 0;
  std::array<double, kLimbCount> k_limb{};
  for (const Limb& l : model.limbs) {
    double lm, ls;
    limb_lengths(l, lm, ls);
    if (!(ls > 1e-6))
      throw input_error(map.name, 0,
                        std::string("the source's ") + limb_name(l.id) + " has zero length");
    (is_leg(l.id) ? legs_m : arms_m) += lm;
    (is_leg(l.id) ? legs_s : arms_s) += ls;
    k_limb[static_cast<int>(l.id)] = lm / ls;
  }
  const double k_leg = legs_m / legs_s;
  report.leg_scale = k_leg;
  report.arm_scale = arms_m / arms_s;
  const Vec3 hip_centre_model = 0.5 * (model.segments[rleg.segments[0]].joint_offset +
                                       model.segments[lleg.segments[0]].joint_offset);

  // Output frames.
  const double dt = options.frame_time;
  const double duration = src.duration();
  if (!(duration <= kMaxRetargetSeconds))
    throw input_error(src.source, 0,
                      "the motion lasts " + std::to_string(duration) + " s; at most " +
                          std::to_string(static_cast<int>(kMaxRetargetSeconds)) +
                          " s can be retargeted");
  const double whole = std::floor(duration / dt + 1e-6) + 1;
  if (!(whole <= kMaxRetargetFrames))
    throw input_error(src.source, 0,
                      "the motion would be " + std::to_string(whole) + " output frames; at most " +
                          std::to_string(static_cast<int>(kMaxRetargetFrames)));
  const int frames = static_cast<int>(whole);
  if (frames < 2) throw input_error(src.source, 0, "the motion is shorter than one output frame");
  report.frames = frames;
  if (foot_lift && static_cast<int>(foot_lift->size()) != frames)
    throw Error("retarget: foot_lift needs one entry per output frame");

  // Source world poses at the output times (facing applied).
  std::vector<std::vector<Vec3>> src_pos(frames);
  std::vector<std::vector<Quat>> src_rot(frames);
  {
    std::vector<Quat> lr;
    std::vector<Vec3> lt, wp;
    std::vector<Mat3> wr;
    for (int f = 0; f < frames; ++f) {
      source_local_pose(src, f * dt, lr, lt);
      source_world_pose(sk, lr, lt, wr, wp);
      src_pos[f].resize(sk.size());
      src_rot[f].resize(sk.size());
      for (int j = 0; j < sk.size(); ++j) {
        src_pos[f][j] = facing * wp[j];
        src_rot[f][j] = facing * to_quat(wr[j]) * glm::conjugate(facing);
      }
    }
  }

  // 4. Floor: fitted to the planted source ankles; the model's standing ankle heights.
  const Limb* legs[2] = {&rleg, &lleg};
  {
    std::vector<std::array<Vec3, 2>> ankles(frames);
    for (int f = 0; f < frames; ++f)
      for (int side = 0; side < 2; ++side)
        ankles[f][side] = src_pos[f][src_joint(legs[side]->segments[2])];
    report.floor = fit_source_floor(ankles, dt);
  }
  const SourceFloor& floor = report.floor;
  for (int side = 0; side < 2; ++side)
    report.model_ankle_height[side] =
        model.standing_root_height + model_rest[legs[side]->segments[2]].y;
  const double floor_mean = 0.5 * (floor.ankle_floor[0] + floor.ankle_floor[1]);
  const double ankle_mean = 0.5 * (report.model_ankle_height[0] + report.model_ankle_height[1]);
  // A source point's place in the model's world: scaled by k, its height measured from the
  // floor, a planted ankle landing at the model's standing ankle height.
  auto placed = [&](const Vec3& p, double src_floor, double model_height) {
    return Vec3(k_leg * p.x, k_leg * (floor.height(p) - src_floor) + model_height, k_leg * p.z);
  };

  RetargetedMotion out;
  out.frame_time = dt;
  out.root_position.resize(frames);
  out.root_orientation.resize(frames);
  out.q = Eigen::MatrixXd::Zero(frames, model.dof_count());
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.dof_count());
  std::vector<Mat3> rot(nseg);
  std::vector<Vec3> origin(nseg);
  std::vector<Quat> goal(nseg);

  for (int f = 0; f < frames; ++f) {
    const auto& P = src_pos[f];
    const auto& R = src_rot[f];
    q.setZero();
    // Goal world rotations of the mapped segments (source bone rotation × rest alignment).
    for (int s = 0; s < nseg; ++s)
      goal[s] =
          src_joint(s) >= 0 ? glm::normalize(R[src_joint(s)] * align[s]) : Quat(1.0, 0.0, 0.0, 0.0);

    // Root: pelvis orientation from its joint; position from the hip centre.
    const Quat pelvis = goal[0];
    rot[0] = to_mat3(pelvis);
    const Vec3 hips_src = 0.5 * (P[src_joint(rleg.segments[0])] + P[src_joint(lleg.segments[0])]);
    const std::array<double, 2> lift =
        foot_lift ? (*foot_lift)[f] : std::array<double, 2>{0.0, 0.0};
    const Vec3 hips =
        placed(hips_src, floor_mean, ankle_mean) + Vec3(0.0, 0.5 * (lift[0] + lift[1]), 0.0);
    origin[0] = hips - rot[0] * hip_centre_model;
    out.root_position[f] = origin[0];
    out.root_orientation[f] = pelvis;

    for (int s = 1; s < nseg; ++s) {
      const Segment& seg = model.segments[s];
      const int p = seg.parent;
      origin[s] = origin[p] + rot[p] * seg.joint_offset;
      const int li = limb_of_upper(model, s);
      if (li >= 0) {
        const Limb& limb = model.limbs[li];
        const int ju = src_joint(limb.segments[0]), jm = src_joint(limb.segments[1]),
                  je = src_joint(limb.segments[2]);
        LimbTarget target;
        if (is_leg(limb.id)) {
          const int side = limb.id == LimbId::RightLeg ? 0 : 1;
          target.position =
              placed(P[je], floor.ankle_floor[side], report.model_ankle_height[side]) +
              Vec3(0.0, lift[side], 0.0);
        } else {
          target.position = origin[s] + k_limb[li] * (P[je] - P[ju]);
        }
        target.orientation = to_mat3(goal[limb.segments[2]]);
        // The hinge axis: the source limb's plane normal, on the side the source's own upper
        // bone puts the model's hinge axis; that axis alone while the limb is nearly straight.
        const Vec3 upper = P[jm] - P[ju], lower = P[je] - P[jm];
        const Vec3 normal = glm::cross(upper, lower);
        const double lu = glm::length(upper), ll = glm::length(lower), ln = glm::length(normal);
        const Vec3 fallback = goal[limb.segments[0]] * axis_vector(model.dofs[limb.dofs[3]].axis);
        Vec3 hinge = fallback;
        if (lu > 1e-9 && ll > 1e-9 && ln > 1e-12) {
          Vec3 plane = normal / ln;
          if (glm::dot(plane, fallback) < 0) plane = -plane;
          const double w = std::clamp((ln / (lu * ll) - 0.05) / 0.15, 0.0, 1.0);
          hinge = plane * w + fallback * (1.0 - w);
        }
        const Mat3 bt = glm::transpose(rot[limb.base_segment]);
        const Vec3 reach = bt * (target.position - origin[s]);
        if (glm::length(reach) > 1e-9)
          target.swivel = swivel_angle(glm::normalize(reach), bt * hinge);
        const LimbIkResult ik = solve_limb_ik(model, limb.id, rot[limb.base_segment],
                                              origin[limb.base_segment], target);
        for (int k = 0; k < 7; ++k) q[limb.dofs[k]] = ik.angles[k];
        // How far the end joint stays from its target (out of reach: the closest pose).
        const Mat3 r_upper = rot[p] * joint_rotation(model, s, q);
        const Mat3 r_lower = r_upper * joint_rotation(model, limb.segments[1], q);
        const Vec3 end = origin[s] + r_upper * model.segments[limb.segments[1]].joint_offset +
                         r_lower * model.segments[limb.segments[2]].joint_offset;
        const double miss = glm::length(end - target.position);
        report.worst_miss[li] = std::max(report.worst_miss[li], miss);
        if (miss > 1e-3) ++report.unreachable_frames[li];
      } else if (!is_limb_lower_or_end(model, s) && src_joint(s) >= 0) {
        decompose_joint(model, s, glm::transpose(rot[p]) * to_mat3(goal[s]), q);
      }
      rot[s] = rot[p] * joint_rotation(model, s, q);
    }
    out.q.row(f) = q.transpose();
  }

  make_joint_angles_continuous(model, out.q);

  // Limits: report, never clamp.
  for (int d = 0; d < model.dof_count(); ++d) {
    const Dof& dof = model.dofs[d];
    DofLimitViolation v;
    v.dof = d;
    v.min = out.q.col(d).minCoeff();
    v.max = out.q.col(d).maxCoeff();
    for (int f = 0; f < frames; ++f)
      if (out.q(f, d) < dof.lower - 1e-9 || out.q(f, d) > dof.upper + 1e-9) ++v.frames;
    if (v.frames > 0) report.limit_violations.push_back(v);
  }
  return out;
}

}  // namespace kinedyn
