#pragma once
// The body of each file-format fuzz target, shared with the regression test that replays
// fuzz/regressions/ (tests/cpp/test_fuzz_regressions.cpp).  Each parses one input as its
// format does in the product and checks what a parser that accepted it hands on: finite numbers,
// a clip that samples to finite values.  Bad input must be a kinedyn::Error with a message;
// anything else (another exception, a crash, a sanitizer report, a non-finite value) is a bug.
#include <string>
#include <vector>

#include "core/action/keyframed_action.hpp"
#include "core/cloth/body_frame.hpp"
#include "core/cloth/obj_import.hpp"
#include "core/common/data_dir.hpp"
#include "core/model/model.hpp"
#include "core/motion/bvh.hpp"
#include "core/motion/clip.hpp"
#include "core/motion/clip_io.hpp"
#include "core/motion/deepmimic.hpp"
#include "core/motion/retarget_map.hpp"
#include "fuzz_input.hpp"

namespace kinedyn::fuzz {

/// A clip the tick will sample must sample to finite values everywhere.
inline void require_finite_samples(const Clip& clip) {
  ClipSample s = ClipSample::for_clip(clip);
  for (double t : {0.0, 0.5 * clip.t_total, clip.t_total}) {
    sample_clip(clip, t, s);
    for (int k = 0; k < 3; ++k) require_finite(s.root_position[k], "clip root position");
    for (int k = 0; k < 4; ++k) require_finite(s.root_orientation[k], "clip root orientation");
    for (Eigen::Index j = 0; j < s.q.size(); ++j) {
      require_finite(s.q[j], "clip joint angle");
      require_finite(s.qd[j], "clip joint rate");
    }
  }
}

/// BVH text → parse_bvh → forward kinematics of the first and the last frame.
inline void run_bvh(const std::string& text) {
  expect_clean([&] {
    const Bvh bvh = parse_bvh(text, "fuzz.bvh");
    std::vector<Vec3> positions;
    std::vector<Mat3> rotations;
    for (int frame : {0, bvh.frame_count - 1}) {
      bvh_forward_kinematics(bvh, frame, 0.01, positions, rotations);
      for (const Vec3& p : positions)
        for (int k = 0; k < 3; ++k) require_finite(p[k], "BVH joint position");
    }
  });
}

/// DeepMimic character JSON.
inline void run_deepmimic_character(const std::string& text) {
  expect_clean([&] {
    const DeepMimicCharacter c = parse_deepmimic_character(text, "fuzz.txt");
    for (const auto& j : c.joints)
      for (int k = 0; k < 3; ++k) require_finite(j.attach[k], "DeepMimic attach");
  });
}

/// DeepMimic motion JSON for the shipped humanoid3d character.
inline void run_deepmimic_motion(const std::string& text) {
  static const DeepMimicCharacter character =
      load_deepmimic_character(kinedyn::data_dir() + "/mocap/deepmimic/humanoid3d_character.txt");
  expect_clean([&] {
    const DeepMimicMotion m = parse_deepmimic_motion(text, "fuzz.txt", character);
    for (double t : m.times) require_finite(t, "DeepMimic frame time");
    for (Eigen::Index i = 0; i < m.frames.size(); ++i)
      require_finite(m.frames.data()[i], "DeepMimic frame value");
  });
}

/// The JSON model format (data/models/README.md).
inline void run_model_json(const std::string& text) {
  expect_clean([&] {
    const Model m = parse_model_json(text, "fuzz.json");
    require_finite(m.mass, "model mass");
    require_finite(m.height, "model height");
    for (const Segment& s : m.segments) {
      require_finite(s.body.mass, "segment mass");
      for (int k = 0; k < 3; ++k) require_finite(s.joint_offset[k], "joint offset");
    }
  });
}

/// A keyframed action ("kinedyn-keyframes/1", data/actions/README.md) for the shipped humanoid.
inline void run_keyframed_action(const std::string& text) {
  static const Model model = default_humanoid();
  expect_clean([&] {
    const Clip clip = build_keyframed_action(text, "fuzz.json", model);
    require_finite_samples(clip);
  });
}

/// A clip file ("kinedyn-clip/1", data/clips/README.md).
inline void run_clip_json(const std::string& text) {
  expect_clean([&] {
    const Clip clip = parse_clip_json(text, "fuzz.clip.json");
    require_finite_samples(clip);
  });
}

/// An OBJ garment, built on the shipped humanoid standing at rest (as load_obj_garment does).
inline void run_obj_garment(const std::string& text) {
  static const Model body = default_humanoid();
  static const ClothBodyFrame rest = standing_body_frame(body);
  expect_clean([&] {
    const ClothMeshInput mesh = parse_obj_garment(text, "fuzz.obj");
    const ClothModel cloth =
        build_cloth_model(mesh, body, rest, ClothMaterial{}, "fuzz.obj", "fuzz");
    for (double m : cloth.mass) require_finite(m, "particle mass");
    for (double a : cloth.rest_area) require_finite(a, "face area");
  });
}

/// A joint map (data/retarget/README.md).
inline void run_retarget_map(const std::string& text) {
  expect_clean([&] { (void)parse_retarget_map(text, "fuzz.json"); });
}

}  // namespace kinedyn::fuzz
