// Motion file → Clip (clip_import.hpp).
#include "core/motion/clip_import.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "core/common/data_dir.hpp"
#include "core/common/json_util.hpp"
#include "core/motion/bvh.hpp"
#include "core/motion/deepmimic.hpp"
#include "core/motion/fit_skeleton.hpp"
#include "core/motion/foot_pinning.hpp"
#include "core/motion/source_motion.hpp"

namespace kinedyn {

namespace {

using json_util::Json;
namespace fs = std::filesystem;

std::string read_text(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw input_error(path, 0, std::string("cannot open ") + what);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double degrees(double rad) { return rad * 180.0 / std::numbers::pi; }

std::string import_report_json(const ImportResult& r, const ImportOptions& o, const Model& model,
                               const std::string& path) {
  Json j;
  j["file"] = path;
  j["format"] = r.format;
  j["unit"] = {{"name", r.unit.unit},
               {"scale", r.unit.scale},
               {"detected", r.unit.detected},
               {"skeleton_height", r.unit.skeleton_height},
               {"skeleton_height_m", r.unit.skeleton_height * r.unit.scale}};
  j["skipped_frames"] = o.skip_frames;
  j["source_frames"] = r.source_frames;
  j["source_frame_time"] = r.source_frame_time;
  j["source_duration"] = r.source_duration;
  j["resampled"] = {{"from_hz", r.source_frame_time > 0 ? 1.0 / r.source_frame_time : 0.0},
                    {"to_hz", 1.0 / o.frame_time},
                    {"frames", r.clip.frame_count}};
  j["map"] = r.retarget.map;
  j["map_detected"] = r.map_detected;
  j["model"] = model.name;
  j["fit_skeleton"] = o.fit_skeleton;
  j["facing_deg"] = degrees(r.retarget.facing_angle);
  j["leg_scale"] = r.retarget.leg_scale;
  j["arm_scale"] = r.retarget.arm_scale;
  const SourceFloor& fl = r.retarget.floor;
  j["source_floor"] = {{"slope_x", fl.slope_x},
                       {"slope_z", fl.slope_z},
                       {"tilt_deg", degrees(std::atan(std::hypot(fl.slope_x, fl.slope_z)))},
                       {"planted_points", fl.planted_points},
                       {"ankle_right", fl.ankle_floor[0]},
                       {"ankle_left", fl.ankle_floor[1]}};
  j["model_ankle_height"] = {{"right", r.retarget.model_ankle_height[0]},
                             {"left", r.retarget.model_ankle_height[1]}};
  Json unreachable = Json::object();
  for (int l = 0; l < kLimbCount; ++l)
    unreachable[limb_name(static_cast<LimbId>(l))] = r.retarget.unreachable_frames[l];
  j["unreachable_frames"] = unreachable;
  Json miss = Json::object();
  for (int l = 0; l < kLimbCount; ++l)
    miss[limb_name(static_cast<LimbId>(l))] = r.retarget.worst_miss[l];
  j["worst_miss_m"] = miss;
  Json limits = Json::array();
  for (const auto& v : r.retarget.limit_violations) {
    const Dof& d = model.dofs[v.dof];
    limits.push_back({{"dof", d.name},
                      {"frames", v.frames},
                      {"min_deg", degrees(v.min)},
                      {"max_deg", degrees(v.max)},
                      {"lower_deg", degrees(d.lower)},
                      {"upper_deg", degrees(d.upper)}});
  }
  j["limit_violations"] = limits;
  Json contacts = Json::object();
  for (int p = 0; p < kClipPartCount; ++p) {
    double supported = 0.0;
    int count = 0;
    for (const auto& iv : r.clip.constraints[p])
      if (iv.kind == Constraint::Supporting) supported += iv.end - iv.begin, ++count;
    contacts[clip_part_name(static_cast<ClipPart>(p))] = {{"supporting_s", supported},
                                                          {"intervals", count}};
  }
  j["contacts"] = contacts;
  double max_lift[2] = {0.0, 0.0};
  for (const auto& l : r.foot_lift)
    for (int side = 0; side < 2; ++side)
      max_lift[side] = std::max(max_lift[side], std::abs(l[side]));
  j["ground_pinning_max_m"] = {{"right", max_lift[0]}, {"left", max_lift[1]}};
  j["contact_thresholds"] = {
      {"foot_height", o.contacts.foot_height}, {"foot_speed", o.contacts.foot_speed},
      {"hand_height", o.contacts.hand_height}, {"hand_speed", o.contacts.hand_speed},
      {"root_height", o.contacts.root_height}, {"root_speed", o.contacts.root_speed},
      {"min_frames", o.contacts.min_frames}};
  return j.dump();
}

}  // namespace

std::string detect_motion_format(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (ext == ".bvh") return "bvh";
  std::ifstream in(path, std::ios::binary);
  if (!in) throw input_error(path, 0, "cannot open motion file");
  char ch = 0;
  while (in.get(ch) && std::isspace(static_cast<unsigned char>(ch))) {
  }
  if (ch == '{') return "deepmimic";
  if (ch == 'H' || ch == 'h') return "bvh";
  throw input_error(path, 1,
                    "not a BVH (HIERARCHY ...) or DeepMimic ({\"Frames\": ...}) motion file");
}

std::string deepmimic_character_path(const std::string& motion_path, const std::string& given) {
  if (!given.empty()) return given;
  const fs::path beside = fs::path(motion_path).parent_path() / "humanoid3d_character.txt";
  if (fs::exists(beside)) return beside.string();
  return data_dir() + "/mocap/deepmimic/humanoid3d_character.txt";
}

ImportResult import_clip(const std::string& path, const ImportOptions& o) {
  if (!(o.frame_time > 0) || !is_finite(o.frame_time))
    throw input_error(path, 0, "frame time must be > 0");
  ImportResult r;
  r.format = detect_motion_format(path);
  SourceMotion src;
  if (r.format == "bvh") {
    src = source_from_bvh(load_bvh_file(path), o.scale, o.skip_frames);
  } else {
    const DeepMimicCharacter ch =
        load_deepmimic_character(deepmimic_character_path(path, o.character_path));
    src = source_from_deepmimic(ch, load_deepmimic_motion(path, ch), o.skip_frames);
  }
  r.unit = src.unit;
  r.source_frames = src.frame_count();
  r.source_frame_time = src.source_frame_time;
  r.source_duration = src.duration();

  // The joint map: given, or the first shipped one whose joints all exist.
  RetargetMap map;
  if (!o.map.empty()) {
    map = find_retarget_map(o.map);
  } else {
    std::string tried;
    bool found = false;
    for (const auto& name : shipped_map_names()) {
      RetargetMap candidate = find_retarget_map(name);
      tried += (tried.empty() ? "" : ", ") + name;
      if (retarget_map_fits(candidate, src.skeleton)) {
        map = std::move(candidate);
        found = true;
        break;
      }
    }
    if (!found)
      throw input_error(
          path, 0,
          "no shipped joint map fits this skeleton (tried " + tried + "): pass --map FILE");
    r.map_detected = true;
  }

  const std::string model_path = o.model_path.empty() ? default_model_path() : o.model_path;
  const std::string model_text = read_text(model_path, "model file");
  Model model = parse_model_json(model_text, model_path);
  BoundMap bound = bind_retarget_map(map, src.skeleton, model);
  if (o.fit_skeleton) {
    const std::string stem = fs::path(path).stem().string();
    r.fitted_model_json = fit_model_json(model_text, model_path, model, src.skeleton, bound,
                                         model.name + "-fit-" + stem);
    model = parse_model_json(r.fitted_model_json, "fitted model for " + path);
    bound = bind_retarget_map(map, src.skeleton, model);
  }
  r.model_name = model.name;

  // Retarget; find the supporting feet; pin them to the ground; find the supports again on
  // the pinned motion (they are the clip's); pin once more for exactly those intervals.
  RetargetOptions ro;
  ro.frame_time = o.frame_time;
  const RetargetedMotion first = retarget_motion(src, model, bound, ro, r.retarget);
  r.foot_lift =
      ground_pinning_lift(model, first,
                          detect_supports(model, first.root_position, first.root_orientation,
                                          first.q, o.frame_time, o.contacts));
  const RetargetedMotion second = retarget_motion(src, model, bound, ro, r.retarget, &r.foot_lift);
  const auto supports = detect_supports(model, second.root_position, second.root_orientation,
                                        second.q, o.frame_time, o.contacts);
  const auto correction = ground_pinning_lift(model, second, supports);
  for (size_t f = 0; f < r.foot_lift.size(); ++f)
    for (int side = 0; side < 2; ++side) r.foot_lift[f][side] += correction[f][side];
  const RetargetedMotion m = retarget_motion(src, model, bound, ro, r.retarget, &r.foot_lift);

  Clip& c = r.clip;
  c.name = fs::path(path).stem().string();
  c.source = path;
  c.model = model.name;
  for (const Dof& d : model.dofs) c.dof_names.push_back(d.name);
  c.loop = src.loop;
  c.frame_time = o.frame_time;
  c.frame_count = m.frame_count();
  c.root_position = m.root_position;
  c.root_orientation = m.root_orientation;
  c.joint_angles = m.q;
  c.t_total = (c.frame_count - 1) * c.frame_time;
  const double phase = std::min(0.3, c.t_total / 3.0);
  c.t_init = o.t_init >= 0 ? o.t_init : phase;
  c.t_term = o.t_term >= 0 ? o.t_term : phase;
  if (c.t_init > c.t_total || c.t_term > c.t_total)
    throw input_error(path, 0, "t_init and t_term must not exceed the clip's duration");
  c.constraints = constraint_timelines(supports, c.frame_time);
  build_clip(c);
  c.import_report = import_report_json(r, o, model, path);
  return r;
}

}  // namespace kinedyn
