// The action library (dissertation 3.3; server/core/synth/action_library.hpp): the shipped
// actions load for the humanoid, names are unique and sorted, a clip for another skeleton is a
// clear error, and actions added at run time do not change snapshots already handed out.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/common/error.hpp"
#include "core/motion/clip_io.hpp"
#include "core/synth/action_library.hpp"
#include "test_helpers.hpp"

namespace kinedyn::synth {
namespace {

std::shared_ptr<const Model> humanoid_ptr() {
  static const auto m = std::make_shared<const Model>(test::humanoid());
  return m;
}

std::shared_ptr<const ActionLibrary> shipped() {
  static const auto lib = load_action_library(humanoid_ptr(), test::source_path("data"));
  return lib;
}

TEST(ActionLibrary, ShippedActionsLoadAndFit) {
  const auto lib = shipped();
  for (const ActionEntry& e : lib->entries()) {
    EXPECT_TRUE(e.fits) << e.name << ": " << e.problem;
    ASSERT_TRUE(e.action) << e.name;
    EXPECT_EQ(e.action->name, e.name);
    EXPECT_GT(e.action->clip.t_total, 0.0);
    EXPECT_EQ(static_cast<int>(e.action->profile.joint.size()), test::humanoid().dof_count());
  }
  for (const char* name : {"still", "squat", "games105_idle", "games105_walk", "deepmimic_punch",
                           "deepmimic_kick", "deepmimic_getup_faceup"})
    EXPECT_TRUE(lib->find(name)) << name;
  for (size_t i = 1; i < lib->entries().size(); ++i)
    EXPECT_LT(lib->entries()[i - 1].name, lib->entries()[i].name);
  EXPECT_EQ(lib->find("no_such_action"), nullptr);
  EXPECT_EQ(lib->entry("no_such_action"), nullptr);
}

TEST(ActionLibrary, StillStandsAtRest) {
  const auto still = shipped()->find("still");
  ASSERT_TRUE(still);
  EXPECT_NEAR(still->profile.root_linear, 0.0, 1e-9);
  for (double v : still->profile.joint) EXPECT_NEAR(v, 0.0, 1e-9);
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() /
        ("kinedyn_synth_lib_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_ / "clips");
    std::filesystem::create_directories(dir_ / "actions");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(TempDir, ClipOfAnotherSkeletonIsListedWithItsProblem) {
  Clip c = shipped()->find("still")->clip;
  c.joint_angles = Eigen::MatrixXd(c.joint_angles.view().leftCols(c.dof_count() - 1));
  c.dof_names.pop_back();
  c.name = "short";
  build_clip(c);
  save_clip_file(c, (dir_ / "clips" / "short.clip.json").string());
  std::filesystem::copy_file(test::source_path("data/actions/still.json"),
                             dir_ / "actions" / "still.json");
  const auto lib = load_action_library(humanoid_ptr(), dir_.string());
  ASSERT_NE(lib->entry("short"), nullptr);
  EXPECT_FALSE(lib->entry("short")->fits);
  EXPECT_NE(lib->entry("short")->problem.find("DOF"), std::string::npos)
      << lib->entry("short")->problem;
  EXPECT_EQ(lib->find("short"), nullptr);
  EXPECT_TRUE(lib->find("still"));
}

TEST_F(TempDir, AddingAtRunTimeLeavesOldSnapshotsAlone) {
  SharedActionLibrary shared(shipped());
  const auto before = shared.current();
  std::filesystem::copy_file(test::source_path("data/actions/squat.json"),
                             dir_ / "actions" / "squat2.json");
  const auto added = shared.add_file((dir_ / "actions" / "squat2.json").string());
  EXPECT_EQ(added->name, "squat2");
  EXPECT_EQ(before->find("squat2"), nullptr);
  EXPECT_TRUE(shared.current()->find("squat2"));
  EXPECT_EQ(shared.current()->entries().size(), before->entries().size() + 1);
  // A taken name is a clear error and changes nothing.
  EXPECT_THROW(shared.add_file((dir_ / "actions" / "squat2.json").string()), Error);
  EXPECT_EQ(shared.current()->entries().size(), before->entries().size() + 1);
}

TEST_F(TempDir, BvhUploadBecomesAnAction) {
  SharedActionLibrary shared(shipped());
  const auto a = shared.add_bvh(test::source_path("data/mocap/games105/idle.bvh"), "my_idle");
  EXPECT_EQ(a->source, "upload");
  EXPECT_TRUE(shared.current()->find("my_idle"));
  EXPECT_THROW(shared.add_bvh(test::source_path("data/mocap/games105/idle.bvh"), "still"), Error);
}

}  // namespace
}  // namespace kinedyn::synth
