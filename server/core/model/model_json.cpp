// The JSON model format (data/models/README.md) → Model.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "core/common/data_dir.hpp"
#include "core/common/json_util.hpp"
#include "core/model/model.hpp"

namespace kinedyn {

namespace {

using json_util::Json;
constexpr double kDeg = std::numbers::pi / 180.0;

bool parse_axis(const std::string& s, Axis& a) {
  if (s == "x" || s == "X") return a = Axis::X, true;
  if (s == "y" || s == "Y") return a = Axis::Y, true;
  if (s == "z" || s == "Z") return a = Axis::Z, true;
  return false;
}

StrengthCurve parse_curve(const json_util::Reader& r, const Json& j, const std::string& path,
                          double strength_scale) {
  StrengthCurve c;
  c.peak = r.number(j, "peak", path) * strength_scale;
  c.optimal_angle = r.number_or(j, "optimal_deg", 0.0, path) * kDeg;
  c.angle_width = r.number_or(j, "width_deg", 180.0, path) * kDeg;
  c.floor = r.number_or(j, "floor", 0.3, path);
  if (c.peak < 0) r.fail(path + ".peak", "must be >= 0");
  if (c.angle_width <= 0) r.fail(path + ".width_deg", "must be > 0");
  if (c.floor < 0 || c.floor > 1) r.fail(path + ".floor", "must be in [0, 1]");
  return c;
}

Shape parse_shape(const json_util::Reader& r, const Json& j, const std::string& path, double s) {
  Shape sh;
  if (!parse_shape_kind(r.string(j, "kind", path), sh.kind))
    r.fail(path + ".kind", "unknown shape kind (box, ellipsoid, frustum)");
  switch (sh.kind) {
    case ShapeKind::Box:
      sh.center = r.vec3(j, "center", path) * s;
      sh.size = r.vec3(j, "half", path) * s;
      break;
    case ShapeKind::Ellipsoid:
      sh.center = r.vec3(j, "center", path) * s;
      sh.size = r.vec3(j, "radii", path) * s;
      break;
    case ShapeKind::Frustum:
      sh.p0 = r.vec3(j, "p0", path) * s;
      sh.p1 = r.vec3(j, "p1", path) * s;
      sh.radius0 = r.vec2(j, "r0", path) * s;
      sh.radius1 = r.vec2(j, "r1", path) * s;
      if (glm::length(sh.p1 - sh.p0) <= 0) r.fail(path, "frustum with p0 == p1");
      break;
  }
  if (sh.kind != ShapeKind::Frustum && (sh.size.x <= 0 || sh.size.y <= 0 || sh.size.z <= 0))
    r.fail(path, "sizes must be > 0");
  if (sh.kind == ShapeKind::Frustum &&
      (sh.radius0.x <= 0 || sh.radius0.y <= 0 || sh.radius1.x < 0 || sh.radius1.y < 0))
    r.fail(path, "radii must be > 0");
  return sh;
}

/// Pelvis-origin height over the lowest sole vertex with every angle zero.
double standing_height_of_root(const Model& m, const json_util::Reader& r) {
  std::vector<Vec3> origin(m.segments.size(), Vec3(0.0));
  for (size_t i = 1; i < m.segments.size(); ++i)
    origin[i] = origin[m.segments[i].parent] + m.segments[i].joint_offset;
  double lowest = 1e300;
  for (const auto& v : m.sole) lowest = std::min(lowest, origin[v.segment].y + v.point.y);
  if (m.sole.empty()) r.fail("sole", "no sole vertices");
  return -lowest;
}

}  // namespace

const char* limb_name(LimbId id) {
  switch (id) {
    case LimbId::RightLeg:
      return "right_leg";
    case LimbId::LeftLeg:
      return "left_leg";
    case LimbId::RightArm:
      return "right_arm";
    case LimbId::LeftArm:
      return "left_arm";
  }
  return "?";
}

int Model::find_segment(const std::string& n) const {
  for (int i = 0; i < segment_count(); ++i)
    if (segments[i].name == n) return i;
  return -1;
}

int Model::find_dof(const std::string& n) const {
  for (int i = 0; i < dof_count(); ++i)
    if (dofs[i].name == n) return i;
  return -1;
}

Model parse_model_json(const std::string& text, const std::string& source, double height,
                       double mass) {
  const Json j = json_util::parse(text, source);
  const json_util::Reader r{source};
  if (!j.is_object()) r.fail("(top)", "expected an object");
  const std::string format = r.string(j, "format", "(top)");
  if (format != "kinedyn-model/1")
    r.fail("format", "unsupported format '" + format + "' (expected kinedyn-model/1)");

  Model m;
  m.name = r.string(j, "name", "(top)");
  const double ref_height = r.number(j, "reference_height", "(top)");
  const double ref_mass = r.number(j, "reference_mass", "(top)");
  m.height = height > 0 ? height : r.number_or(j, "height", ref_height, "(top)");
  m.mass = mass > 0 ? mass : r.number_or(j, "mass", ref_mass, "(top)");
  if (ref_height <= 0 || ref_mass <= 0 || !(m.height > 0) || !(m.mass > 0) ||
      !is_finite(m.height) || !is_finite(m.mass))
    r.fail("(top)", "heights and masses must be finite and > 0");
  const double s = m.height / ref_height;
  // Peak joint torques scale with body mass (strength per kg roughly constant in adults).
  const double strength_scale = m.mass / ref_mass;

  const Json& segs = r.member(j, "segments", "(top)");
  if (!segs.is_array() || segs.empty()) r.fail("segments", "expected a non-empty array");
  std::vector<double> density;
  for (size_t i = 0; i < segs.size(); ++i) {
    const std::string path = "segments[" + std::to_string(i) + "]";
    const Json& js = segs[i];
    Segment seg;
    seg.name = r.string(js, "name", path);
    if (seg.name.empty()) r.fail(path + ".name", "empty name");
    if (m.find_segment(seg.name) >= 0)
      r.fail(path + ".name", "duplicate segment '" + seg.name + "'");
    seg.joint = r.string(js, "joint", path);
    const Json& parent = r.member(js, "parent", path);
    if (i == 0) {
      if (!parent.is_null()) r.fail(path + ".parent", "the first segment is the root: parent null");
    } else {
      if (!parent.is_string()) r.fail(path + ".parent", "expected a segment name");
      seg.parent = m.find_segment(parent.get<std::string>());
      if (seg.parent < 0)
        r.fail(path + ".parent", "unknown parent '" + parent.get<std::string>() +
                                     "' (parents must come before their children)");
      seg.joint_offset = r.vec3(js, "offset", path) * s;
    }
    seg.first_dof = m.dof_count();
    if (js.contains("dofs")) {
      const Json& dofs = js["dofs"];
      if (!dofs.is_array() || dofs.size() > 3) r.fail(path + ".dofs", "expected 0 to 3 DOFs");
      if (i == 0 && !dofs.empty()) r.fail(path + ".dofs", "the root's 6 DOFs are implicit");
      for (size_t k = 0; k < dofs.size(); ++k) {
        const std::string dp = path + ".dofs[" + std::to_string(k) + "]";
        Dof d;
        d.segment = static_cast<int>(i);
        if (!parse_axis(r.string(dofs[k], "axis", dp), d.axis))
          r.fail(dp + ".axis", "expected x, y or z");
        for (int prev = seg.first_dof; prev < m.dof_count(); ++prev)
          if (m.dofs[prev].axis == d.axis) r.fail(dp + ".axis", "axis repeated within a joint");
        d.name = seg.joint + "_" + r.string(dofs[k], "axis", dp);
        d.lower = r.number(dofs[k], "lower_deg", dp) * kDeg;
        d.upper = r.number(dofs[k], "upper_deg", dp) * kDeg;
        if (!(d.lower < d.upper)) r.fail(dp, "lower_deg must be < upper_deg");
        const Json& st = r.member(dofs[k], "strength", dp);
        d.strength.positive = parse_curve(r, r.member(st, "positive", dp + ".strength"),
                                          dp + ".strength.positive", strength_scale);
        d.strength.negative = parse_curve(r, r.member(st, "negative", dp + ".strength"),
                                          dp + ".strength.negative", strength_scale);
        d.strength.max_velocity = r.number_or(st, "max_velocity", 10.0, dp + ".strength");
        d.strength.hill_curvature = r.number_or(st, "hill_curvature", 0.25, dp + ".strength");
        d.strength.eccentric_gain = r.number_or(st, "eccentric_gain", 1.4, dp + ".strength");
        if (d.strength.max_velocity <= 0 || d.strength.hill_curvature <= 0)
          r.fail(dp + ".strength", "max_velocity and hill_curvature must be > 0");
        m.dofs.push_back(d);
      }
    }
    seg.dof_count = m.dof_count() - seg.first_dof;
    if (i > 0 && seg.dof_count == 0) r.fail(path + ".dofs", "a non-root segment needs 1 to 3 DOFs");

    const Json& shapes = r.member(js, "shapes", path);
    if (!shapes.is_array() || shapes.empty())
      r.fail(path + ".shapes", "expected at least one shape");
    for (size_t k = 0; k < shapes.size(); ++k)
      seg.shapes.push_back(
          parse_shape(r, shapes[k], path + ".shapes[" + std::to_string(k) + "]", s));
    const Json& cap = r.member(js, "capsule", path);
    seg.capsule.p0 = r.vec3(cap, "p0", path + ".capsule") * s;
    seg.capsule.p1 = r.vec3(cap, "p1", path + ".capsule") * s;
    seg.capsule.radius = r.number(cap, "radius", path + ".capsule") * s;
    if (seg.capsule.radius <= 0) r.fail(path + ".capsule.radius", "must be > 0");
    density.push_back(r.number_or(js, "density", 1000.0, path));
    if (density.back() <= 0) r.fail(path + ".density", "must be > 0");
    if (seg.parent >= 0) m.segments[seg.parent].children.push_back(static_cast<int>(i));
    m.segments.push_back(std::move(seg));
  }

  // Mass properties: integrate each segment's solids, then scale every density by one factor
  // so that the segments add up to the body mass.
  double raw_total = 0.0;
  for (size_t i = 0; i < m.segments.size(); ++i) {
    MassProperties body;
    for (const Shape& sh : m.segments[i].shapes) {
      const MassProperties part = integrate_mass_properties(tessellate(sh), density[i]);
      if (!(part.mass > 0))
        r.fail("segments[" + std::to_string(i) + "].shapes", "a shape has no volume");
      body = body.mass > 0 ? combine(body, part) : part;
    }
    m.segments[i].body = body;
    raw_total += body.mass;
  }
  const double k = m.mass / raw_total;
  for (auto& seg : m.segments) {
    seg.body.mass *= k;
    seg.body.inertia *= k;
  }

  // Limbs.
  const Json& limbs = r.member(j, "limbs", "(top)");
  for (int li = 0; li < kLimbCount; ++li) {
    const LimbId id = static_cast<LimbId>(li);
    const std::string path = std::string("limbs.") + limb_name(id);
    const Json& l = r.member(limbs, limb_name(id), "limbs");
    if (!l.is_array() || l.size() != 3 || !l[0].is_string() || !l[1].is_string() ||
        !l[2].is_string())
      r.fail(path, "expected [upper, lower, end] segment names");
    Limb& limb = m.limbs[li];
    limb.id = id;
    for (int k2 = 0; k2 < 3; ++k2) {
      limb.segments[k2] = m.find_segment(l[k2].get<std::string>());
      if (limb.segments[k2] < 0) r.fail(path, "unknown segment '" + l[k2].get<std::string>() + "'");
    }
    const auto& up = m.segments[limb.segments[0]];
    const auto& lo = m.segments[limb.segments[1]];
    const auto& en = m.segments[limb.segments[2]];
    if (lo.parent != limb.segments[0] || en.parent != limb.segments[1] || up.parent < 0)
      r.fail(path, "segments must form a parent-child chain");
    if (up.dof_count != 3 || lo.dof_count != 1 || en.dof_count != 3)
      r.fail(path, "a limb needs 3, 1 and 3 DOFs (7 in all)");
    limb.base_segment = up.parent;
    for (int k2 = 0; k2 < 3; ++k2) limb.dofs[k2] = up.first_dof + k2;
    limb.dofs[3] = lo.first_dof;
    for (int k2 = 0; k2 < 3; ++k2) limb.dofs[4 + k2] = en.first_dof + k2;
  }

  const Json& sole = r.member(j, "sole", "(top)");
  if (!sole.is_array() || sole.size() < 2) r.fail("sole", "expected sole vertices");
  for (size_t i = 0; i < sole.size(); ++i) {
    const std::string path = "sole[" + std::to_string(i) + "]";
    SoleVertex v;
    v.segment = m.find_segment(r.string(sole[i], "segment", path));
    if (v.segment < 0) r.fail(path + ".segment", "unknown segment");
    v.point = r.vec3(sole[i], "point", path) * s;
    m.sole.push_back(v);
  }

  const std::string back = r.string(j, "back_joint", "(top)");
  int found = 0;
  for (const auto& seg : m.segments)
    if (seg.joint == back && seg.dof_count == 3) {
      for (int k2 = 0; k2 < 3; ++k2) m.back_dofs[k2] = seg.first_dof + k2;
      found = 1;
    }
  if (!found) r.fail("back_joint", "no 3-DOF joint named '" + back + "'");
  m.standing_root_height = standing_height_of_root(m, r);
  return m;
}

Model load_model_file(const std::string& path, double height, double mass) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw input_error(path, 0, "cannot open model file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_model_json(ss.str(), path, height, mass);
}

std::string default_model_path() { return data_dir() + "/models/humanoid.json"; }

Model default_humanoid(double height, double mass) {
  return load_model_file(default_model_path(), height, mass);
}

}  // namespace kinedyn
