// The xyz32 / xyzrgb32 byte layout (api/float_cloud_codec.h): hand-written
// little-endian bytes decode to the floats they spell on any host, encoding
// writes exactly those bytes, every float32 bit pattern survives a round
// trip, a byte count that is not a whole number of points is refused naming
// the field, and the request decoders (api::DecodeCloud, the scene parser)
// read the same bytes the same way.
#include "api/float_cloud_codec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "api/base64.h"
#include "api/cloud.h"
#include "api/scene_messages.h"
#include "common/random.h"
#include "tests/testing/status_matchers.h"

namespace engram::api {
namespace {

using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

// Little-endian IEEE 754 binary32, written out byte by byte:
//   1.0f = 0x3f800000, -2.5f = 0xc0200000, 0.5f = 0x3f000000,
//   255.0f = 0x437f0000, 128.0f = 0x43000000, 0.0f = 0x00000000.
std::string Bytes(std::initializer_list<unsigned char> b) {
  std::string s;
  for (unsigned char c : b) s.push_back(static_cast<char>(c));
  return s;
}

const std::string kOne = Bytes({0x00, 0x00, 0x80, 0x3f});
const std::string kMinusTwoAndHalf = Bytes({0x00, 0x00, 0x20, 0xc0});
const std::string kHalf = Bytes({0x00, 0x00, 0x00, 0x3f});
const std::string k255 = Bytes({0x00, 0x00, 0x7f, 0x43});
const std::string k128 = Bytes({0x00, 0x00, 0x00, 0x43});
const std::string kZero = Bytes({0x00, 0x00, 0x00, 0x00});

uint32_t Bits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

float FromBits(uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

TEST(FloatCloudCodecTest, HandWrittenLittleEndianBytesDecodeToTheirFloats) {
  EXPECT_EQ(LoadFloat32Le(kOne.data()), 1.0f);
  EXPECT_EQ(LoadFloat32Le(kMinusTwoAndHalf.data()), -2.5f);
  EXPECT_EQ(LoadFloat32Le(k255.data()), 255.0f);

  // Two xyz32 points: (1, -2.5, 0.5) and (0.5, 0, 1).
  const std::string xyz =
      kOne + kMinusTwoAndHalf + kHalf + kHalf + kZero + kOne;
  StatusOr<size_t> n =
      FloatCloudPointCount(xyz.size(), FloatCloudLayout::kXyz, "/cloud/data");
  ASSERT_OK(n);
  EXPECT_EQ(*n, 2u);
  EXPECT_EQ(ReadFloatXyz(xyz, FloatCloudLayout::kXyz, 0),
            (std::array<float, 3>{1.0f, -2.5f, 0.5f}));
  EXPECT_EQ(ReadFloatXyz(xyz, FloatCloudLayout::kXyz, 1),
            (std::array<float, 3>{0.5f, 0.0f, 1.0f}));

  // One xyzrgb32 point: (0.5, 1, -2.5) coloured (255, 0, 128).
  const std::string rgb = kHalf + kOne + kMinusTwoAndHalf + k255 + kZero + k128;
  n = FloatCloudPointCount(rgb.size(), FloatCloudLayout::kXyzRgb, "/x");
  ASSERT_OK(n);
  EXPECT_EQ(*n, 1u);
  EXPECT_EQ(ReadFloatXyz(rgb, FloatCloudLayout::kXyzRgb, 0),
            (std::array<float, 3>{0.5f, 1.0f, -2.5f}));
  EXPECT_EQ(ReadFloatRgb(rgb, 0), (std::array<float, 3>{255.0f, 0.0f, 128.0f}));
}

TEST(FloatCloudCodecTest, EncodingWritesLittleEndianBytes) {
  std::string out;
  AppendFloatPoint(out, FloatCloudLayout::kXyz, {1.0f, -2.5f, 0.5f},
                   {255.0f, 255.0f, 255.0f});  // no colour in xyz32
  EXPECT_EQ(out, kOne + kMinusTwoAndHalf + kHalf);
  AppendFloatPoint(out, FloatCloudLayout::kXyzRgb, {0.5f, 1.0f, -2.5f},
                   {255.0f, 0.0f, 128.0f});
  EXPECT_EQ(out, kOne + kMinusTwoAndHalf + kHalf + kHalf + kOne +
                     kMinusTwoAndHalf + k255 + kZero + k128);
  char four[4];
  StoreFloat32Le(-2.5f, four);
  EXPECT_EQ(std::string(four, 4), kMinusTwoAndHalf);
}

TEST(FloatCloudCodecTest, EveryBitPatternRoundTrips) {
  // Signed zeros, the smallest subnormal, infinities, a quiet and a
  // signalling NaN with payloads, then random patterns.
  std::vector<uint32_t> patterns = {0x00000000u, 0x80000000u, 0x00000001u,
                                    0x7f800000u, 0xff800000u, 0x7fc00123u,
                                    0x7f800001u, 0x3f800000u, 0xc0200000u};
  Rng rng(7);
  for (int i = 0; i < 600; ++i) {
    patterns.push_back(static_cast<uint32_t>(rng.Next() >> 32));
  }
  for (FloatCloudLayout layout :
       {FloatCloudLayout::kXyz, FloatCloudLayout::kXyzRgb}) {
    std::string bytes;
    const size_t points = patterns.size() / 6;
    for (size_t i = 0; i < points; ++i) {
      const uint32_t* p = &patterns[6 * i];
      AppendFloatPoint(bytes, layout,
                       {FromBits(p[0]), FromBits(p[1]), FromBits(p[2])},
                       {FromBits(p[3]), FromBits(p[4]), FromBits(p[5])});
    }
    ASSERT_EQ(bytes.size(), points * FloatPointBytes(layout));
    for (size_t i = 0; i < points; ++i) {
      const uint32_t* p = &patterns[6 * i];
      const std::array<float, 3> xyz = ReadFloatXyz(bytes, layout, i);
      for (size_t k = 0; k < 3; ++k) EXPECT_EQ(Bits(xyz[k]), p[k]);
      if (layout == FloatCloudLayout::kXyzRgb) {
        const std::array<float, 3> rgb = ReadFloatRgb(bytes, i);
        for (size_t k = 0; k < 3; ++k) EXPECT_EQ(Bits(rgb[k]), p[3 + k]);
      }
    }
  }
}

TEST(FloatCloudCodecTest, ByteCountsThatAreNotWholePointsNameTheField) {
  EXPECT_THAT(
      FloatCloudPointCount(13, FloatCloudLayout::kXyz, "/cloud/data"),
      StatusIs(StatusCode::kInvalidArgument,
               HasSubstr("/cloud/data: 13 bytes is not a whole number of "
                         "12-byte points")));
  // 36 bytes is three xyz32 points but one and a half xyzrgb32 points.
  StatusOr<size_t> three =
      FloatCloudPointCount(36, FloatCloudLayout::kXyz, "/cloud/data");
  ASSERT_OK(three);
  EXPECT_EQ(*three, 3u);
  EXPECT_THAT(
      FloatCloudPointCount(36, FloatCloudLayout::kXyzRgb, "/cloud/data"),
      StatusIs(StatusCode::kInvalidArgument,
               HasSubstr("/cloud/data: 36 bytes is not a whole number of "
                         "24-byte points")));
  EXPECT_THAT(FloatCloudPointCount(16, FloatCloudLayout::kXyzRgb, "/a/b"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("/a/b")));
  StatusOr<size_t> empty =
      FloatCloudPointCount(0, FloatCloudLayout::kXyzRgb, "/cloud/data");
  ASSERT_OK(empty);
  EXPECT_EQ(*empty, 0u);
}

TEST(FloatCloudCodecTest, RequestDecodersReadTheSameLittleEndianBytes) {
  // Three xyz32 points: (1, -2.5, 0.5), (0.5, 0, 1), (0, 0, 0).
  const std::string xyz = kOne + kMinusTwoAndHalf + kHalf + kHalf + kZero +
                          kOne + kZero + kZero + kZero;
  const std::vector<std::array<double, 3>> expected = {
      {1.0, -2.5, 0.5}, {0.5, 0.0, 1.0}, {0.0, 0.0, 0.0}};
  StatusOr<WireCloud> cloud = DecodeCloud(
      Json{{"encoding", "xyz32"}, {"data", Base64Encode(xyz)}}, "/cloud");
  ASSERT_OK(cloud);
  EXPECT_EQ(cloud->points, expected);
  EXPECT_EQ(EncodeCloud(*cloud, CloudEncoding::kXyz32).at("data"),
            Base64Encode(xyz));
  EXPECT_THAT(
      DecodeCloud(Json{{"encoding", "xyzrgb32"}, {"data", Base64Encode(xyz)}},
                  "/cloud"),
      StatusIs(StatusCode::kInvalidArgument,
               HasSubstr("/cloud/data: 36 bytes is not a whole number of "
                         "24-byte points")));

  // The scene parser, with the bytes kept as they came (the fast path) and
  // decoded into points; an organized 3x1 cloud may hold NaN.
  const std::string nan = Bytes({0x00, 0x00, 0xc0, 0x7f});
  const std::string organized = xyz.substr(0, 24) + nan + nan + nan;
  const std::string body = Json{{"cloud",
                                 {{"encoding", "xyz32"},
                                  {"width", 3},
                                  {"height", 1},
                                  {"data", Base64Encode(organized)}}}}
                               .dump();
  StatusOr<SceneRequest> fast = ParseSceneRequestBody(body, CloudLimits{});
  ASSERT_OK(fast);
  ASSERT_EQ(fast->cloud.point_count(), 3u);
  EXPECT_TRUE(fast->cloud.PointIsFinite(0));
  EXPECT_TRUE(fast->cloud.PointIsFinite(1));
  EXPECT_FALSE(fast->cloud.PointIsFinite(2));
  EXPECT_EQ(ReadFloatXyz(fast->cloud.floats, FloatCloudLayout::kXyz, 1),
            (std::array<float, 3>{0.5f, 0.0f, 1.0f}));
  StatusOr<SceneRequest> slow =
      ParseSceneRequest(Json::parse(body), CloudLimits{});
  ASSERT_OK(slow);
  ASSERT_EQ(slow->cloud.cloud.points.size(), 3u);
  EXPECT_EQ(slow->cloud.cloud.points[0], expected[0]);
  EXPECT_EQ(slow->cloud.cloud.points[1], expected[1]);
  EXPECT_TRUE(std::isnan(slow->cloud.cloud.points[2][0]));
  EXPECT_EQ(ToJson(*slow, CloudEncoding::kXyz32).at("cloud").at("data"),
            Base64Encode(organized));
}

}  // namespace
}  // namespace engram::api
