#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "api/base64.h"
#include "api/cloud.h"
#include "api/errors.h"
#include "api/json_fields.h"
#include "api/messages.h"
#include "common/random.h"
#include "tests/testing/status_matchers.h"

namespace engram::api {
namespace {

using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

TEST(Base64Test, RoundTripsEveryLengthAndKnownVectors) {
  EXPECT_EQ(Base64Encode(""), "");
  EXPECT_EQ(Base64Encode("f"), "Zg==");
  EXPECT_EQ(Base64Encode("fo"), "Zm8=");
  EXPECT_EQ(Base64Encode("foo"), "Zm9v");
  EXPECT_EQ(Base64Encode("foobar"), "Zm9vYmFy");
  Rng rng(1);
  for (size_t n = 0; n < 70; ++n) {
    std::string bytes(n, '\0');
    for (char& c : bytes) c = static_cast<char>(rng.Below(256));
    StatusOr<std::string> back = Base64Decode(Base64Encode(bytes));
    ASSERT_OK(back);
    EXPECT_EQ(*back, bytes);
  }
}

TEST(Base64Test, StrictDecoding) {
  EXPECT_THAT(Base64Decode("Zm9"), StatusIs(StatusCode::kInvalidArgument,
                                            HasSubstr("multiple of 4")));
  EXPECT_THAT(Base64Decode("Zm*v"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("offset 2")));
  EXPECT_THAT(Base64Decode("Z==="), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(Base64Decode("Zg==Zm9v"), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(Base64Decode("Zm9v\n"), StatusIs(StatusCode::kInvalidArgument));
}

TEST(JsonFieldsTest, ParseErrorsSayWhere) {
  EXPECT_THAT(ParseJson("{\"a\": }"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("at byte 7")));
  EXPECT_THAT(ParseJson(std::string(100, '[') + std::string(100, ']')),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("nesting")));
  EXPECT_OK(ParseJson(std::string(kMaxJsonDepth, '[') +
                      std::string(kMaxJsonDepth, ']')));
  EXPECT_THAT(ParseJson("{} trailing"), StatusIs(StatusCode::kInvalidArgument));
}

TEST(JsonFieldsTest, PointersEscapeAsRfc6901Says) {
  EXPECT_EQ(Child("", "a/b~c"), "/a~1b~0c");
  EXPECT_EQ(Child("/points", size_t{3}), "/points/3");
  EXPECT_EQ(Where(""), "/");
}

TEST(JsonFieldsTest, IntegersOutOfRangeAndWrongTypes) {
  const Json v = Json::parse(R"({"n": 5, "big": 18446744073709551615,
                                 "neg": -3, "f": 1.5, "s": "x"})");
  EXPECT_THAT(GetInt(v, "n", "", 0, 4),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("/n")));
  EXPECT_THAT(GetInt(v, "big", "", 0, 100),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("at most")));
  EXPECT_THAT(GetInt(v, "neg", "", 0, 100),
              StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(GetInt(v, "f", "", 0, 100),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("integer")));
  EXPECT_THAT(GetNumber(v, "s", "/x"),
              StatusIs(StatusCode::kInvalidArgument,
                       HasSubstr("/x/s: expected a number, got string")));
  EXPECT_EQ(*GetInt(v, "n", "", 0, 5), 5);
}

std::string F32(const std::vector<float>& v) {
  std::string b(4 * v.size(), '\0');
  std::memcpy(b.data(), v.data(), b.size());
  return Base64Encode(b);
}

TEST(CloudTest, EveryEncodingDecodesToTheSamePoints) {
  WireCloud c;
  c.frame = "camera_depth";
  for (int i = 0; i < 20; ++i) {
    c.points.push_back({0.25 * i, -0.5 * i, 1.0 + i});
    c.colors.push_back({static_cast<uint8_t>(i), 2, 250});
  }
  for (CloudEncoding e : {CloudEncoding::kPoints, CloudEncoding::kXyz32,
                          CloudEncoding::kXyzRgb32}) {
    StatusOr<WireCloud> back = DecodeCloud(EncodeCloud(c, e), "/cloud");
    ASSERT_OK(back) << CloudEncodingName(e);
    EXPECT_EQ(back->frame, "camera_depth");
    EXPECT_EQ(back->points, c.points) << CloudEncodingName(e);
    if (e != CloudEncoding::kXyz32) {
      EXPECT_EQ(back->colors, c.colors);
    }
    EXPECT_EQ(back->encoding, e);
  }
  WireCloud pcd;
  pcd.pcd = "# .PCD v0.7";
  StatusOr<WireCloud> back =
      DecodeCloud(EncodeCloud(pcd, CloudEncoding::kPcd), "/cloud");
  ASSERT_OK(back);
  EXPECT_EQ(back->pcd, pcd.pcd);
  EXPECT_EQ(back->frame, "world");
}

struct BadCloud {
  const char* json;
  StatusCode code;
  const char* message;
};

