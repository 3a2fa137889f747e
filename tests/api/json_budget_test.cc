// The JSON value budget of request bodies: a body is refused as it is
// parsed once it holds more values than a cloud within the point limit
// needs, so that its DOM is never built whole.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "api/cloud.h"
#include "api/json_fields.h"
#include "api/scene_messages.h"
#include "tests/testing/status_matchers.h"

namespace engram::api {
namespace {

using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

// `n` rows "[x,y,z]" (or with colour) separated by commas.
std::string Rows(size_t n, bool color) {
  std::string out;
  out.reserve(n * 24);
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) out += ',';
    out += color ? "[0.125,0.25," + std::to_string(i % 7) + ",255,0,7]"
                 : "[0.125,0.25," + std::to_string(i % 7) + "]";
  }
  return out;
}

// A request body was parsed whole into a DOM before the cloud's point limit
// was checked: 32 MiB of "[0,0,0]," rows built half a gigabyte. Here a body
// of 100 times the limit's rows, whose end is not even JSON: refused for its
// size, not its syntax, so the parse stopped before it reached the end.
TEST(JsonBudgetTest,
     BodyOfPointRowsBeyondTheLimitIsRefusedBeforeItsDomIsBuilt) {
  CloudLimits limits;
  limits.max_points = 1000;
  const size_t budget = JsonValueBudget(limits);
  EXPECT_EQ(budget, 7 * 1000 + kJsonValuesBesideClouds);
  const std::string hostile =
      "{\"cloud\": {\"points\": [" + Rows(100 * 1000, false) + "]}} oops";
  // Without a budget the parser reads to the end and finds the syntax error.
  EXPECT_THAT(ParseJson(hostile), StatusIs(StatusCode::kInvalidArgument,
                                           HasSubstr("invalid JSON at byte")));
  EXPECT_THAT(ParseJson(hostile, budget),
              StatusIs(StatusCode::kResourceExhausted,
                       HasSubstr("body: more than 11096 JSON values")));
  // The scene route's parser (long strings lifted out) is bounded the same.
  EXPECT_THAT(ParseSceneRequestBody(hostile, limits),
              StatusIs(StatusCode::kResourceExhausted,
                       HasSubstr("body: more than 11096 JSON values")));
  const std::string long_string(5000, 'A');
  EXPECT_THAT(
      ParseSceneRequestBody("{\"note\": \"" + long_string +
                                "\", \"cloud\": {\"points\": [" +
                                Rows(100 * 1000, false) + "]}} oops",
                            limits),
      StatusIs(StatusCode::kResourceExhausted, HasSubstr("JSON values")));
}

// Every valid request fits: a cloud of exactly max_points rows, with colour
// or not, and the rest of a request beside it.
TEST(JsonBudgetTest, CloudOfTheMostPointsAndTheRestOfTheRequestFits) {
  CloudLimits limits;
  limits.max_points = 1000;
  for (const bool color : {false, true}) {
    SCOPED_TRACE(color);
    const std::string body =
        "{\"cloud\": {\"frame\": \"camera\", \"points\": [" +
        Rows(limits.max_points, color) +
        "]}, \"table_normal\": [0, 0, 1], \"sensor_pose\": {\"position\": "
        "[0, 0, 1], \"orientation\": [0, 0, 0, 1]}, \"include_indices\": "
        "true}";
    StatusOr<Json> json = ParseJson(body, JsonValueBudget(limits));
    ASSERT_OK(json);
    EXPECT_OK(DecodeCloud((*json)["cloud"], "/cloud", limits));
    StatusOr<SceneRequest> scene = ParseSceneRequestBody(body, limits);
    ASSERT_OK(scene);
    EXPECT_EQ(scene->cloud.cloud.points.size(), limits.max_points);
  }
  // One row more is still the cloud's own error, naming the field.
  const std::string over =
      "{\"cloud\": {\"points\": [" + Rows(limits.max_points + 1, true) + "]}}";
  StatusOr<Json> json = ParseJson(over, JsonValueBudget(limits));
  ASSERT_OK(json);
  EXPECT_THAT(DecodeCloud((*json)["cloud"], "/cloud", limits),
              StatusIs(StatusCode::kResourceExhausted,
                       HasSubstr("/cloud/points: 1001 points")));
  // Without a cloud the default budget of a body holds.
  EXPECT_THAT(ParseJson("[" + Rows(2000, false) + "]", kJsonValuesBesideClouds),
              StatusIs(StatusCode::kResourceExhausted));
  EXPECT_OK(ParseJson("[" + Rows(1000, false) + "]", kJsonValuesBesideClouds));
}

}  // namespace
}  // namespace engram::api
