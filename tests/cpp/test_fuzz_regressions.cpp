// Every input the fuzz targets once failed on (fuzz/regressions/TARGET/*, make fuzz) is replayed
// through the same target body (fuzz/parser_targets.hpp): a kinedyn::Error with a message, or
// a parse whose output is finite, and no crash (the ASan pass runs this too).  The named tests
// pin what each fixed bug now answers.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "../../fuzz/parser_targets.hpp"
#include "core/motion/clip_import.hpp"
#include "test_helpers.hpp"

namespace kinedyn {
namespace {

namespace fs = std::filesystem;

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::map<std::string, std::function<void(const std::string&)>>& targets() {
  static const std::map<std::string, std::function<void(const std::string&)>> t = {
      {"bvh", fuzz::run_bvh},
      {"deepmimic_character", fuzz::run_deepmimic_character},
      {"deepmimic_motion", fuzz::run_deepmimic_motion},
      {"model_json", fuzz::run_model_json},
      {"keyframed_action", fuzz::run_keyframed_action},
      {"clip_json", fuzz::run_clip_json},
      {"obj_garment", fuzz::run_obj_garment},
      {"retarget_map", fuzz::run_retarget_map},
  };
  return t;
}

TEST(FuzzRegressions, EveryKeptInputIsACleanAnswer) {
  const fs::path root = test::source_path("fuzz/regressions");
  int replayed = 0;
  for (const auto& [name, run] : targets()) {
    const fs::path dir = root / name;
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (!entry.is_regular_file() || entry.path().filename() == "README.md") continue;
      SCOPED_TRACE(entry.path().string());
      run(read_file(entry.path()));
      ++replayed;
    }
  }
  EXPECT_GE(replayed, 0);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// A shipped BVH cut to two frames with another frame time.
std::string two_frames_of(const std::string& shipped, const std::string& frame_time) {
  const std::string text = read_file(test::source_path(shipped));
  std::istringstream in(text.substr(text.find("MOTION")));
  std::string line, out = text.substr(0, text.find("MOTION")) +
                          "MOTION\nFrames: 2\nFrame Time: " + frame_time + "\n";
  std::getline(in, line);  // MOTION
  std::getline(in, line);  // Frames:
  std::getline(in, line);  // Frame Time:
  for (int f = 0; f < 2 && std::getline(in, line); ++f) out += line + "\n";
  return out;
}

// A small file claiming two billion frames was a 2e9 × channels allocation before the values
// were counted (std::bad_alloc, or the whole memory of the server via UploadClip).
TEST(FuzzRegressions, BvhFrameCountIsNotAnAllocationRequest) {
  const std::string text =
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n}\n"
      "MOTION\nFrames: 2000000000\nFrame Time: 0.1\n1 2 3\n";
  EXPECT_EQ(error_of([&] { parse_bvh(text, "big.bvh"); }),
            "big.bvh:10: file ends after 1 of 2000000000 frames (truncated?)");
  // A last line with fewer values than a frame is still named as such.
  EXPECT_EQ(error_of([&] { parse_bvh(text + "4 5\n", "big.bvh"); }),
            "big.bvh:11: frame 1 has 2 values; the hierarchy has 3 channels");
  fuzz::run_bvh(text);
}

// Two frames an hour apart were resampled to 108,001 frames at 30 Hz (and a frame time of 1e300
// overflowed the int frame count: undefined behaviour).
TEST(FuzzRegressions, ImportRefusesMotionsLongerThanTenMinutes) {
  const fs::path dir = fs::temp_directory_path() / "kinedyn_fuzz_regressions";
  fs::create_directories(dir);
  for (const char* frame_time : {"3600", "1e300"}) {
    const fs::path file = dir / "long.bvh";
    std::ofstream(file) << two_frames_of("data/mocap/cmu/02_01.bvh", frame_time);
    const std::string e = error_of([&] { import_clip(file.string(), ImportOptions{}); });
    EXPECT_NE(e.find(file.string() + ": the motion lasts "), std::string::npos) << e;
    EXPECT_NE(e.find(" s; at most 600 s can be retargeted"), std::string::npos) << e;
  }
  // Just under the limit imports (599 s, sampled at 1 Hz to keep the test fast: 600 frames).
  const fs::path file = dir / "long.bvh";
  std::ofstream(file) << two_frames_of("data/mocap/cmu/02_01.bvh", "599");
  ImportOptions slow;
  slow.frame_time = 1.0;
  EXPECT_EQ(import_clip(file.string(), slow).clip.frame_count, 600);
  fs::remove_all(dir);
}

// A key at t = 1e6 s baked 3e7 frames (gigabytes) before anything else was checked.
TEST(FuzzRegressions, KeyframedActionsAreAtMostTenMinutes) {
  const std::string text =
      R"({"format": "kinedyn-keyframes/1", "name": "long", "keys": [{"t": 0}, {"t": 1000000}]})";
  EXPECT_EQ(error_of([&] { build_keyframed_action(text, "long.json", test::humanoid()); }),
            "long.json: keys[1].t: at most 600 s");
  fuzz::run_keyframed_action(text);
}

// A supporting interval was used to index frames before anything checked it: begin = -1 read
// frame -30 (a heap overflow under ASan), end = 1e300 overflowed the int frame index (UBSan).
TEST(FuzzRegressions, KeyframedSupportIntervalsLieWithinTheAction) {
  for (const char* interval :
       {"[-1, 1, \"supporting\"]", "[0, 1e300, \"supporting\"]", "[0.5, 0.5, \"supporting\"]"}) {
    const std::string text = std::string(R"({"format": "kinedyn-keyframes/1", "name": "x", )") +
                             R"("constraints": {"right_foot": [)" + interval +
                             R"(]}, "keys": [{"t": 0}, {"t": 1}]})";
    EXPECT_EQ(error_of([&] { build_keyframed_action(text, "x.json", test::humanoid()); }),
              "x.json: constraints.right_foot[0]: expected 0 <= begin < end <= 1 (the last key)")
        << interval;
    fuzz::run_keyframed_action(text);
  }
}

// A number beyond double ("1e400") made nlohmann::json throw out_of_range, which json_util::parse
// did not turn into a kinedyn::Error: an uncaught exception from every JSON format (found by
// fuzz_deepmimic_motion: '0.294e0318799').
TEST(FuzzRegressions, NumbersBeyondDoubleAreAJsonError) {
  const DeepMimicCharacter character =
      load_deepmimic_character(test::source_path("data/mocap/deepmimic/humanoid3d_character.txt"));
  const std::string motion = "{\"Loop\": \"none\",\n \"Frames\": [[1e400]]}";
  EXPECT_EQ(error_of([&] { parse_deepmimic_motion(motion, "m.txt", character); }),
            "m.txt:2: invalid JSON: number overflow parsing '1e400'");
  EXPECT_EQ(error_of([&] { parse_model_json("{\"format\": -1e400}", "m.json"); }),
            "m.json:1: invalid JSON: number overflow parsing '-1e400'");
  fuzz::run_deepmimic_motion(motion);
  fuzz::run_clip_json("[1e999]");
}

}  // namespace
}  // namespace kinedyn
