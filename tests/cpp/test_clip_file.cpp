// The clip file format kinedyn-clip/1: a saved and reloaded clip holds the same data and
// samples bit for bit the same; bad files are rejected with the field and reason.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/common/error.hpp"
#include "core/motion/clip_import.hpp"
#include "core/motion/clip_io.hpp"
#include "test_helpers.hpp"

namespace kinedyn {
namespace {

namespace fs = std::filesystem;

const Clip& kick() {
  static const Clip c =
      import_clip(test::source_path("data/mocap/deepmimic/humanoid3d_kick.txt"), {}).clip;
  return c;
}

fs::path temp_dir() {
  const fs::path d =
      fs::temp_directory_path() / ("kinedyn_clip_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

TEST(ClipFile, RoundTripKeepsDataAndSamples) {
  const Clip& a = kick();
  const fs::path path = temp_dir() / "kick.clip.json";
  save_clip_file(a, path.string());
  const Clip b = load_clip_file(path.string());
  EXPECT_EQ(b.name, a.name);
  EXPECT_EQ(b.source, a.source);
  EXPECT_EQ(b.model, a.model);
  EXPECT_EQ(b.dof_names, a.dof_names);
  EXPECT_EQ(b.loop, a.loop);
  EXPECT_EQ(b.frame_count, a.frame_count);
  EXPECT_EQ(b.frame_time, a.frame_time);
  EXPECT_EQ(b.t_total, a.t_total);
  EXPECT_EQ(b.t_init, a.t_init);
  EXPECT_EQ(b.t_term, a.t_term);
  EXPECT_EQ(b.root_position, a.root_position);
  for (int f = 0; f < a.frame_count; ++f) EXPECT_EQ(b.root_orientation[f], a.root_orientation[f]);
  EXPECT_EQ(b.joint_angles, a.joint_angles);
  for (int p = 0; p < kClipPartCount; ++p) {
    ASSERT_EQ(b.constraints[p].size(), a.constraints[p].size());
    for (size_t k = 0; k < a.constraints[p].size(); ++k) {
      EXPECT_EQ(b.constraints[p][k].begin, a.constraints[p][k].begin);
      EXPECT_EQ(b.constraints[p][k].end, a.constraints[p][k].end);
      EXPECT_EQ(b.constraints[p][k].kind, a.constraints[p][k].kind);
    }
  }
  EXPECT_EQ(b.extremum_times, a.extremum_times);
  EXPECT_EQ(b.extremum_ranges, a.extremum_ranges);
  EXPECT_EQ(nlohmann::json::parse(b.import_report), nlohmann::json::parse(a.import_report));
  ClipSample sa = ClipSample::for_clip(a), sb = ClipSample::for_clip(b);
  for (double t = 0.0; t <= a.t_total; t += 0.0123) {
    sample_clip(a, t, sa);
    sample_clip(b, t, sb);
    EXPECT_EQ(sa.root_position, sb.root_position);
    EXPECT_EQ(sa.root_angular_acceleration, sb.root_angular_acceleration);
    EXPECT_EQ(sa.qdd, sb.qdd);
  }
  // Saving again gives the same bytes.
  EXPECT_EQ(clip_to_json(b), clip_to_json(a));
  fs::remove_all(path.parent_path());
}

/// The kick clip's JSON with one edit, parsed: the error message.
std::string error_after(const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j = nlohmann::json::parse(clip_to_json(kick()));
  edit(j);
  try {
    parse_clip_json(j.dump(), "bad.clip.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ClipFile, BadFilesNameTheFieldAndReason) {
  using J = nlohmann::json;
  EXPECT_EQ(error_after([](J& j) { j["format"] = "kinedyn-clip/9"; }),
            "bad.clip.json: format: unsupported format 'kinedyn-clip/9' (expected kinedyn-clip/1)");
  EXPECT_EQ(error_after([](J& j) { j.erase("frame_time"); }),
            "bad.clip.json: (top): missing field 'frame_time'");
  EXPECT_EQ(error_after([](J& j) {
              j["root_position"][3] = J::array({0.0, 1.0});
            }),
            "bad.clip.json: root_position[3]: expected 3 numbers");
  EXPECT_EQ(error_after([](J& j) { j["joint_angles"][2][5] = "x"; }),
            "bad.clip.json: joint_angles[2]: expected a number");
  EXPECT_EQ(error_after([](J& j) {
              j["root_orientation"][1] = J::array({0.0, 0.0, 0.0, 0.0});
            }),
            "bad.clip.json: root_orientation[1]: zero quaternion");
  EXPECT_EQ(error_after([](J& j) { j["frame_count"] = 12; }),
            "bad.clip.json: root_position: expected 12 rows (frame_count)");
  EXPECT_EQ(error_after([](J& j) { j["constraints"]["left_knee"] = J::array(); }),
            "bad.clip.json: constraints.left_knee: unknown part (root, right_foot, left_foot, "
            "right_hand, left_hand)");
  EXPECT_EQ(error_after([](J& j) { j["constraints"]["root"][0]["kind"] = "floating"; }),
            "bad.clip.json: constraints.root[0].kind: expected angular, spatial or supporting");
  EXPECT_NE(error_after([](J& j) {
              j["constraints"]["root"][0]["end"] = 0.5;
            }).find("bad.clip.json: clip humanoid3d_kick: constraints.root"),
            std::string::npos);
  EXPECT_NE(error_after([](J& j) {
              j["t_total"] = 99.0;
            }).find("t_total must be (frame_count - 1) * frame_time"),
            std::string::npos);
  // Syntax errors carry the line.
  try {
    parse_clip_json("{\n\"format\": \"kinedyn-clip/1\",\n\"name\": oops\n}", "syntax.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("syntax.json:3: invalid JSON", 0), 0u) << e.what();
  }
}

TEST(ClipFile, SaveIsAtomic) {
  const fs::path dir = temp_dir();
  const fs::path path = dir / "a.clip.json";
  { std::ofstream(path) << "old"; }
  save_clip_file(kick(), path.string());
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename(), "a.clip.json");  // no temporary left
  EXPECT_NO_THROW(load_clip_file(path.string()));
  EXPECT_THROW(save_clip_file(kick(), (dir / "missing" / "x.json").string()), Error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace kinedyn
