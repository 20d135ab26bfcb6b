#pragma once
// Retargeting a captured motion onto a Model by a joint-name map (retarget_map.hpp).
//
// Per output frame (resampled to frame_time, 30 Hz by default):
// 1. Facing: the source is turned about +Y so that its rest pose faces +Z with its left side
//    to +X, as the model's.
// 2. Rest-pose alignment: a mapped segment's world rotation is the source bone's world
//    rotation relative to its rest pose, times the fixed rotation that takes the model's rest
//    bone direction onto the source's (the sources' rest poses are T-poses or other; the
//    model's is arms down).  Segments are then decomposed into their joints' axis order
//    (decompose_tait_bryan); unmapped segments keep zero angles.
// 3. Limbs (7 DOF, 3.3.1) are placed by analytic IK (solve_limb_ik): the end joint (ankle /
//    wrist) goes where the source's goes, scaled by the limb-length ratio; the swivel angle is
//    the source limb's plane; the end segment keeps the source's orientation.  This is how a
//    source's 3-DOF knee or elbow is projected onto the model's 1-DOF hinge: the hinge angle
//    reproduces the source's hip–ankle (shoulder–wrist) distance.
// 4. Height: the root (hip centre) follows the source's, scaled by the leg-length ratio k; the
//    feet follow the source's ankles, scaled by k, with each source ankle's lowest height
//    mapped to the model's standing ankle height — so a foot on the source's floor is on the
//    model's ground (y = 0).  Heights are measured from the source's floor, a plane fitted to
//    the planted ankles (captures are often a little tilted: CMU 02_01 rises 3 cm over 3 m).
//
// Joint limits are respected in the sense the team asks: nothing is clamped; every DOF that
// leaves its limits is listed in the report with the frames and the range it reached.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "core/model/model.hpp"
#include "core/motion/retarget_map.hpp"
#include "core/motion/source_motion.hpp"

namespace kinedyn {

struct RetargetOptions {
  double frame_time = 1.0 / 30.0;  // output sampling, s
};

/// The longest motion retargeted (s) and the most output frames: a two-frame file with a
/// frame time of hours would otherwise ask for millions of frames.  Every shipped and CMU
/// motion is well under a minute.
inline constexpr double kMaxRetargetSeconds = 600.0;
inline constexpr double kMaxRetargetFrames = 72000.0;  // 600 s at 120 Hz

struct DofLimitViolation {
  int dof = -1;
  int frames = 0;           // frames outside [lower, upper]
  double min = 0, max = 0;  // range reached over the clip, rad
};

/// The source's floor: height(x, z) = slope_x x + slope_z z (+ a per-foot ankle height).
struct SourceFloor {
  double slope_x = 0.0, slope_z = 0.0;
  std::array<double, 2> ankle_floor{};  // lowest ankle height above the plane: right, left
  int planted_points = 0;               // ankle samples the slope was fitted to (0: level)
  double height(const Vec3& p) const { return p.y - slope_x * p.x - slope_z * p.z; }
};

/// Fits the floor to the ankles where they are planted (slower than 0.15 m/s): least squares
/// y = a_foot + slope · (x, z).  The slope is kept only when the planted points spread over
/// 0.5 m or more and it is under 5°; else the floor is level.  `ankles[f][side]` in metres,
/// facing applied, frames dt apart.
SourceFloor fit_source_floor(const std::vector<std::array<Vec3, 2>>& ankles, double dt);

struct RetargetReport {
  std::string map;
  double facing_angle = 0.0;                   // rad about +Y applied to the source
  double leg_scale = 1.0;                      // model leg length / source leg length (k)
  double arm_scale = 1.0;                      // model arm length / source arm length
  SourceFloor floor;                           // heights of the source measured from here
  std::array<double, 2> model_ankle_height{};  // model ankle height standing (m): right, left
  int frames = 0;
  std::array<int, 4> unreachable_frames{};  // per LimbId: end joint missed by more than 1 mm
  std::array<double, 4> worst_miss{};       // per LimbId, m
  std::vector<DofLimitViolation> limit_violations;
};

struct RetargetedMotion {
  double frame_time = 1.0 / 30.0;
  std::vector<Vec3> root_position;
  std::vector<Quat> root_orientation;
  Eigen::MatrixXd q;  // frames × dof_count
  int frame_count() const { return static_cast<int>(root_position.size()); }
};

/// `foot_lift` (optional, one entry per output frame): a vertical shift of the right and left
/// ankle targets, the root shifted by their mean (ground pinning, foot_pinning.hpp).
RetargetedMotion retarget_motion(const SourceMotion& source, const Model& model,
                                 const BoundMap& map, const RetargetOptions& options,
                                 RetargetReport& report,
                                 const std::vector<std::array<double, 2>>* foot_lift = nullptr);

/// Rotation angle about +Y that turns a source skeleton's rest pose to face +Z, from its hip
/// joints (left minus right is the character's left; forward = left × up).
double facing_angle(const SourceSkeleton& skeleton, int left_hip, int right_hip);

/// Makes each 3-DOF joint's angle triples continuous over frames: of the two Tait–Bryan
/// solutions (a, b, c) and (a + π, π − b, c + π), each shifted by multiples of 2π, the one
/// nearest the previous frame.  Then, per joint and for the whole trajectory at once (so it
/// stays continuous), the equivalent that best stays inside the joint limits: each DOF shifted
/// by 2π towards its range, and a 3-DOF joint on its other branch if that leaves its limits
/// less.
void make_joint_angles_continuous(const Model& model, Eigen::MatrixXd& q);

}  // namespace kinedyn
