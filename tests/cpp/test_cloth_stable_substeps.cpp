// The substeps a world gives a garment (core/cloth/stable_substeps.hpp): the chapter's three when
// they are stable, the fewest more when the garment's light particles need them (the shipped
// cape and apron, which Spawn refused with INTERNAL before: fuzz_requests' first finding).
#include <gtest/gtest.h>

#include "core/cloth/body_frame.hpp"
#include "core/cloth/cloth_step.hpp"
#include "core/cloth/obj_import.hpp"
#include "core/cloth/skirt.hpp"
#include "core/cloth/stable_substeps.hpp"
#include "core/common/error.hpp"
#include "test_helpers.hpp"

namespace kinedyn {
namespace {

ClothModel shipped(const char* name) {
  return load_obj_garment(test::source_path(std::string("data/garments/") + name + ".obj"),
                          test::humanoid());
}

TEST(StableSubsteps, TheSkirtKeepsThreeSubsteps) {
  const ClothModel skirt = make_skirt(test::humanoid(), standing_body_frame(test::humanoid()));
  EXPECT_EQ(stable_step_settings(skirt, ClothStepSettings{}).substeps, 3);
}

TEST(StableSubsteps, TheCapeAndApronGetFourInsteadOfFailing) {
  for (const char* name : {"cape", "apron"}) {
    SCOPED_TRACE(name);
    const ClothModel m = shipped(name);
    ClothStepSettings three;
    EXPECT_GT(stability_number(m, three), 2.0);  // 2.06 and 2.09: past semi-implicit Euler's 2
    EXPECT_THROW(check_stability(m, three), Error);
    const ClothStepSettings st = stable_step_settings(m, three);
    EXPECT_EQ(st.substeps, 4);
    EXPECT_LE(stability_number(m, st), 2.0);
    EXPECT_NO_THROW(check_stability(m, st));
    // Everything else as given.
    EXPECT_EQ(st.frame_dt, three.frame_dt);
    EXPECT_EQ(st.stretch_iterations, three.stretch_iterations);
  }
}

TEST(StableSubsteps, MoreSubstepsAskedForAreKept) {
  ClothStepSettings six;
  six.substeps = 6;
  EXPECT_EQ(stable_step_settings(shipped("cape"), six).substeps, 6);
}

TEST(StableSubsteps, AMaterialNoSubstepCountHoldsStillThrowsTheStabilityError) {
  ClothMaterial stiff;
  stiff.k_elastic = 8.0e4;  // ω h grows with √k: 100× the cape's 2.06 at three substeps
  const ClothModel m =
      load_obj_garment(test::source_path("data/garments/cape.obj"), test::humanoid(), stiff);
  try {
    stable_step_settings(m, ClothStepSettings{});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("with 12 euler substeps per frame"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace kinedyn