TEST(CloudTest, BadCloudsNameTheField) {
  const std::string three = "[[0,0,0],[1,0,0],[0,1,0]]";
  const std::vector<BadCloud> cases = {
      {"5", StatusCode::kInvalidArgument, "/cloud: expected an object"},
      {"{}", StatusCode::kInvalidArgument, "/cloud/points: required"},
      {R"({"points": {}})", StatusCode::kInvalidArgument, "/cloud/points"},
      {R"({"points": [[0,0,0],[1,0,0],[0,1]]})", StatusCode::kInvalidArgument,
       "/cloud/points/2"},
      {R"({"points": [[0,0,0],[1,0,0,1,2,3],[0,1,0]]})",
       StatusCode::kInvalidArgument, "/cloud/points/1: has 6 values"},
      {R"({"points": [[0,0,0],[1,0,true],[0,1,0]]})",
       StatusCode::kInvalidArgument, "/cloud/points/1/2"},
      {R"({"points": [[0,0,0,1,2,3.5],[1,0,0,1,2,3],[0,1,0,1,2,3]]})",
       StatusCode::kInvalidArgument, "/cloud/points/0/5: a colour"},
      {R"({"points": [[0,0,0],[1,0,0]]})", StatusCode::kInvalidArgument,
       "2 points; at least 3"},
      {R"({"points": [[0,0,0],[1,0,0],[0,1,0]], "data": "AAAA"})",
       StatusCode::kInvalidArgument, "/cloud/data: not used"},
      {R"({"encoding": "xyz32"})", StatusCode::kInvalidArgument,
       "/cloud/data: required"},
      {R"({"encoding": "xyz32", "data": 12})", StatusCode::kInvalidArgument,
       "/cloud/data: expected a base64 string"},
      {R"({"encoding": "xyz32", "data": "AAA"})", StatusCode::kInvalidArgument,
       "/cloud/data: base64 length 3"},
      {R"({"encoding": "pcd", "data": ""})", StatusCode::kInvalidArgument,
       "/cloud/data: empty PCD"},
      {R"({"encoding": 7, "data": ""})", StatusCode::kInvalidArgument,
       "/cloud/encoding: expected a string"},
      {R"({"encoding": "ply", "data": ""})", StatusCode::kInvalidArgument,
       "unknown encoding 'ply'"},
      {R"({"frame": 3, "points": [[0,0,0],[1,0,0],[0,1,0]]})",
       StatusCode::kInvalidArgument, "/cloud/frame"},
      {R"({"colour": 1, "points": [[0,0,0],[1,0,0],[0,1,0]]})",
       StatusCode::kInvalidArgument, "/cloud/colour: unknown field"},
  };
  for (const BadCloud& c : cases) {
    SCOPED_TRACE(c.json);
    EXPECT_THAT(DecodeCloud(Json::parse(c.json), "/cloud"),
                StatusIs(c.code, HasSubstr(c.message)));
  }
  (void)three;
}

TEST(CloudTest, BinaryLimitsAndNonFinite) {
  CloudLimits limits;
  limits.max_points = 4;
  const Json five = {{"encoding", "xyz32"},
                     {"data", F32(std::vector<float>(15, 0.5f))}};
  EXPECT_THAT(DecodeCloud(five, "/cloud", limits),
              StatusIs(StatusCode::kResourceExhausted, HasSubstr("5 points")));
  std::vector<float> v = {0, 0, 0, 1, 0, 0, 0, INFINITY, 0};
  EXPECT_THAT(
      DecodeCloud(Json{{"encoding", "xyz32"}, {"data", F32(v)}}, "/cloud"),
      StatusIs(StatusCode::kInvalidArgument,
               HasSubstr("point 2 is not finite")));
  std::vector<float> rgb = {0, 0, 0, 1, 2, 3, 1, 0, 0,
                            1, 2, 3, 0, 1, 0, 1, 2, 300};
  EXPECT_THAT(
      DecodeCloud(Json{{"encoding", "xyzrgb32"}, {"data", F32(rgb)}}, "/cloud"),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("colour of point 2")));
  // JSON rows beyond the limit are refused before they are all read.
  Json rows = Json::array();
  for (int i = 0; i < 6; ++i) rows.push_back({i, 0, 0});
  EXPECT_THAT(DecodeCloud(Json{{"points", rows}}, "/cloud", limits),
              StatusIs(StatusCode::kResourceExhausted));
}

TEST(NamesTest, IdentifiersOnly) {
  EXPECT_OK(ValidateName("mug", "/name"));
  EXPECT_OK(ValidateName("coffee_mug-2.large", "/name"));
  EXPECT_OK(ValidateName(std::string(64, 'a'), "/name"));
  for (const char* bad : {"", "_mug", "mu g", "a/b", "x'; DROP TABLE views;--",
                          "tasse\xc3\xa0", "tab\tbed", "quo\"te"}) {
    SCOPED_TRACE(bad);
    EXPECT_THAT(ValidateName(bad, "/name"),
                StatusIs(StatusCode::kInvalidArgument, HasSubstr("/name")));
  }
  EXPECT_THAT(ValidateName(std::string(65, 'a'), "/name"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("at most 64")));
}

