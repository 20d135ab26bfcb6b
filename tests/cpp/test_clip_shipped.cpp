// The shipped clips (data/clips, README there): each loads, fits the shipped humanoid, and is
// what the documented import command gives today (so a change to the importer that changes
// them shows up here, and the files get re-made).
#include <gtest/gtest.h>

#include <cctype>

#include "core/motion/clip_import.hpp"
#include "core/motion/clip_io.hpp"
#include "test_helpers.hpp"

namespace kinedyn {
namespace {

/// A test name from a file name: letters and digits kept, the rest '_'.
template <class T>
std::string param_name_clip(const ::testing::TestParamInfo<T>& info) {
  std::string out = info.param.clip;
  for (char& ch : out)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return out;
}

struct Shipped {
  const char* clip;
  const char* source;
  int skip;
};

class ShippedClip : public ::testing::TestWithParam<Shipped> {};

TEST_P(ShippedClip, LoadsAndMatchesAFreshImport) {
  const Shipped& s = GetParam();
  const Clip shipped = load_clip_file(test::source_path(std::string("data/clips/") + s.clip));
  std::vector<std::string> names;
  for (const Dof& d : test::humanoid().dofs) names.push_back(d.name);
  EXPECT_NO_THROW(check_clip_fits(shipped, names, "humanoid"));
  EXPECT_EQ(shipped.model, "humanoid");
  EXPECT_EQ(shipped.source, std::string("data/mocap/") + s.source);

  ImportOptions o;
  o.skip_frames = s.skip;
  const Clip fresh = import_clip(test::source_path(std::string("data/mocap/") + s.source), o).clip;
  ASSERT_EQ(fresh.frame_count, shipped.frame_count);
  EXPECT_EQ(fresh.t_total, shipped.t_total);
  EXPECT_EQ(fresh.t_init, shipped.t_init);
  EXPECT_EQ(fresh.loop, shipped.loop);
  EXPECT_LT((fresh.joint_angles.view() - shipped.joint_angles.view()).cwiseAbs().maxCoeff(), 1e-12);
  for (int f = 0; f < fresh.frame_count; ++f) {
    EXPECT_LT(glm::length(fresh.root_position[f] - shipped.root_position[f]), 1e-12);
    EXPECT_LT(std::abs(glm::dot(fresh.root_orientation[f], shipped.root_orientation[f])) - 1.0,
              1e-12);
  }
  for (int p = 0; p < kClipPartCount; ++p) {
    ASSERT_EQ(fresh.constraints[p].size(), shipped.constraints[p].size())
        << clip_part_name(static_cast<ClipPart>(p));
    for (size_t k = 0; k < fresh.constraints[p].size(); ++k) {
      EXPECT_EQ(fresh.constraints[p][k].kind, shipped.constraints[p][k].kind);
      EXPECT_NEAR(fresh.constraints[p][k].end, shipped.constraints[p][k].end, 1e-12);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Data, ShippedClip,
    ::testing::Values(Shipped{"cmu_02_01_walk.clip.json", "cmu/02_01.bvh", 1},
                      Shipped{"games105_idle.clip.json", "games105/idle.bvh", 0},
                      Shipped{"games105_walk.clip.json", "games105/walkF.bvh", 0},
                      Shipped{"deepmimic_walk.clip.json", "deepmimic/humanoid3d_walk.txt", 0},
                      Shipped{"deepmimic_punch.clip.json", "deepmimic/humanoid3d_punch.txt", 0},
                      Shipped{"deepmimic_kick.clip.json", "deepmimic/humanoid3d_kick.txt", 0},
                      Shipped{"deepmimic_getup_faceup.clip.json",
                              "deepmimic/humanoid3d_getup_faceup.txt", 0},
                      Shipped{"deepmimic_getup_facedown.clip.json",
                              "deepmimic/humanoid3d_getup_facedown.txt", 0}),
    param_name_clip<ShippedClip::ParamType>);

}  // namespace
}  // namespace kinedyn
