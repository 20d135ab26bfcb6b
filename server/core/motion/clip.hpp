#pragma once
// Action data (dissertation 3.3): a short motion clip — joint angles θi(t) and the root's
// position and orientation p_root(t), q_root(t) — with the durations Ttotal, Tinit, Tterm and
// the time-varying constraint of the root and each limb, C_l(t), l ∈ {root, right_foot,
// left_foot, right_hand, left_hand}: angular, spatial or supporting.  Motion data of 2.3.2
// (the supporting intervals say when each foot lands and leaves).
//
// A Clip is built once (build_clip) and then immutable and shared.  It is sampled
// continuously: every coordinate is a C2 cubic spline through the frames, the root
// orientation a C2 cumulative cubic B-spline on the unit quaternions interpolating the frames
// (Kim, Kim & Shin 1995), whose angular velocity and acceleration are exact.  Each coordinate
// also carries its extremum points in time, the tracking controller's target points (2.4.1,
// eq. 2.4–2.6: the Ferguson curve runs to the next extremum of the desired trajectory).
#include <Eigen/Core>
#include <array>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/math/types.hpp"
#include "core/motion/frame_matrix.hpp"

namespace kinedyn {

enum class Constraint : unsigned char { Angular, Spatial, Supporting };
enum class ClipPart { Root = 0, RightFoot, LeftFoot, RightHand, LeftHand };  // 5 parts (3.3)
inline constexpr int kClipPartCount = 5;

const char* constraint_name(Constraint c);  // "angular", "spatial", "supporting"
const char* clip_part_name(ClipPart p);     // "root", "right_foot", ...
bool parse_constraint(const std::string& s, Constraint& c);
bool parse_clip_part(const std::string& s, ClipPart& p);

struct ConstraintInterval {
  double begin, end;  // s, begin < end
  Constraint kind;
};

/// Extremum points: a reversal counts once the coordinate has come back by at least this much
/// (so that numerical ripples on a held pose are not targets).
inline constexpr double kExtremumPositionThreshold = 1e-3;  // m
inline constexpr double kExtremumAngleThreshold = 1e-3;     // rad

struct Clip {                // immutable after build_clip; shared
  std::string name, source;  // provenance: a name and the file it came from
  std::string model;         // the model file it was made for (as written in the clip file)
  std::vector<std::string> dof_names;  // the model's DOF order, checked when it is used
  bool loop = false;                   // the source says the motion cycles
  double frame_time = 1.0 / 30.0;
  int frame_count = 0;
  std::vector<Vec3> root_position;     // per frame, m, world
  std::vector<Quat> root_orientation;  // per frame (hemisphere-continuous)
  FrameMatrix joint_angles;            // frame_count × dof_count (model DOF order, unwrapped)
  double t_total = 0.0, t_init = 0.0, t_term = 0.0;                         // 3.3
  std::array<std::vector<ConstraintInterval>, kClipPartCount> constraints;  // cover [0, t_total]
  // Per coordinate: 3 root position, 3 root rotation (world rotation vector of
  // R(t) R(0)ᵀ, kept continuous), then each DOF: sorted times of extremum points (2.4.1),
  // t_total last — coordinate k's are extremum_times[extremum_ranges[k].first ..
  // extremum_ranges[k].second) (extrema(k)).  One buffer for all coordinates rather than a vector
  // each: a character's clips are reserved for their longest motion (reserve_clip), and one
  // large reservation stays untouched memory where fifty small ones were resident pages.
  std::vector<double> extremum_times;
  std::vector<std::pair<int, int>> extremum_ranges;
  std::string import_report;  // JSON object text written by the importer ("" when none)

  // ---- precomputed by build_clip -------------------------------------------------------
  int coordinate_count = 0;  // 3 + dof_count: root position, then joint angles
  // Cubic pieces: coordinate j on [t_i, t_i+1] is c0 + c1 s + c2 s² + c3 s³ (s = t − t_i),
  // stored at spline[(i * 4 + power) * coordinate_count + j].
  std::vector<double> spline;
  // Root orientation B-spline: frame_count + 2 control points and the rotation vectors
  // between neighbours, increment[k] = log(control[k−1]⁻¹ control[k]) (increment[0] unused).
  std::vector<Quat> orientation_control;
  std::vector<Vec3> orientation_increment;

  int dof_count() const { return static_cast<int>(joint_angles.cols()); }
  int extremum_coordinate_count() const { return 6 + dof_count(); }
  /// The extremum times of coordinate k (built clip; k < extremum_ranges.size()).
  std::span<const double> extrema(int k) const {
    const auto [b, e] = extremum_ranges[k];
    return {extremum_times.data() + b, static_cast<std::size_t>(e - b)};
  }
};

/// Validates the frame data and metadata of `clip` (sizes, finiteness, frame_time > 0,
/// t_total = (frame_count − 1) · frame_time, Tinit/Tterm in [0, Ttotal], constraint intervals
/// sorted, contiguous and covering [0, Ttotal]; an empty timeline becomes one interval of the
/// part's default: spatial for the root, angular for the limbs), makes the orientations
/// hemisphere-continuous and the angles free of 2π jumps, then computes the splines and the
/// extrema.  Throws kinedyn::Error "clip NAME: reason".
void build_clip(Clip& clip);

/// What build_clip needs besides the clip, sized for a number of frames: with a clip reserved
/// for as many (reserve_clip) it builds without allocating — the transitions and connective
/// actions a character bakes on the tick path (core/synth).
struct ClipBuildScratch {
  ClipBuildScratch() = default;
  explicit ClipBuildScratch(int frames);
  std::vector<double> y, m, c, d;  // one coordinate's values, the spline's system
  std::vector<Vec3> error;         // the orientation B-spline's interpolation error per frame
  std::array<std::vector<double>, 3> rotation_extrema;  // streamed together, then appended
};
void build_clip(Clip& clip, ClipBuildScratch& scratch);

/// Reserves every buffer of `clip` for up to `frames` frames of `dofs` angles and
/// `intervals` constraint intervals per part, extrema included: building or copying a clip of at
/// most that size into it allocates nothing.
void reserve_clip(Clip& clip, int frames, int dofs, int intervals);

/// The largest frame count `clip` holds without allocating (its smallest reservation; 0 when
/// it was never reserved) for `dofs` angles.
int clip_frame_capacity(const Clip& clip, int dofs);

struct ClipSample {
  Vec3 root_position{0.0}, root_linear_velocity{0.0}, root_linear_acceleration{0.0};
  Quat root_orientation{1.0, 0.0, 0.0, 0.0};
  Vec3 root_angular_velocity{0.0}, root_angular_acceleration{0.0};  // world
  Eigen::VectorXd q, qd, qdd;

  /// A sample sized for `clip`, so that sample_clip never allocates.
  static ClipSample for_clip(const Clip& clip);
};

/// The clip's state at time t: no allocation (once `out` is sized for the clip).  t is checked
/// to be finite (else kinedyn::Error), then clamped to [0, t_total].
void sample_clip(const Clip& clip, double t, ClipSample& out);

/// The constraint of a part at time t (finite, clamped to [0, t_total]).
Constraint constraint_at(const Clip& clip, ClipPart part, double t);

/// The first extremum time of a coordinate after t (strictly), t_total when there is none:
/// the tracking controller's target time.  coordinate ∈ [0, extremum_coordinate_count()).
double next_extremum(const Clip& clip, int coordinate, double t);

/// Throws unless the clip was made for a model with these DOFs (names and order).
void check_clip_fits(const Clip& clip, const std::vector<std::string>& model_dof_names,
                     const std::string& model_name);

}  // namespace kinedyn