TEST(MessagesTest, PoseAndNormalValidation) {
  StatusOr<WirePose> p = ParsePose(
      Json::parse(
          R"({"position":[1,2,3],"orientation":[0,0,0.7071068,0.7071068]})"),
      "/pose");
  ASSERT_OK(p);
  EXPECT_NEAR(p->orientation[3], std::sqrt(0.5), 1e-7);
  EXPECT_THAT(
      ParsePose(
          Json::parse(R"({"position":[1,2,3],"orientation":[0,0,0,1.1]})"),
          "/pose"),
      StatusIs(StatusCode::kInvalidArgument,
               HasSubstr("/pose/orientation: not a unit quaternion")));
  EXPECT_THAT(
      ParsePose(Json::parse(R"({"position":[1,2],"orientation":[0,0,0,1]})"),
                "/pose"),
      StatusIs(StatusCode::kInvalidArgument,
               HasSubstr("/pose/position: expected 3 numbers")));
  StatusOr<std::optional<Vec3>> n =
      ParseOptionalNormal(Json::parse(R"({"n":[0,0,2]})"), "n", "");
  ASSERT_OK(n);
  EXPECT_EQ((**n)[2], 1.0);
  EXPECT_THAT(ParseOptionalNormal(Json::parse(R"({"n":[0,0,0]})"), "n", ""),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("/n")));
}

TEST(MessagesTest, RequestsRoundTripThroughJson) {
  TeachGraspRequest g;
  g.cloud.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  g.affordance = "handle";
  g.pose.position = {0.1, 0.2, 0.3};
  g.table_normal = Vec3{0, 0, 1};
  StatusOr<TeachGraspRequest> back =
      ParseTeachGraspRequest(ToJson(g, CloudEncoding::kPoints), {});
  ASSERT_OK(back);
  EXPECT_EQ(back->affordance, "handle");
  EXPECT_EQ(back->pose.position, g.pose.position);
  EXPECT_EQ(back->cloud.points, g.cloud.points);

  PlanGraspRequest plan;
  plan.cloud = g.cloud;
  plan.workspace =
      WireWorkspace{Vec3{0, 0, 0}, 0.9, Vec3{-1, -1, 0}, Vec3{1, 1, 1}};
  StatusOr<PlanGraspRequest> pback =
      ParsePlanGraspRequest(ToJson(plan, CloudEncoding::kXyz32), {});
  ASSERT_OK(pback);
  ASSERT_TRUE(pback->workspace.has_value());
  EXPECT_EQ(pback->workspace->max_reach, 0.9);
  EXPECT_EQ(*pback->workspace->box_max, (Vec3{1, 1, 1}));
}

TEST(MessagesTest, AnswersRoundTripThroughJson) {
  RecognizeResponse r;
  r.category = "mug";
  r.scores = {{"mug", 0.9, -10}, {"cup", 0.1, -12}};
  r.affordance = {"handle", true, 0.12, 7};
  r.frame = "camera";
  StatusOr<RecognizeResponse> back = ParseRecognizeResponse(ToJson(r));
  ASSERT_OK(back);
  EXPECT_EQ(ToJson(*back), ToJson(r));

  PlanGraspResponse p;
  p.found = true;
  p.grasp = GraspCandidateWire{WirePose{}, {1, 2, 3}, 4, 0.5};
  p.alternatives = {*p.grasp};
  StatusOr<PlanGraspResponse> pback = ParsePlanGraspResponse(ToJson(p));
  ASSERT_OK(pback);
  EXPECT_EQ(ToJson(*pback), ToJson(p));
}

TEST(ErrorsTest, OneTableBothWays) {
  EXPECT_EQ(HttpStatusFor(StatusCode::kInvalidArgument), 400);
  EXPECT_EQ(HttpStatusFor(StatusCode::kUnauthenticated), 401);
  EXPECT_EQ(HttpStatusFor(StatusCode::kPermissionDenied), 403);
  EXPECT_EQ(HttpStatusFor(StatusCode::kNotFound), 404);
  EXPECT_EQ(HttpStatusFor(StatusCode::kResourceExhausted), 413);
  EXPECT_EQ(HttpStatusFor(StatusCode::kInternal), 500);
  EXPECT_EQ(HttpStatusFor(StatusCode::kUnavailable), 503);
  const Status s =
      InvalidArgumentError("/cloud/points/3/1: not a finite number");
  EXPECT_EQ(
      ErrorBody(s),
      R"({"error":{"code":"INVALID_ARGUMENT","message":"/cloud/points/3/1: not a finite number"}})");
  EXPECT_EQ(StatusFromErrorBody(400, ErrorBody(s)), s);
  EXPECT_THAT(StatusFromErrorBody(502, "<html>bad gateway</html>"),
              StatusIs(StatusCode::kUnknown, HasSubstr("HTTP 502")));
  EXPECT_EQ(*ParseStatusCodeName("NOT_FOUND"), StatusCode::kNotFound);
  EXPECT_FALSE(ParseStatusCodeName("NOPE").has_value());
}

}  // namespace
}  // namespace engram::api
