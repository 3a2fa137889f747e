// api::ParseSceneRequestBody, the fast parse of scene bodies (long base64
// strings set aside while nlohmann parses the rest): the same request and
// the same errors, byte offsets included, as ParseJson + ParseSceneRequest.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "api/scene_messages.h"
#include "common/random.h"
#include "tests/testing/status_matchers.h"

namespace engram::api {
namespace {

using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

SceneRequest Organized(uint32_t width, uint32_t height, uint64_t seed) {
  Rng rng(seed);
  SceneRequest r;
  r.cloud.cloud.frame = "camera";
  for (uint32_t i = 0; i < width * height; ++i) {
    if (i % 7 == 3) {
      r.cloud.cloud.points.push_back({NAN, NAN, NAN});
    } else {
      r.cloud.cloud.points.push_back(
          {rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(0.5, 2)});
    }
    r.cloud.cloud.colors.push_back({static_cast<uint8_t>(i % 256), 7, 9});
  }
  r.cloud.width = width;
  r.cloud.height = height;
  r.include_indices = true;
  return r;
}

// The slow path's answer.
StatusOr<SceneRequest> Reference(const std::string& body) {
  ASSIGN_OR_RETURN(Json json, ParseJson(body));
  return ParseSceneRequest(json, CloudLimits{});
}

TEST(SceneBodyParseTest, SameCloudAsTheJsonParse) {
  for (CloudEncoding e : {CloudEncoding::kXyz32, CloudEncoding::kXyzRgb32}) {
    const std::string body = ToJson(Organized(80, 60, 4), e).dump();
    StatusOr<SceneRequest> fast = ParseSceneRequestBody(body, CloudLimits{});
    StatusOr<SceneRequest> slow = Reference(body);
    ASSERT_OK(fast);
    ASSERT_OK(slow);
    ASSERT_EQ(fast->cloud.point_count(), slow->cloud.point_count());
    EXPECT_EQ(fast->cloud.width, 80u);
    EXPECT_EQ(fast->cloud.height, 60u);
    EXPECT_TRUE(fast->include_indices);
    EXPECT_EQ(fast->cloud.cloud.frame, "camera");
    EXPECT_EQ(fast->cloud.floats_rgb, e == CloudEncoding::kXyzRgb32);
    const size_t stride = e == CloudEncoding::kXyz32 ? 12 : 24;
    for (size_t i = 0; i < slow->cloud.point_count(); ++i) {
      float f[6];
      std::memcpy(f, fast->cloud.floats.data() + i * stride, stride);
      const auto& p = slow->cloud.cloud.points[i];
      EXPECT_EQ(fast->cloud.PointIsFinite(i), slow->cloud.PointIsFinite(i));
      if (slow->cloud.PointIsFinite(i)) {
        ASSERT_EQ(f[0], static_cast<float>(p[0])) << i;
        ASSERT_EQ(f[2], static_cast<float>(p[2])) << i;
      }
      if (stride == 24) {
        ASSERT_EQ(f[3], slow->cloud.cloud.colors[i][0]) << i;
      }
    }
  }
}

TEST(SceneBodyParseTest, ViewpointRoundTripsAndBadOnesNameTheField) {
  SceneRequest r = Organized(8, 6, 3);
  r.viewpoint = Vec3{0.1, -0.6, 0.8};
  r.table_normal = Vec3{0, 0, 1};
  StatusOr<SceneRequest> back =
      ParseSceneRequestBody(ToJson(r, CloudEncoding::kXyz32).dump(), {});
  ASSERT_OK(back);
  ASSERT_TRUE(back->viewpoint.has_value());
  EXPECT_EQ(*back->viewpoint, *r.viewpoint);
  StatusOr<Json> j = ParseJson(ToJson(r, CloudEncoding::kXyz32).dump());
  ASSERT_OK(j);
  for (const Json& bad :
       {Json::array({1, 2}), Json("up"), Json::array({0, "x", 1})}) {
    (*j)["viewpoint"] = bad;
    EXPECT_THAT(ParseSceneRequestBody(j->dump(), CloudLimits{}),
                StatusIs(StatusCode::kInvalidArgument, HasSubstr("/viewpoint")))
        << bad.dump();
  }
}

TEST(SceneBodyParseTest, ErrorsAreThoseOfTheJsonParse) {
  const std::string body =
      ToJson(Organized(80, 60, 5), CloudEncoding::kXyz32).dump();
  // Truncated bodies, cut inside and after the long string.
  for (size_t cut : {body.size() - 2, body.size() / 2, size_t{30}}) {
    const std::string bad = body.substr(0, cut);
    StatusOr<SceneRequest> fast = ParseSceneRequestBody(bad, CloudLimits{});
    StatusOr<SceneRequest> slow = Reference(bad);
    ASSERT_FALSE(fast.ok());
    EXPECT_EQ(fast.status().ToString(), slow.status().ToString());
    EXPECT_THAT(fast.status().message(), HasSubstr("invalid JSON at byte"));
  }
  // A bad character inside the base64 (the lifted string) is the decoder's
  // error, naming the field.
  std::string bad_char = body;
  bad_char[body.find("\"data\"") + 20] = '!';
  EXPECT_THAT(ParseSceneRequestBody(bad_char, CloudLimits{}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("/cloud/data")));
  // A wrong layout names the field.
  StatusOr<Json> j = ParseJson(body);
  ASSERT_OK(j);
  (*j)["cloud"]["width"] = 81;
  EXPECT_THAT(
      ParseSceneRequestBody(j->dump(), CloudLimits{}),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("/cloud/width")));
}

TEST(SceneBodyParseTest, LongKeysEscapesAndLookalikeMarkersStayCorrect) {
  const std::string body =
      ToJson(Organized(80, 60, 6), CloudEncoding::kXyz32).dump();
  StatusOr<Json> j = ParseJson(body);
  ASSERT_OK(j);
  // A long unknown key: the same "unknown field" error either way.
  Json long_key = *j;
  long_key[std::string(5000, 'k')] = 1;
  StatusOr<SceneRequest> fast =
      ParseSceneRequestBody(long_key.dump(), CloudLimits{});
  StatusOr<SceneRequest> slow = Reference(long_key.dump());
  ASSERT_FALSE(fast.ok());
  EXPECT_EQ(fast.status().ToString(), slow.status().ToString());
  // A frame spelled with an escape that decodes to the placeholder marker:
  // never mistaken for a lifted string.
  Json lookalike = *j;
  lookalike["cloud"]["frame"] = "x";
  std::string text = lookalike.dump();
  const std::string frame = "\"frame\":\"x\"";
  ASSERT_NE(text.find(frame), std::string::npos);
  text.replace(text.find(frame), frame.size(),
               "\"frame\":\"engram\\u003alifted-string:0\"");
  fast = ParseSceneRequestBody(text, CloudLimits{});
  slow = Reference(text);
  ASSERT_OK(slow);
  ASSERT_OK(fast);
  EXPECT_EQ(fast->cloud.cloud.frame, "engram:lifted-string:0");
  EXPECT_EQ(fast->cloud.point_count(), slow->cloud.point_count());
  // A long string with escapes is parsed by nlohmann as is.
  Json escaped = *j;
  escaped["cloud"]["frame"] = std::string(5000, '"');
  fast = ParseSceneRequestBody(escaped.dump(), CloudLimits{});
  slow = Reference(escaped.dump());
  ASSERT_FALSE(fast.ok());
  EXPECT_EQ(fast.status().ToString(), slow.status().ToString());
}

}  // namespace
}  // namespace engram::api
