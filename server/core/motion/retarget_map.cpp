// Retarget map files and their binding to a skeleton and a model (retarget_map.hpp).
#include "core/motion/retarget_map.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/common/data_dir.hpp"
#include "core/common/json_util.hpp"

namespace kinedyn {

namespace {

using json_util::Json;

std::vector<Vec3> model_rest_origins(const Model& m) {
  std::vector<Vec3> p(m.segments.size(), Vec3(0.0));
  for (size_t i = 1; i < m.segments.size(); ++i)
    p[i] = p[m.segments[i].parent] + m.segments[i].joint_offset;
  return p;
}

/// The model's rest bone direction of a segment when the map does not give one: the next
/// segment of its limb, its only child, or (a leaf: hand, head, toes) its capsule's axis
/// pointing away from the joint.
bool default_model_direction(const Model& m, int seg, Vec3& dir) {
  for (const Limb& limb : m.limbs)
    for (int k = 0; k < 2; ++k)
      if (limb.segments[k] == seg) return dir = m.segments[limb.segments[k + 1]].joint_offset, true;
  const Segment& s = m.segments[seg];
  if (s.children.size() == 1) return dir = m.segments[s.children[0]].joint_offset, true;
  if (s.children.empty()) {
    const Vec3 a = s.capsule.p0, b = s.capsule.p1;
    dir = glm::length(b) >= glm::length(a) ? b - a : a - b;
    return true;
  }
  return false;
}

}  // namespace

RetargetMap parse_retarget_map(const std::string& text, const std::string& source) {
  const Json j = json_util::parse(text, source);
  const json_util::Reader r{source};
  if (!j.is_object()) r.fail("(top)", "expected an object");
  const std::string format = r.string(j, "format", "(top)");
  if (format != "kinedyn-retarget-map/1")
    r.fail("format", "unsupported format '" + format + "' (expected kinedyn-retarget-map/1)");
  RetargetMap map;
  map.source = source;
  map.name = r.string(j, "name", "(top)");
  if (j.contains("description")) map.description = r.string(j, "description", "(top)");
  const Json& segs = r.member(j, "segments", "(top)");
  if (!segs.is_object() || segs.empty())
    r.fail("segments", "expected an object of segment mappings");
  for (auto it = segs.begin(); it != segs.end(); ++it) {
    const std::string path = "segments." + it.key();
    SegmentMapSpec spec;
    spec.segment = it.key();
    spec.joint = r.string(it.value(), "joint", path);
    if (spec.joint.empty()) r.fail(path + ".joint", "empty joint name");
    if (it.value().contains("toward")) {
      const Json& t = it.value()["toward"];
      if (t.is_string()) {
        spec.toward = {t.get<std::string>()};
        spec.toward_given = true;
      } else if (t.is_array() && !t.empty()) {
        for (const Json& e : t) {
          if (!e.is_string()) r.fail(path + ".toward", "expected joint names");
          spec.toward.push_back(e.get<std::string>());
        }
        spec.toward_given = true;
      } else if (!t.is_null()) {
        r.fail(path + ".toward", "expected a joint name, a list of joint names or null");
      }
    }
    if (it.value().contains("model_toward")) {
      const Json& mt = it.value()["model_toward"];
      if (mt.is_string()) {
        spec.model_toward = mt.get<std::string>();
      } else {
        spec.model_direction = r.vec3(it.value(), "model_toward", path);
        if (glm::length(spec.model_direction) < 1e-9)
          r.fail(path + ".model_toward", "zero direction");
        spec.model_direction_given = true;
      }
    }
    map.segments.push_back(spec);
  }
  return map;
}

RetargetMap load_retarget_map_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw input_error(path, 0, "cannot open retarget map");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_retarget_map(ss.str(), path);
}

std::string retarget_map_dir() { return data_dir() + "/retarget"; }

std::vector<std::string> shipped_map_names() {
  return {"cmu", "cmu-3dsmax", "daz", "games105", "deepmimic"};
}

RetargetMap find_retarget_map(const std::string& name_or_path) {
  const std::string shipped = retarget_map_dir() + "/" + name_or_path + ".json";
  if (name_or_path.find('/') == std::string::npos && std::filesystem::exists(shipped))
    return load_retarget_map_file(shipped);
  if (std::filesystem::exists(name_or_path)) return load_retarget_map_file(name_or_path);
  std::string names;
  for (const auto& n : shipped_map_names()) names += (names.empty() ? "" : ", ") + n;
  throw input_error(name_or_path, 0, "no such retarget map (shipped maps: " + names + ")");
}

bool retarget_map_fits(const RetargetMap& map, const SourceSkeleton& skeleton) {
  for (const auto& s : map.segments) {
    if (skeleton.find(s.joint) < 0) return false;
    for (const auto& t : s.toward)
      if (skeleton.find(t) < 0) return false;
  }
  return true;
}

BoundMap bind_retarget_map(const RetargetMap& map, const SourceSkeleton& skeleton,
                           const Model& model) {
  const json_util::Reader r{map.source};
  BoundMap out;
  out.name = map.name;
  out.segments.assign(model.segments.size(), SegmentBinding{});
  const std::vector<Vec3> src_rest = source_rest_positions(skeleton);
  const std::vector<Vec3> model_rest = model_rest_origins(model);
  for (const auto& spec : map.segments) {
    const std::string path = "segments." + spec.segment;
    const int seg = model.find_segment(spec.segment);
    if (seg < 0) r.fail(path, "the model " + model.name + " has no segment '" + spec.segment + "'");
    SegmentBinding& b = out.segments[seg];
    b.source_joint = skeleton.find(spec.joint);
    if (b.source_joint < 0)
      r.fail(path + ".joint", "the source skeleton has no joint '" + spec.joint + "'");
    if (!spec.toward_given) continue;
    Vec3 target(0.0);
    for (const auto& t : spec.toward) {
      const int k = skeleton.find(t);
      if (k < 0) r.fail(path + ".toward", "the source skeleton has no joint '" + t + "'");
      target += src_rest[k];
    }
    target /= static_cast<double>(spec.toward.size());
    const Vec3 sd = target - src_rest[b.source_joint];
    if (glm::length(sd) < 1e-9)
      r.fail(path + ".toward", "points at the joint itself (zero-length bone)");
    Vec3 md;
    if (spec.model_direction_given) {
      md = spec.model_direction;
    } else if (!spec.model_toward.empty()) {
      const int mt = model.find_segment(spec.model_toward);
      if (mt < 0)
        r.fail(path + ".model_toward", "the model has no segment '" + spec.model_toward + "'");
      md = model_rest[mt] - model_rest[seg];
    } else if (!default_model_direction(model, seg, md)) {
      r.fail(path, "segment '" + spec.segment + "' has several children: give model_toward");
    }
    if (glm::length(md) < 1e-9) r.fail(path, "zero-length model bone direction");
    b.align = true;
    b.source_direction = glm::normalize(sd);
    b.model_direction = glm::normalize(md);
  }
  // What the retargeter cannot do without.
  auto require = [&](int seg, const char* why) {
    if (out.segments[seg].source_joint < 0)
      r.fail("segments", std::string("missing '") + model.segments[seg].name + "' (" + why + ")");
  };
  require(0, "the root");
  for (const Limb& l : model.limbs)
    for (int k = 0; k < 3; ++k) require(l.segments[k], "every limb's three segments are needed");
  return out;
}

}  // namespace kinedyn
