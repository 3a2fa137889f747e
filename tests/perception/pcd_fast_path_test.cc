// ParsePcd reads the common binary layouts itself (perception/cloud_io.h):
// on every such layout its answer must equal PCL's reader's, field by field,
// and every malformed body must still be an error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "common/random.h"
#include "perception/cloud_io.h"
#include "tests/testing/status_matchers.h"

namespace engram::perception {
namespace {

using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

// An organized cloud with NaN holes, colours and labels as asked.
PointCloud Organized(uint32_t width, uint32_t height, bool colors, bool labels,
                     uint64_t seed) {
  Rng rng(seed);
  PointCloud c;
  for (uint32_t i = 0; i < width * height; ++i) {
    if (rng.Uniform() < 0.1) {
      c.points.emplace_back(NAN, NAN, NAN);
    } else {
      c.points.emplace_back(static_cast<float>(rng.Uniform(-1, 1)),
                            static_cast<float>(rng.Uniform(-1, 1)),
                            static_cast<float>(rng.Uniform(0.5, 3)));
    }
    if (colors) {
      c.colors.push_back({static_cast<uint8_t>(rng.Uniform(0, 255)),
                          static_cast<uint8_t>(rng.Uniform(0, 255)),
                          static_cast<uint8_t>(rng.Uniform(0, 255))});
    }
    if (labels) c.labels.push_back(static_cast<uint32_t>(rng.Uniform(0, 60)));
  }
  c.width = width;
  c.height = height;
  return c;
}

// Points equal, NaN equal to NaN.
void ExpectSameCloud(const CloudReadResult& a, const CloudReadResult& b) {
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  for (size_t i = 0; i < a.cloud.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const double x = a.cloud.points[i][k], y = b.cloud.points[i][k];
      if (std::isnan(x) || std::isnan(y)) {
        ASSERT_TRUE(std::isnan(x) && std::isnan(y)) << "point " << i;
      } else {
        ASSERT_EQ(x, y) << "point " << i;
      }
    }
  }
  EXPECT_EQ(a.cloud.colors, b.cloud.colors);
  EXPECT_EQ(a.cloud.labels, b.cloud.labels);
  EXPECT_EQ(a.cloud.width, b.cloud.width);
  EXPECT_EQ(a.cloud.height, b.cloud.height);
  EXPECT_EQ(a.non_finite, b.non_finite);
}

TEST(PcdFastPathTest, EqualsPclsReaderOnEveryCommonLayout) {
  for (PcdEncoding e : {PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    for (bool colors : {false, true}) {
      for (bool labels : {false, true}) {
        for (bool keep : {false, true}) {
          const PointCloud cloud = Organized(40, 30, colors, labels, 7);
          auto bytes = EncodePcd(cloud, e);
          ASSERT_OK(bytes);
          CloudReadOptions fast, pcl;
          fast.keep_non_finite = pcl.keep_non_finite = keep;
          pcl.use_pcl_reader = true;
          auto a = ParsePcd(*bytes, fast);
          auto b = ParsePcd(*bytes, pcl);
          ASSERT_OK(a);
          ASSERT_OK(b);
          SCOPED_TRACE(static_cast<int>(e) * 100 + colors * 10 + labels);
          ExpectSameCloud(*a, *b);
          EXPECT_GT(a->non_finite, 0u);
          EXPECT_EQ(a->cloud.height, keep ? 30u : 1u);
        }
      }
    }
  }
}

// A hand-written header with other field types: uint8 separate colours, an
// int16 label, a float64 intensity and a uint32 packed rgb.
std::string MixedPcd(size_t n, std::vector<char>* body_out) {
  const size_t step = 4 * 3 + 1 + 8 + 2 + 4;
  std::vector<char> aos(n * step);
  Rng rng(3);
  for (size_t i = 0; i < n; ++i) {
    char* p = aos.data() + i * step;
    const float xyz[3] = {static_cast<float>(rng.Uniform(-1, 1)),
                          static_cast<float>(rng.Uniform(-1, 1)),
                          static_cast<float>(rng.Uniform(0, 2))};
    std::memcpy(p, xyz, 12);
    p[12] = static_cast<char>(i % 200);
    const double intensity = rng.Uniform();
    std::memcpy(p + 13, &intensity, 8);
    const int16_t label = static_cast<int16_t>(i % 9);
    std::memcpy(p + 21, &label, 2);
    const uint32_t rgb = static_cast<uint32_t>(i * 2654435761u) & 0xffffff;
    std::memcpy(p + 23, &rgb, 4);
  }
  *body_out = aos;
  return "VERSION 0.7\nFIELDS x y z flag intensity label rgb\n"
         "SIZE 4 4 4 1 8 2 4\nTYPE F F F U F I U\nCOUNT 1 1 1 1 1 1 1\n"
         "WIDTH " +
         std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         std::to_string(n) + "\nDATA binary\n";
}

TEST(PcdFastPathTest, MixedFieldTypesEqualPclsReader) {
  std::vector<char> body;
  const std::string header = MixedPcd(300, &body);
  const std::string bytes = header + std::string(body.begin(), body.end());
  CloudReadOptions pcl;
  pcl.use_pcl_reader = true;
  auto a = ParsePcd(bytes);
  auto b = ParsePcd(bytes, pcl);
  ASSERT_OK(a);
  ASSERT_OK(b);
  ExpectSameCloud(*a, *b);
  ASSERT_EQ(a->cloud.labels.size(), 300u);
  EXPECT_EQ(a->cloud.labels[10], 1u);
  ASSERT_EQ(a->cloud.colors.size(), 300u);
}

TEST(PcdFastPathTest, MultiValueFieldsGoThroughPcl) {
  // COUNT 3 is not a common layout: PCL's reader reads it, x y z still come.
  const std::string header =
      "VERSION 0.7\nFIELDS x y z extra\nSIZE 4 4 4 4\nTYPE F F F F\n"
      "COUNT 1 1 1 3\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n";
  std::string body(2 * 24, '\0');
  const float v[12] = {1, 2, 3, 9, 9, 9, 4, 5, 6, 9, 9, 9};
  std::memcpy(body.data(), v, sizeof v);
  auto a = ParsePcd(header + body);
  ASSERT_OK(a);
  ASSERT_EQ(a->cloud.size(), 2u);
  EXPECT_EQ(a->cloud.points[1], Point(4, 5, 6));
}

TEST(PcdFastPathTest, CorruptCompressedBodyIsAnError) {
  const PointCloud cloud = Organized(20, 10, true, false, 5);
  auto bytes = EncodePcd(cloud, PcdEncoding::kBinaryCompressed);
  ASSERT_OK(bytes);
  const size_t data = bytes->find("DATA binary_compressed\n") + 23;
  // Garbage in the LZF stream (the sizes stay right).
  std::string corrupt = *bytes;
  for (size_t i = data + 8; i < corrupt.size(); i += 3) corrupt[i] = '\xff';
  EXPECT_THAT(ParsePcd(corrupt), StatusIs(StatusCode::kInvalidArgument));
  // Truncated.
  EXPECT_THAT(ParsePcd(bytes->substr(0, bytes->size() - 10)),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("truncated")));
  // A binary body short by one byte.
  auto binary = EncodePcd(cloud, PcdEncoding::kBinary);
  ASSERT_OK(binary);
  EXPECT_THAT(ParsePcd(binary->substr(0, binary->size() - 1)),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("truncated")));
}

}  // namespace
}  // namespace engram::perception
