#include "perception/cloud_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>

#include "common/random.h"
#include "tests/testing/hostile_pcd.h"
#include "tests/testing/status_matchers.h"

namespace engram::perception {
namespace {

using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

class CloudIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/engram_cloud_io_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::string cmd = "rm -rf '" + dir_ + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
  }
  std::string Write(const std::string& name, const std::string& bytes) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  std::string dir_;
};

PointCloud SampleCloud(size_t n, bool colors, bool labels) {
  Rng rng(9);
  PointCloud c;
  for (size_t i = 0; i < n; ++i) {
    c.points.emplace_back(static_cast<float>(rng.Uniform(-1, 1)),
                          static_cast<float>(rng.Uniform(-1, 1)),
                          static_cast<float>(rng.Uniform(0, 2)));
    if (colors) {
      c.colors.push_back({static_cast<uint8_t>(i % 256),
                          static_cast<uint8_t>((3 * i) % 256),
                          static_cast<uint8_t>((7 * i) % 256)});
    }
    if (labels) c.labels.push_back(static_cast<uint32_t>(i % 40));
  }
  c.width = static_cast<uint32_t>(n);
  return c;
}

TEST_F(CloudIoTest, RoundTripsEveryPcdEncoding) {
  for (PcdEncoding e : {PcdEncoding::kAscii, PcdEncoding::kBinary,
                        PcdEncoding::kBinaryCompressed}) {
    const PointCloud cloud = SampleCloud(500, true, true);
    auto bytes = EncodePcd(cloud, e);
    ASSERT_OK(bytes);
    auto back = ParsePcd(*bytes);
    ASSERT_OK(back);
    ASSERT_EQ(back->cloud.size(), cloud.size());
    EXPECT_EQ(back->cloud.points, cloud.points) << static_cast<int>(e);
    EXPECT_EQ(back->cloud.colors, cloud.colors);
    EXPECT_EQ(back->cloud.labels, cloud.labels);
    EXPECT_EQ(back->non_finite, 0u);
  }
}

TEST_F(CloudIoTest, ReadsFilesAndKeepsOrganizedLayoutWhenAsked) {
  PointCloud cloud = SampleCloud(12, false, false);
  cloud.width = 4;
  cloud.height = 3;
  cloud.points[5] = Point(NAN, NAN, NAN);
  const std::string path = dir_ + "/organized.pcd";
  ASSERT_OK(WritePcdFile(path, cloud, PcdEncoding::kBinary));
  auto dropped = ReadPointCloudFile(path);
  ASSERT_OK(dropped);
  EXPECT_EQ(dropped->cloud.size(), 11u);
  EXPECT_EQ(dropped->non_finite, 1u);
  EXPECT_FALSE(dropped->cloud.is_organized());
  CloudReadOptions keep;
  keep.keep_non_finite = true;
  auto kept = ReadPointCloudFile(path, keep);
  ASSERT_OK(kept);
  EXPECT_EQ(kept->cloud.size(), 12u);
  EXPECT_TRUE(kept->cloud.is_organized());
  EXPECT_EQ(kept->cloud.width, 4u);
  EXPECT_EQ(kept->non_finite, 1u);
}

TEST_F(CloudIoTest, ReadsWashingtonTextLayout) {
  const float rgb = PackRgb({10, 20, 30});
  char line[128];
  std::snprintf(line, sizeof line, "0.1 0.2 0.7 %.9g 311 250\n",
                static_cast<double>(rgb));
  const std::string path =
      Write("apple_1_1_1.txt", std::string(line) + "0.2 0.3 0.8 " +
                                   std::to_string(rgb) +
                                   " 312 250\nnan nan nan 0 1 1\n");
  auto r = ReadPointCloudFile(path);
  ASSERT_OK(r);
  EXPECT_EQ(r->cloud.size(), 2u);
  EXPECT_EQ(r->non_finite, 1u);
  ASSERT_TRUE(r->cloud.has_colors());
  EXPECT_EQ(r->cloud.colors[0], (Rgb{10, 20, 30}));
  EXPECT_THAT(ReadPointCloudFile(Write("bad.txt", "0.1 0.2 zebra\n")),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("line 1")));
}

