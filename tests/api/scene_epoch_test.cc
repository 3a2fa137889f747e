// The epoch of the scene API's bodies (api/scene_messages.h): answers carry
// it and parse without it (an older server's), every by-TrackID request
// accepts it beside its own fields, and a stale one is a 409.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "api/errors.h"
#include "api/scene_messages.h"
#include "tests/testing/status_matchers.h"

namespace engram::api {
namespace {

using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

TEST(SceneEpochTest, AnswersCarryItAndParseWithoutIt) {
  SceneResponse scene;
  scene.robot = "r1";
  scene.epoch = "0123abcd.2";
  const Json json = ToJson(scene);
  EXPECT_EQ(json.at("epoch"), "0123abcd.2");
  StatusOr<SceneResponse> back = ParseSceneResponse(json);
  ASSERT_OK(back.status());
  EXPECT_EQ(back->epoch, "0123abcd.2");
  Json old = json;
  old.erase("epoch");
  back = ParseSceneResponse(old);
  ASSERT_OK(back.status());
  EXPECT_EQ(back->epoch, "");

  ObjectListResponse list;
  list.epoch = "0123abcd.2";
  Json listing = ToJson(list);
  EXPECT_EQ(listing.at("epoch"), "0123abcd.2");
  listing.erase("epoch");
  ASSERT_OK(ParseObjectListResponse(listing).status());

  SceneObjectWire object;
  object.track_id = 4;
  EXPECT_FALSE(ToJson(object).contains("epoch"));
  object.epoch = "0123abcd.2";
  StatusOr<SceneObjectWire> o = ParseSceneObject(ToJson(object), "");
  ASSERT_OK(o.status());
  EXPECT_EQ(o->epoch.value_or(""), "0123abcd.2");
}

TEST(SceneEpochTest, EveryTrackRequestAcceptsIt) {
  const Json epoch = {{"epoch", "e.1"}};
  Json category = {{"category", "mug"}, {"epoch", "e.1"}};
  EXPECT_OK(ParseTrackCategoryRequest(category).status());
  EXPECT_OK(ParseTrackRecognizeRequest(epoch).status());
  EXPECT_OK(ParseTrackAffordanceRequest({{"affordance", "top"}, {"epoch", "e"}})
                .status());
  EXPECT_OK(ParseTrackPlanRequest(epoch).status());
  EXPECT_OK(
      ParseTrackGraspRequest(
          {{"pose", {{"position", {0, 0, 1}}, {"orientation", {0, 0, 0, 1}}}},
           {"affordance", "top"},
           {"epoch", "e.1"}})
          .status());
  StatusOr<std::optional<std::string>> e = ParseTrackEpoch(epoch);
  ASSERT_OK(e.status());
  EXPECT_EQ(e->value_or(""), "e.1");
  e = ParseTrackEpoch(Json::object());
  ASSERT_OK(e.status());
  EXPECT_FALSE(e->has_value());
  for (const Json& bad :
       {Json(3), Json(""), Json("a/b"), Json(std::string(65, 'a'))}) {
    EXPECT_THAT(ParseTrackEpoch({{"epoch", bad}}).status(),
                StatusIs(StatusCode::kInvalidArgument, HasSubstr("/epoch")))
        << bad.dump();
  }
  EXPECT_OK(ValidateTrackEpoch(std::string(64, 'a')));
}

TEST(SceneEpochTest, AStaleEpochIsA409) {
  const Status stale = AbortedError("stale epoch: 'a.1' is not 'b.1'");
  EXPECT_EQ(HttpStatusFor(stale.code()), 409);
  const std::string body = ErrorBody(stale);
  EXPECT_THAT(body, HasSubstr("\"ABORTED\""));
  EXPECT_THAT(StatusFromErrorBody(409, body),
              StatusIs(StatusCode::kAborted, HasSubstr("stale epoch")));
}

}  // namespace
}  // namespace engram::api
