// The scene routes' wire layer (server/wire_scene.h) in process: a scene
// request's robot and body are refused with the field named, in the order
// the answers have always had; an organized cloud keeps its NaN points;
// the domain answers encode as the api/ wire types. And the name rule the
// wire checks (api::ValidateName) is the one the use cases assume
// (IsValidName).
#include "server/wire_scene.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "common/names.h"
#include "server/knowledge_results.h"
#include "server/wire.h"
#include "tests/testing/status_matchers.h"

namespace engram::server::wire {
namespace {

using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

HttpRequest SceneRequestOf(const std::string& robot, const std::string& body,
                           const std::string& type = kJsonContentType) {
  HttpRequest r;
  r.params = {robot};
  r.content_type = type;
  r.body = body;
  return r;
}

// A 16 x 12 organized cloud whose every third point is NaN.
api::SceneRequest Organized() {
  api::SceneRequest r;
  r.cloud.cloud.frame = "camera";
  for (int v = 0; v < 12; ++v) {
    for (int u = 0; u < 16; ++u) {
      if ((u + v) % 3 == 0) {
        r.cloud.cloud.points.push_back({NAN, NAN, NAN});
      } else {
        r.cloud.cloud.points.push_back({0.01 * u, 0.01 * v, 1.0});
      }
    }
  }
  r.cloud.width = 16;
  r.cloud.height = 12;
  return r;
}

// A use case names the input it rejects; the wire layer answers with the
// request's field, whatever the status code, and leaves other errors alone.
TEST(WireTest, NameInputPutsTheFieldInPlaceOfTheInput) {
  EXPECT_EQ(NameInput(InvalidArgumentError("no point fell inside the grid")
                          .WithContext(kCloudInput)),
            InvalidArgumentError("/cloud: no point fell inside the grid"));
  EXPECT_EQ(NameInput(FailedPreconditionError("does not point at the object")
                          .WithContext(kPoseInput)),
            FailedPreconditionError("/pose: does not point at the object"));
  EXPECT_EQ(NameInput(NotFoundError("no table")), NotFoundError("no table"));
  EXPECT_EQ(NameInput(InvalidArgumentError("clouds: 3")),
            InvalidArgumentError("clouds: 3"));
  EXPECT_EQ(NameInput(InvalidArgumentError("cloud")),
            InvalidArgumentError("cloud"));
  StatusOr<int> ok = NameInput(StatusOr<int>(7));
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(*ok, 7);
}

TEST(WireSceneTest, BadRobotAndBadBodiesNameTheField) {
  const std::string empty = "{}";
  EXPECT_THAT(DecodeScene(SceneRequestOf("bad name", empty), {}).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("/robot")));
  // The content type is checked before the robot.
  EXPECT_THAT(
      DecodeScene(SceneRequestOf("bad name", empty, "text/plain"), {}).status(),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("Content-Type")));
  EXPECT_THAT(DecodeScene(SceneRequestOf("r1", empty), {}).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("/cloud")));
  EXPECT_THAT(
      DecodeSceneBody(R"({"cloud": {"encoding": "xyz32", "data": )"
                      R"("AAAAAAAAAAAAAAAA", "width": 2, "height": 2}})",
                      {})
          .status(),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("/cloud/data")));
}

TEST(WireSceneTest, NanPointsAreFineInAnOrganizedCloudOnly) {
  const api::Json body = api::ToJson(Organized(), api::CloudEncoding::kXyz32);
  StatusOr<DecodedScene> organized = DecodeSceneBody(body.dump(), {});
  ASSERT_OK(organized.status());
  EXPECT_EQ(organized->input.cloud.size(), 16u * 12u);
  EXPECT_EQ(organized->input.cloud.width, 16u);
  EXPECT_EQ(organized->input.cloud.height, 12u);
  EXPECT_EQ(organized->input.frame, "camera");
  EXPECT_FALSE(organized->input.cloud.points[0].allFinite());
  api::Json unorganized = body;
  unorganized["cloud"].erase("width");
  unorganized["cloud"].erase("height");
  EXPECT_THAT(DecodeSceneBody(unorganized.dump(), {}).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("not finite")));
}

TEST(WireSceneTest, SensorPoseGivesTheUpDirection) {
  api::SceneRequest r = Organized();
  // The sensor looks along the world's -z: its z axis is the world's -z.
  r.sensor_pose = api::WirePose{{0, 0, 1}, {1, 0, 0, 0}};
  StatusOr<DecodedScene> d =
      DecodeSceneBody(api::ToJson(r, api::CloudEncoding::kXyz32).dump(), {});
  ASSERT_OK(d.status());
  ASSERT_TRUE(d->input.up.has_value());
  EXPECT_NEAR(d->input.up->z(), -1.0, 1e-12);
  r.table_normal = api::Vec3{0, 1, 0};
  d = DecodeSceneBody(api::ToJson(r, api::CloudEncoding::kXyz32).dump(), {});
  ASSERT_OK(d.status());
  EXPECT_EQ(*d->input.up, Eigen::Vector3d(0, 1, 0)) << "the normal wins";
}

TEST(WireSceneTest, SnapshotEncodesAsTheWireObject) {
  ObjectSnapshot o;
  o.track_id = 7;
  o.box.pose.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
  o.box.dimensions = Eigen::Vector3d(0.05, 0.06, 0.07);
  o.points = 900;
  o.category = "mug";
  o.confidence = 0.75;
  o.scores = {{"mug", 0.75, -3.0}, {"cup", 0.25, -4.0}};
  o.affordance = "Unknown";
  o.indices = std::vector<int>{3, 4};
  const api::SceneObjectWire w = ToWire(o);
  EXPECT_EQ(w.track_id, 7);
  EXPECT_EQ(w.box.center, (api::Vec3{0.1, 0.2, 0.3}));
  EXPECT_EQ(w.confidence.value_or(0), 0.75);
  ASSERT_EQ(w.scores.size(), 2u);
  EXPECT_EQ(w.scores[1].category, "cup");
  EXPECT_EQ(w.affordance.value_or(""), "Unknown");
  EXPECT_EQ(*w.indices, (std::vector<int64_t>{3, 4}));
  o.confidence.reset();
  EXPECT_FALSE(ToWire(o).confidence.has_value());
}

TEST(WireSceneTest, ThePreconditionRuleIsTheWiresRule) {
  for (const char* name : {"mug", "Mug_2.b-x", "9lives", "", " mug", "_mug",
                           "mug/cup", "tasse\xc3\xa9", "a b",
                           "a234567890123456789012345678901234567890123456789"
                           "012345678901234",
                           "a234567890123456789012345678901234567890123456789"
                           "0123456789012345"}) {
    EXPECT_EQ(IsValidName(name), api::ValidateName(name, "/name").ok())
        << "'" << name << "'";
  }
}

}  // namespace
}  // namespace engram::server::wire