TEST_F(CloudIoTest, ReadsAsciiPly) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nproperty uchar red\n"
      "property uchar green\nproperty uchar blue\nend_header\n"
      "0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n";
  auto r = ReadPointCloudFile(Write("tri.ply", ply));
  ASSERT_OK(r);
  ASSERT_EQ(r->cloud.size(), 3u);
  EXPECT_EQ(r->cloud.points[1], Point(1, 0, 0));
  ASSERT_TRUE(r->cloud.has_colors());
  EXPECT_EQ(r->cloud.colors[2], (Rgb{0, 0, 255}));
  EXPECT_THAT(ReadPointCloudFile(Write("bad.ply", "ply\nformat nonsense\n")),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("bad.ply")));
}

// Found by fuzzing (fuzz/corpus/ply_fuzz/crash-*): PCL's PLY reader
// asserts, aborting the process, on vertex colours without red before green
// and blue (its colour callback writes outside the point), and reads a
// vertex without x, y, z into points of no bytes.
TEST_F(CloudIoTest, PlyHeaderPclWouldAbortOnIsAnError) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\n";
  const std::string no_red =
      head +
      "property uchar green\nproperty uchar blue\nend_header\n1 2 3 4 5\n";
  EXPECT_THAT(ReadPointCloudFile(Write("no_red.ply", no_red)),
              StatusIs(StatusCode::kInvalidArgument,
                       HasSubstr("red, green, blue, in that order")));
  const std::string reordered =
      head +
      "property uchar blue\nproperty uchar red\nproperty uchar green\n"
      "end_header\n1 2 3 4 5 6\n";
  EXPECT_THAT(ReadPointCloudFile(Write("bgr.ply", reordered)),
              StatusIs(StatusCode::kInvalidArgument));
  const std::string no_z =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nend_header\n1 2\n";
  EXPECT_THAT(ReadPointCloudFile(Write("no_z.ply", no_z)),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("no vertex z")));
}

TEST_F(CloudIoTest, MissingFileIsNotFoundNamingThePath) {
  EXPECT_THAT(ReadPointCloudFile(dir_ + "/nope.pcd"),
              StatusIs(StatusCode::kNotFound, HasSubstr("nope.pcd")));
  EXPECT_THAT(ReadPointCloudFile(dir_ + "/nope.ply"),
              StatusIs(StatusCode::kNotFound, HasSubstr("nope.ply")));
}

TEST_F(CloudIoTest, HeaderThatLiesAboutItsSizeIsAnError) {
  const PointCloud cloud = SampleCloud(100, false, false);
  for (PcdEncoding e : {PcdEncoding::kAscii, PcdEncoding::kBinary,
                        PcdEncoding::kBinaryCompressed}) {
    std::string bytes = *EncodePcd(cloud, e);
    // Claim a billion points.
    for (const char* key : {"WIDTH 100", "POINTS 100"}) {
      const size_t at = bytes.find(key);
      ASSERT_NE(at, std::string::npos);
      bytes.replace(
          at, std::strlen(key),
          std::string(key).substr(0, std::strlen(key) - 3) + "1000000000");
    }
    auto r = ParsePcd(bytes);
    EXPECT_FALSE(r.ok()) << static_cast<int>(e);
    EXPECT_TRUE(r.status().code() == StatusCode::kInvalidArgument ||
                r.status().code() == StatusCode::kResourceExhausted)
        << r.status().ToString();
  }
}

TEST_F(CloudIoTest, EveryTruncationIsAnErrorOrFewerPointsNeverACrash) {
  const PointCloud cloud = SampleCloud(60, true, false);
  for (PcdEncoding e : {PcdEncoding::kAscii, PcdEncoding::kBinary,
                        PcdEncoding::kBinaryCompressed}) {
    const std::string bytes = *EncodePcd(cloud, e);
    for (size_t cut = 0; cut < bytes.size(); cut += 7) {
      auto r = ParsePcd(std::string_view(bytes).substr(0, cut));
      if (r.ok()) {
        EXPECT_LE(r->cloud.size(), cloud.size());
      } else {
        EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument)
            << r.status().ToString();
      }
    }
  }
}

