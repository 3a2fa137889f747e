#include "storage/cloud_blob.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/random.h"
#include "tests/testing/status_matchers.h"
#include "tools/synthetic_shapes.h"

namespace engram::storage {
namespace {

using ::engram::testing::StatusIs;

perception::PointCloud ColouredMug(int n, uint64_t seed) {
  Rng rng(seed);
  perception::PointCloud cloud = synthetic::SampleMug(0.04, 0.1, n, rng);
  for (size_t i = 0; i < cloud.size(); ++i) {
    cloud.colors.push_back({static_cast<uint8_t>(i % 256),
                            static_cast<uint8_t>((7 * i) % 256), 200});
  }
  return cloud;
}

TEST(CloudBlobTest, RoundTripKeepsFloat32PointsAndColours) {
  const perception::PointCloud cloud = ColouredMug(1500, 3);
  StatusOr<std::string> blob_or = EncodeCloudBlob(cloud);
  ASSERT_OK(blob_or);
  const std::string& blob = *blob_or;
  // Compression pays: well under the 15 bytes per point of the raw payload.
  EXPECT_LT(blob.size(), cloud.size() * 15);
  StatusOr<perception::PointCloud> back = DecodeCloudBlob(blob);
  ASSERT_OK(back);
  ASSERT_EQ(back->size(), cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(back->points[i][k],
                static_cast<double>(static_cast<float>(cloud.points[i][k])));
    }
    EXPECT_EQ(back->colors[i], cloud.colors[i]);
  }
  EXPECT_EQ(*CloudBlobPointCount(blob), cloud.size());
}

TEST(CloudBlobTest, NonFinitePointIsRefused) {
  perception::PointCloud cloud = ColouredMug(10, 1);
  cloud.colors.clear();
  cloud.points[4].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(EncodeCloudBlob(cloud), StatusIs(StatusCode::kInvalidArgument));
}

TEST(CloudBlobTest, CorruptOrTruncatedBlobIsDataLoss) {
  const perception::PointCloud cloud = ColouredMug(200, 2);
  StatusOr<std::string> blob_or = EncodeCloudBlob(cloud);
  ASSERT_OK(blob_or);
  const std::string& blob = *blob_or;
  EXPECT_THAT(DecodeCloudBlob(blob.substr(0, blob.size() / 2)),
              StatusIs(StatusCode::kDataLoss));
  EXPECT_THAT(DecodeCloudBlob("EGC1"), StatusIs(StatusCode::kDataLoss));
  std::string wrong_magic = blob;
  wrong_magic[0] = 'X';
  EXPECT_THAT(DecodeCloudBlob(wrong_magic), StatusIs(StatusCode::kDataLoss));
  std::string flipped = blob;
  flipped[flipped.size() - 3] =
      static_cast<char>(flipped[flipped.size() - 3] ^ 0x5a);
  EXPECT_THAT(DecodeCloudBlob(flipped), StatusIs(StatusCode::kDataLoss));
  std::string lying_count = blob;
  lying_count[8] = static_cast<char>(lying_count[8] + 1);
  EXPECT_THAT(DecodeCloudBlob(lying_count), StatusIs(StatusCode::kDataLoss));
}

// Found by fuzzing (fuzz/corpus/stored_blob_fuzz/oom-*): a corrupt 20-byte
// blob whose header declared 2^26 coloured points made the decoder allocate
// its 1 GB payload before inflating anything.
TEST(CloudBlobTest, CorruptHeaderDeclaringAHugePayloadAllocatesNothing) {
  std::string blob = "EGC1";
  for (uint32_t v : {1u, 1u << 26, (1u << 26) * 15}) {
    for (int i = 0; i < 4; ++i) blob.push_back(static_cast<char>(v >> (8 * i)));
  }
  blob += std::string("\x78\x9c\x03\x00", 4);
  EXPECT_THAT(DecodeCloudBlob(blob),
              StatusIs(StatusCode::kDataLoss,
                       ::testing::HasSubstr("4 compressed bytes cannot hold")));
  EXPECT_THAT(CloudBlobPointCount(blob), StatusIs(StatusCode::kDataLoss));
}

TEST(CloudBlobTest, FloatBlobRoundTripAndBadSize) {
  const std::vector<float> values = {0.0f, 1.5f, -2.25f, 3e-8f};
  StatusOr<std::vector<float>> back = DecodeFloatBlob(EncodeFloatBlob(values));
  ASSERT_OK(back);
  EXPECT_EQ(*back, values);
  EXPECT_THAT(DecodeFloatBlob("abc"), StatusIs(StatusCode::kDataLoss));
}

}  // namespace
}  // namespace engram::storage
