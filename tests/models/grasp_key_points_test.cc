#include "models/grasp_key_points.h"

#include <gtest/gtest.h>

namespace engram::models {
namespace {

using perception::PointCloud;

PointCloud Cloud(std::vector<Eigen::Vector3d> points) {
  PointCloud cloud;
  cloud.points = std::move(points);
  cloud.width = static_cast<uint32_t>(cloud.points.size());
  return cloud;
}

TEST(CoarseKeyPointsTest, OnePointPerVoxelNearestItsMembersCentroid) {
  const PointCloud cloud = Cloud({
      {0.01, 0.01, 0.01},  // 0: voxel (0, 0, 0)
      {0.05, 0.04, 0.05},  // 1: voxel (0, 0, 0), nearest its centroid
      {0.09, 0.09, 0.09},  // 2: voxel (0, 0, 0)
      {0.15, 0.01, 0.01},  // 3: voxel (1, 0, 0), alone
      {-0.05, 0.52, 0.0},  // 4: voxel (-1, 5, 0), alone
      {0.16, 0.02, 0.02},  // 5: voxel (1, 0, 0), left out of `usable`
  });
  EXPECT_EQ(CoarseKeyPoints(cloud, {0, 1, 2, 3, 4}, 0.1),
            (std::vector<int>{4, 1, 3}));
  // A finer grid: every point its own voxel, in voxel order.
  EXPECT_EQ(CoarseKeyPoints(cloud, {0, 1, 2, 3, 4, 5}, 0.01),
            (std::vector<int>{4, 0, 1, 2, 3, 5}));
  EXPECT_TRUE(CoarseKeyPoints(cloud, {}, 0.1).empty());
}

TEST(RefinementKeyPointsTest, UntriedPointsNearTheBestAndEachTemplatesBest) {
  // Eleven points 1 cm apart along x.
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i <= 10; ++i) line.emplace_back(0.01 * i, 0.0, 0.0);
  const PointCloud cloud = Cloud(line);
  std::vector<bool> tried(cloud.size(), false);
  tried[0] = tried[5] = tried[10] = true;
  // Sorted by score: template 1 best at point 0, then at 5; template 2 best
  // at point 10.
  const std::vector<KeyPointMatch> matches = {
      {0.1, 1, 0}, {0.2, 1, 5}, {0.3, 2, 10}};
  // The best match overall, and template 2's best.
  EXPECT_EQ(RefinementKeyPoints(cloud, matches, tried, 1, 0.012),
            (std::vector<int>{1, 9}));
  // The two best overall, and template 2's best.
  EXPECT_EQ(RefinementKeyPoints(cloud, matches, tried, 2, 0.012),
            (std::vector<int>{1, 4, 6, 9}));
  // A wider radius reaches two points either side of each seed.
  EXPECT_EQ(RefinementKeyPoints(cloud, matches, tried, 1, 0.021),
            (std::vector<int>{1, 2, 8, 9}));
  // Tried points are never returned again.
  tried[1] = tried[9] = true;
  EXPECT_TRUE(RefinementKeyPoints(cloud, matches, tried, 1, 0.012).empty());
  // No radius: nothing but the seeds, which are tried.
  EXPECT_TRUE(RefinementKeyPoints(cloud, matches, tried, 3, 0.0).empty());
}

}  // namespace
}  // namespace engram::models