TEST_F(CloudIoTest, RandomByteFlipsNeverCrash) {
  const PointCloud cloud = SampleCloud(80, true, true);
  Rng rng(3);
  for (PcdEncoding e : {PcdEncoding::kAscii, PcdEncoding::kBinary,
                        PcdEncoding::kBinaryCompressed}) {
    const std::string good = *EncodePcd(cloud, e);
    for (int trial = 0; trial < 300; ++trial) {
      std::string bad = good;
      for (int k = 0; k < 3; ++k) {
        bad[rng.Below(bad.size())] = static_cast<char>(rng.Below(256));
      }
      auto r = ParsePcd(bad);  // must simply return
      if (r.ok()) {
        EXPECT_LE(r->cloud.size(), 100000u);
      }
    }
  }
}

TEST_F(CloudIoTest, GarbageAndMissingFieldsAreInvalidArgument) {
  EXPECT_THAT(ParsePcd("hello world"), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(ParsePcd(""), StatusIs(StatusCode::kInvalidArgument));
  const std::string no_xyz =
      "VERSION 0.7\nFIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
      "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  EXPECT_THAT(ParsePcd(no_xyz),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("x, y and z")));
  const std::string bad_size =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nCOUNT 1 1 1\n"
      "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  EXPECT_THAT(ParsePcd(bad_size),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("SIZE")));
}

TEST_F(CloudIoTest, PointLimitIsResourceExhausted) {
  CloudReadOptions small;
  small.max_points = 10;
  const std::string bytes = *EncodePcd(SampleCloud(50, false, false));
  EXPECT_THAT(ParsePcd(bytes, small),
              StatusIs(StatusCode::kResourceExhausted, HasSubstr("limit")));
}

// A 3 KB binary_compressed file declaring 200 fields for 500,000 points
// asked the decoder for 400 MB; with 1,000 fields, 2 GB.
TEST_F(CloudIoTest, SmallCompressedPcdDeclaringHugeBodyIsRefusedUnread) {
  const std::string lying =
      ::engram::testing::CompressedPcdDeclaring(200, 500'000, 800);
  ASSERT_LT(lying.size(), 3500u);
  EXPECT_THAT(ParsePcd(lying),
              StatusIs(StatusCode::kInvalidArgument,
                       HasSubstr("cannot hold 400000000 bytes")));
  const std::string huge =
      ::engram::testing::CompressedPcdDeclaring(1000, 500'000, 800);
  EXPECT_THAT(ParsePcd(huge),
              StatusIs(StatusCode::kResourceExhausted,
                       HasSubstr("500000 points of 4000 bytes")));
  // Within the expansion LZF allows, the declared size still has a limit.
  CloudReadOptions bounded;
  bounded.max_decoded_bytes = 32 << 20;
  const std::string within =
      ::engram::testing::CompressedPcdDeclaring(200, 50'000, 500'000);
  EXPECT_THAT(ParsePcd(within, bounded),
              StatusIs(StatusCode::kResourceExhausted,
                       HasSubstr("more than the limit of 33554432 bytes")));
}

// Found by fuzzing (fuzz/corpus/pcd_fuzz/oom-*): PCL's header reader reads
// on past DATA while lines look like header lines ("COLUMNS" is its old
// name of FIELDS), so a body holding a header made PCL size the body read
// from a header never checked, and allocate what the body's first bytes
// said (1.4 GB from a 6 KB request; 542 MB from this one).
TEST_F(CloudIoTest, HeaderInsideTheBodyCannotSizeTheRead) {
  // A padding field: a layout PCL's reader reads.
  std::string pcd =
      "VERSION 0.7\nFIELDS x y z _\nSIZE 4 4 4 1\nTYPE F F F U\n"
      "COUNT 1 1 1 4\nWIDTH 16\nHEIGHT 1\nPOINTS 16\nDATA binary\n";
  std::string body =
      "COLUMNS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1000\n"
      "HEIGHT 1\nPOINTS 1000\nDATA binary_compressed\n";
  body.resize(16 * 16, ' ');
  pcd += body;
  // The body is 16 points of 16 bytes, whatever its bytes spell.
  StatusOr<CloudReadResult> read = ParsePcd(pcd);
  ASSERT_OK(read);
  EXPECT_EQ(read->cloud.size(), 16u);
}

TEST(RgbTest, PackRoundTrips) {
  for (Rgb c : {Rgb{0, 0, 0}, Rgb{255, 255, 255}, Rgb{1, 128, 77}}) {
    EXPECT_EQ(UnpackRgb(PackRgb(c)), c);
  }
}

}  // namespace
}  // namespace engram::perception
