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

// A POST on robot r1's track 3 with `body` (a literal: HttpRequest::body
// is a view).
HttpRequest TrackRequestOf(const char* body) {
  HttpRequest r;
  r.params = {"r1", "3"};
  r.content_type = kJsonContentType;
  r.body = body;
  return r;
}

// A by-TrackID request's epoch: the body's "epoch" field or the query's
// ?epoch=, either or both when they agree; a malformed one names /epoch.
TEST(WireSceneTest, TheEpochComesFromTheBodyOrTheQuery) {
  HttpRequest r = TrackRequestOf(R"({"category": "mug"})");
  StatusOr<TrackCategoryInput> in = DecodeTrackCategory(r);
  ASSERT_OK(in.status());
  EXPECT_FALSE(in->epoch.has_value());
  EXPECT_EQ(in->track_id, 3);

  r.body = R"({"category": "mug", "epoch": "00ab.1"})";
  in = DecodeTrackCategory(r);
  ASSERT_OK(in.status());
  EXPECT_EQ(in->epoch.value_or(""), "00ab.1");
  r.query.emplace("epoch", "00ab.1");
  in = DecodeTrackCategory(r);
  ASSERT_OK(in.status());
  EXPECT_EQ(in->epoch.value_or(""), "00ab.1");
  r.body = R"({"category": "mug", "epoch": "00ab.2"})";
  EXPECT_THAT(DecodeTrackCategory(r).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("/epoch")));
  r.body = R"({"category": "mug"})";
  in = DecodeTrackCategory(r);
  ASSERT_OK(in.status());
  EXPECT_EQ(in->epoch.value_or(""), "00ab.1");

  for (const char* body :
       {R"({"epoch": 7})", R"({"epoch": ""})", R"({"epoch": "a b"})"}) {
    HttpRequest bad = TrackRequestOf(body);
    EXPECT_THAT(DecodeTrackRecognize(bad).status(),
                StatusIs(StatusCode::kInvalidArgument, HasSubstr("/epoch")))
        << body;
  }
  HttpRequest get;
  get.params = {"r1", "3"};
  get.query.emplace("epoch", "x/y");
  EXPECT_THAT(EpochParam(get, nullptr).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("/epoch")));

  // Every action takes it beside its own fields.
  HttpRequest plan = TrackRequestOf(R"({"epoch": "e.1"})");
  StatusOr<TrackPlanInput> p = DecodeTrackPlan(plan);
  ASSERT_OK(p.status());
  EXPECT_EQ(p->epoch.value_or(""), "e.1");
  HttpRequest aff = TrackRequestOf(R"({"affordance": "top", "epoch": "e.1"})");
  StatusOr<TrackAffordanceInput> a = DecodeTrackAffordance(aff);
  ASSERT_OK(a.status());
  EXPECT_EQ(a->epoch.value_or(""), "e.1");
  HttpRequest grasp = TrackRequestOf(
      R"({"pose": {"position": [0, 0, 1], "orientation": [0, 0, 0, 1]},)"
      R"( "affordance": "top", "epoch": "e.1"})");
  StatusOr<TrackGraspInput> g = DecodeTrackGrasp(grasp);
  ASSERT_OK(g.status());
  EXPECT_EQ(g->epoch.value_or(""), "e.1");
}

// The epoch is in the scene answer and the listing once, and in the answer
// for one object.
TEST(WireSceneTest, AnswersCarryTheEpoch) {
  SceneResult result;
  result.robot = "r1";
  result.epoch = "abc.1";
  result.objects.emplace_back();
  result.objects.back().track_id = 1;
  DecodedScene decoded;
  decoded.decode_ms = 1.0;
  const api::Json scene = api::ToJson(ToWire(result, decoded));
  EXPECT_EQ(scene.at("epoch"), "abc.1");
  EXPECT_FALSE(scene.at("objects").at(0).contains("epoch"));
  StatusOr<api::SceneResponse> parsed = api::ParseSceneResponse(scene);
  ASSERT_OK(parsed.status());
  EXPECT_EQ(parsed->epoch, "abc.1");

  ObjectList list;
  list.robot = "r1";
  list.epoch = "abc.1";
  const api::Json listing = api::ToJson(ToWire(list));
  EXPECT_EQ(listing.at("epoch"), "abc.1");
  StatusOr<api::ObjectListResponse> l = api::ParseObjectListResponse(listing);
  ASSERT_OK(l.status());
  EXPECT_EQ(l->epoch, "abc.1");

  ObjectSnapshot one;
  one.track_id = 1;
  one.epoch = "abc.1";
  const api::Json object = api::ToJson(ToWire(one));
  EXPECT_EQ(object.at("epoch"), "abc.1");
  StatusOr<api::SceneObjectWire> o = api::ParseSceneObject(object, "");
  ASSERT_OK(o.status());
  EXPECT_EQ(o->epoch.value_or(""), "abc.1");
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
