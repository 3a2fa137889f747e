#include "tools/grasp_bench/scene_mjcf.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "tests/testing/status_matchers.h"

namespace engram::grasp_bench {
namespace {

using Eigen::Vector3d;
using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos;
       at = text.find(what, at + 1)) {
    ++n;
  }
  return n;
}

TEST(SceneMjcfTest, SceneHasTableObjectPartsAndGripper) {
  const BenchObject object = GeneratedObjects().front();
  auto xml = SceneMjcf(object);
  ASSERT_OK(xml);
  EXPECT_THAT(*xml, HasSubstr("name=\"table\" type=\"plane\""));
  EXPECT_THAT(*xml, HasSubstr("<body name=\"object\""));
  EXPECT_THAT(*xml, HasSubstr("<body name=\"gripper\""));
  EXPECT_THAT(*xml, HasSubstr("<weld body1=\"target\" body2=\"gripper\""));
  // One geom in the object's group per part.
  EXPECT_EQ(Count(*xml, "<geom group=\"" + std::to_string(kObjectGroup) + "\""),
            object.parts.size());
  // Two finger actuators limited to the gripper's force.
  EXPECT_EQ(Count(*xml, "<position name=\"finger_"), 2u);
  EXPECT_THAT(*xml, HasSubstr("forcerange=\"-20 20\""));
}

TEST(SceneMjcfTest, ParkedGripperPointsDownFarAboveTheTable) {
  const perception::Pose X_WG = ParkedGripperPose();
  EXPECT_GT(X_WG.position.z(), 0.5);
  EXPECT_TRUE((X_WG.orientation * Vector3d::UnitZ())
                  .isApprox(-Vector3d::UnitZ(), 1e-12));
}

TEST(SceneMjcfTest, BadParamsNameTheField) {
  EXPECT_OK(ValidateSceneParams(SceneParams{}));
  SceneParams params;
  params.timestep = 0.0;
  EXPECT_THAT(ValidateSceneParams(params),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("timestep")));
  params = SceneParams{};
  params.contact_timeconst = params.timestep;
  EXPECT_THAT(
      ValidateSceneParams(params),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("contact_timeconst")));
  params = SceneParams{};
  params.gripper.finger_force = -1.0;
  EXPECT_THAT(
      SceneMjcf(GeneratedObjects().front(), params),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("finger_force")));
}

}  // namespace
}  // namespace engram::grasp_bench
