// build_clip: validation, continuity fixes, splines and extremum points (clip.hpp).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/common/error.hpp"
#include "core/math/rotation.hpp"
#include "core/motion/clip.hpp"
#include "core/motion/cubic_spline.hpp"
#include "core/motion/extrema.hpp"
#include "core/motion/quat_bspline.hpp"

namespace kinedyn {

namespace {

[[noreturn]] void fail(const Clip& c, const std::string& reason) {
  throw Error("clip " + (c.name.empty() ? std::string("(unnamed)") : c.name) + ": " + reason);
}

Constraint default_constraint(int part) {
  return part == static_cast<int>(ClipPart::Root) ? Constraint::Spatial : Constraint::Angular;
}

void check_timeline(const Clip& c, int part) {
  auto& tl = c.constraints[part];
  // Built only on failure: build_clip runs on the tick path (no allocation).
  auto who = [part] {
    return std::string("constraints.") + clip_part_name(static_cast<ClipPart>(part));
  };
  const double tol = 1e-9 * std::max(1.0, c.t_total);
  if (std::abs(tl.front().begin) > tol) fail(c, who() + ": the first interval must begin at 0");
  if (std::abs(tl.back().end - c.t_total) > tol)
    fail(c, who() + ": the last interval must end at t_total");
  for (size_t k = 0; k < tl.size(); ++k) {
    if (!is_finite(tl[k].begin) || !is_finite(tl[k].end) || !(tl[k].end > tl[k].begin))
      fail(c, who() + "[" + std::to_string(k) + "]: needs finite begin < end");
    if (k > 0 && std::abs(tl[k].begin - tl[k - 1].end) > tol)
      fail(c, who() + "[" + std::to_string(k) + "]: intervals must be contiguous and sorted");
  }
}

/// The rotation coordinates' extrema: the world rotation vector of R(t) R(0)ᵀ sampled 8 times
/// per frame, kept continuous across the ±π wrap (of the equivalent vectors r + 2πk r̂, the
/// one nearest the previous sample).  Streamed into each coordinate's extrema as they are
/// sampled (no buffer of samples), in `out`.
void rotation_extrema(const Clip& c, std::array<std::vector<double>, 3>& out) {
  constexpr int kPerFrame = 8;
  const int samples = (c.frame_count - 1) * kPerFrame + 1;
  const double h = c.frame_time / kPerFrame;
  for (auto& o : out) o.clear();
  std::array<ExtremaFilter, 3> filters{ExtremaFilter(kExtremumAngleThreshold, out[0]),
                                       ExtremaFilter(kExtremumAngleThreshold, out[1]),
                                       ExtremaFilter(kExtremumAngleThreshold, out[2])};
  auto to0 = [&](const TimedValue& q) { filters[0].add(q); };
  auto to1 = [&](const TimedValue& q) { filters[1].add(q); };
  auto to2 = [&](const TimedValue& q) { filters[2].add(q); };
  SampledTurningPoints<decltype(to0)> s0(h, to0);
  SampledTurningPoints<decltype(to1)> s1(h, to1);
  SampledTurningPoints<decltype(to2)> s2(h, to2);
  const Quat q0inv = glm::conjugate(c.root_orientation[0]);
  Vec3 prev(0.0);
  for (int s = 0; s < samples; ++s) {
    const int i = std::min(s / kPerFrame, c.frame_count - 2);
    const double u = (s - i * kPerFrame) / static_cast<double>(kPerFrame);
    Quat q;
    Vec3 w, a;
    quat_bspline_evaluate(c.orientation_control.data(), c.orientation_increment.data(), i, u,
                          c.frame_time, q, w, a);
    Vec3 r = rotation_vector(q * q0inv);
    const double len = glm::length(r);
    if (s > 0 && len > 1e-9) {
      const Vec3 axis = r / len;
      Vec3 best = r;
      for (int k = -3; k <= 3; ++k) {
        const Vec3 cand = axis * (len + 2.0 * std::numbers::pi * k);
        if (glm::length(cand - prev) < glm::length(best - prev)) best = cand;
      }
      r = best;
    }
    prev = r;
    s0.add(r[0]);
    s1.add(r[1]);
    s2.add(r[2]);
  }
  s0.finish();
  s1.finish();
  s2.finish();
  for (ExtremaFilter& f : filters) f.finish();
}

}  // namespace

const char* constraint_name(Constraint c) {
  switch (c) {
    case Constraint::Angular:
      return "angular";
    case Constraint::Spatial:
      return "spatial";
    case Constraint::Supporting:
      return "supporting";
  }
  return "?";
}

const char* clip_part_name(ClipPart p) {
  static const char* names[] = {"root", "right_foot", "left_foot", "right_hand", "left_hand"};
  return names[static_cast<int>(p)];
}

bool parse_constraint(const std::string& s, Constraint& c) {
  for (Constraint k : {Constraint::Angular, Constraint::Spatial, Constraint::Supporting})
    if (s == constraint_name(k)) return c = k, true;
  return false;
}

bool parse_clip_part(const std::string& s, ClipPart& p) {
  for (int k = 0; k < kClipPartCount; ++k)
    if (s == clip_part_name(static_cast<ClipPart>(k))) return p = static_cast<ClipPart>(k), true;
  return false;
}

ClipBuildScratch::ClipBuildScratch(int frames) {
  const size_t n = static_cast<size_t>(std::max(frames, 0));
  y.reserve(n), m.reserve(n), c.reserve(n), d.reserve(n), error.reserve(n);
  for (auto& r : rotation_extrema) r.reserve(n > 0 ? (n - 1) * 8 + 2 : 0);
}

void build_clip(Clip& c) {
  ClipBuildScratch scratch;
  build_clip(c, scratch);
}

void build_clip(Clip& c, ClipBuildScratch& scratch) {
  // ---- validation ------------------------------------------------------------------------
  if (c.frame_count < 2) fail(c, "needs at least 2 frames, has " + std::to_string(c.frame_count));
  if (!(c.frame_time > 0) || !is_finite(c.frame_time)) fail(c, "frame_time must be finite and > 0");
  const int n = c.frame_count;
  if (static_cast<int>(c.root_position.size()) != n ||
      static_cast<int>(c.root_orientation.size()) != n || c.joint_angles.rows() != n)
    fail(c, "root_position, root_orientation and joint_angles need frame_count = " +
                std::to_string(n) + " rows");
  if (!c.dof_names.empty() && static_cast<int>(c.dof_names.size()) != c.dof_count())
    fail(c, "dof_names has " + std::to_string(c.dof_names.size()) + " names for " +
                std::to_string(c.dof_count()) + " joint-angle columns");
  for (int f = 0; f < n; ++f) {
    const Quat& q = c.root_orientation[f];
    const double norm = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    if (!is_finite(c.root_position[f]) || !is_finite(norm) || !(norm > 1e-6))
      fail(c, "frame " + std::to_string(f) + ": root position / orientation not finite or zero");
    // Normalise, unless already unit to rounding (so that a saved and reloaded clip keeps the
    // very same numbers).
    if (std::abs(norm - 1.0) > 1e-14) c.root_orientation[f] = q / norm;
  }
  if (!c.joint_angles.allFinite()) fail(c, "joint angles have NaN or Inf");
  const double expected_total = (n - 1) * c.frame_time;
  if (c.t_total == 0.0) c.t_total = expected_total;
  if (std::abs(c.t_total - expected_total) > 1e-9 * std::max(1.0, expected_total))
    fail(c, "t_total must be (frame_count - 1) * frame_time");
  c.t_total = expected_total;
  if (!(c.t_init >= 0 && c.t_init <= c.t_total) || !(c.t_term >= 0 && c.t_term <= c.t_total))
    fail(c, "t_init and t_term must lie in [0, t_total]");
  for (int p = 0; p < kClipPartCount; ++p) {
    if (c.constraints[p].empty())
      c.constraints[p].push_back(ConstraintInterval{0.0, c.t_total, default_constraint(p)});
    check_timeline(c, p);
    c.constraints[p].front().begin = 0.0;
    c.constraints[p].back().end = c.t_total;
  }

  // ---- continuity: orientations on one hemisphere, angles without 2π jumps -------------
  for (int f = 1; f < n; ++f)
    if (glm::dot(c.root_orientation[f], c.root_orientation[f - 1]) < 0)
      c.root_orientation[f] = -c.root_orientation[f];
  const double two_pi = 2.0 * std::numbers::pi;
  for (int j = 0; j < c.dof_count(); ++j)
    for (int f = 1; f < n; ++f) {
      const double d = c.joint_angles(f, j) - c.joint_angles(f - 1, j);
      c.joint_angles(f, j) -= two_pi * std::round(d / two_pi);
    }

  // ---- splines -------------------------------------------------------------------------
  // Every buffer is the clip's own or the scratch's, resized within its room: a clip reserved
  // for n frames (reserve_clip) builds without allocating.
  const int nc = 3 + c.dof_count();
  c.coordinate_count = nc;
  c.spline.assign(static_cast<size_t>(n - 1) * 4 * nc, 0.0);
  c.extremum_times.clear();
  c.extremum_ranges.resize(6 + c.dof_count());
  scratch.y.resize(n), scratch.m.resize(n), scratch.c.resize(n), scratch.d.resize(n);
  double* y = scratch.y.data();
  for (int j = 0; j < nc; ++j) {
    for (int f = 0; f < n; ++f) y[f] = j < 3 ? c.root_position[f][j] : c.joint_angles(f, j - 3);
    natural_cubic_spline_moments(y, n, c.frame_time, scratch.m.data(), scratch.c.data(),
                                 scratch.d.data());
    for (int i = 0; i < n - 1; ++i) {
      const std::array<double, 4> piece = natural_cubic_piece(y, scratch.m.data(), i, c.frame_time);
      for (int pw = 0; pw < 4; ++pw)
        c.spline[(static_cast<size_t>(i) * 4 + pw) * nc + j] = piece[pw];
    }
    const int coord = j < 3 ? j : j + 3;
    const int begin = static_cast<int>(c.extremum_times.size());
    ExtremaFilter filter(j < 3 ? kExtremumPositionThreshold : kExtremumAngleThreshold,
                         c.extremum_times);
    cubic_turning_points(c.spline.data() + j, nc, n - 1, c.frame_time, filter);
    filter.finish();
    c.extremum_ranges[coord] = {begin, static_cast<int>(c.extremum_times.size())};
  }
  quat_bspline_controls(c.root_orientation, c.orientation_control, c.orientation_increment,
                        scratch.error);
  rotation_extrema(c, scratch.rotation_extrema);
  for (int k = 0; k < 3; ++k) {
    const int begin = static_cast<int>(c.extremum_times.size());
    c.extremum_times.insert(c.extremum_times.end(), scratch.rotation_extrema[k].begin(),
                            scratch.rotation_extrema[k].end());
    c.extremum_ranges[3 + k] = {begin, static_cast<int>(c.extremum_times.size())};
  }
  // The end times are computed from frame_time sums; pin them to t_total exactly.
  for (const auto& [b, e] : c.extremum_ranges) c.extremum_times[e - 1] = c.t_total;
}

namespace {
// Extremum candidates of a clip of n frames and nc spline coordinates: two turning points per
// spline piece plus the ends, and every rotation sample (8 a frame) plus the end for each of the
// three rotation coordinates.  No coordinate can have more extrema than candidates.
size_t extremum_bound(size_t n, size_t nc) {
  return nc * (2 * (n - 1) + 2) + 3 * ((n - 1) * 8 + 2);
}
}  // namespace

void reserve_clip(Clip& c, int frames, int dofs, int intervals) {
  const size_t n = static_cast<size_t>(std::max(frames, 2));
  const size_t nc = 3 + static_cast<size_t>(dofs);
  c.root_position.reserve(n);
  c.root_orientation.reserve(n);
  c.joint_angles.reserve(static_cast<int>(n), dofs);
  c.dof_names.reserve(dofs);
  c.spline.reserve((n - 1) * 4 * nc);
  c.orientation_control.reserve(n + 2);
  c.orientation_increment.reserve(n + 2);
  for (auto& tl : c.constraints) tl.reserve(intervals);
  c.extremum_times.reserve(extremum_bound(n, nc));
  c.extremum_ranges.reserve(6 + dofs);
}

int clip_frame_capacity(const Clip& c, int dofs) {
  const size_t nc = 3 + static_cast<size_t>(dofs);
  size_t frames = std::min(
      {c.root_position.capacity(), c.root_orientation.capacity(),
       dofs > 0 ? c.joint_angles.capacity() / dofs : c.root_position.capacity(),
       c.spline.capacity() / (4 * nc) + 1,
       c.orientation_control.capacity() >= 2 ? c.orientation_control.capacity() - 2 : 0,
       c.orientation_increment.capacity() >= 2 ? c.orientation_increment.capacity() - 2 : 0});
  if (c.extremum_ranges.capacity() < 6 + static_cast<size_t>(dofs)) return 0;
  while (frames > 1 && extremum_bound(frames, nc) > c.extremum_times.capacity()) --frames;
  return static_cast<int>(frames);
}

void check_clip_fits(const Clip& clip, const std::vector<std::string>& names,
                     const std::string& model_name) {
  if (static_cast<int>(names.size()) != clip.dof_count())
    throw Error("clip " + clip.name + " has " + std::to_string(clip.dof_count()) +
                " joint angles; the model " + model_name + " has " + std::to_string(names.size()) +
                " DOFs");
  if (clip.dof_names.empty()) return;
  for (size_t i = 0; i < names.size(); ++i)
    if (clip.dof_names[i] != names[i])
      throw Error("clip " + clip.name + ": DOF " + std::to_string(i) + " is '" + clip.dof_names[i] +
                  "', the model " + model_name + " has '" + names[i] + "'");
}

}  // namespace kinedyn
