// Scene nodes: pixel blocks of an organized cloud and voxels of an
// unorganized one, with normals towards the sensor, on synthetic planes.
#include "perception/detection_nodes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace engram::perception::detection {
namespace {

// A pinhole view (focal 500 px) of the plane z = depth: an organized cloud
// of width x height pixels.
PointCloud FrontalPlane(int width, int height, double depth) {
  PointCloud cloud;
  cloud.width = static_cast<uint32_t>(width);
  cloud.height = static_cast<uint32_t>(height);
  const double f = 500.0, cx = 0.5 * (width - 1), cy = 0.5 * (height - 1);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      cloud.points.emplace_back((u - cx) / f * depth, (v - cy) / f * depth,
                                depth);
    }
  }
  return cloud;
}

TEST(DetectionNodesTest, OrganizedBlocksAverageTheirPixels) {
  const PointCloud cloud = FrontalPlane(64, 48, 1.0);
  DetectionParams params;  // cell_size 2
  size_t valid = 0;
  const NodeSet set = OrganizedNodes(cloud, params, &valid);
  EXPECT_TRUE(set.organized);
  EXPECT_EQ(valid, cloud.size());
  EXPECT_EQ(set.grid_width, 32);
  EXPECT_EQ(set.grid_height, 24);
  ASSERT_EQ(set.nodes.size(), 32u * 24u);
  // Node (u, v) = (3, 5) is the mean of pixels x 6..7, y 10..11.
  const Node& n = set.nodes[5 * 32 + 3];
  EXPECT_EQ(n.count, 4);
  const Eigen::Vector3d mean =
      0.25 * (cloud.points[10 * 64 + 6] + cloud.points[10 * 64 + 7] +
              cloud.points[11 * 64 + 6] + cloud.points[11 * 64 + 7]);
  EXPECT_LT((n.p - mean).norm(), 1e-12);
  EXPECT_NEAR(n.range, mean.norm(), 1e-12);
  // Every node of the plane has the normal facing the sensor: -z.
  for (const Node& node : set.nodes) {
    ASSERT_TRUE(node.has_normal());
    EXPECT_GT(node.n.dot(Eigen::Vector3d(0, 0, -1)), std::cos(1e-6));
  }
}

TEST(DetectionNodesTest, OrganizedBlocksSkipInvalidPixelsAndBackground) {
  PointCloud cloud = FrontalPlane(8, 8, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Block (0, 0): every pixel missing.
  for (int i : {0, 1, 8, 9}) cloud.points[static_cast<size_t>(i)].x() = nan;
  // Block (1, 0): one pixel 10 % farther, behind a depth edge.
  cloud.points[3] *= 1.1;
  // Block (2, 0): one pixel nearer than min_range.
  cloud.points[4] *= 0.1;
  DetectionParams params;
  size_t valid = 0;
  const NodeSet set = OrganizedNodes(cloud, params, &valid);
  EXPECT_EQ(valid, cloud.size() - 5);
  EXPECT_EQ(set.nodes[0].count, 0);
  EXPECT_FALSE(set.nodes[0].has_normal());
  // The far pixel counts as valid but is no part of its block's surface.
  EXPECT_EQ(set.nodes[1].count, 3);
  EXPECT_NEAR(set.nodes[1].p.z(), 1.0, 1e-12);
  EXPECT_EQ(set.nodes[2].count, 3);
}

TEST(DetectionNodesTest, InRangeKeepsFinitePointsBetweenTheLimits) {
  DetectionParams params;
  params.min_range = 0.5;
  params.max_range = 2.0;
  double r = 0.0;
  EXPECT_TRUE(InRange(Point(0, 0.6, 0.8), params, &r));
  EXPECT_DOUBLE_EQ(r, 1.0);
  EXPECT_FALSE(InRange(Point(0, 0, 0.4), params, &r));
  EXPECT_FALSE(InRange(Point(0, 0, 2.5), params, &r));
  EXPECT_FALSE(InRange(Point(std::numeric_limits<double>::infinity(), 0, 1),
                       params, &r));
}

TEST(DetectionNodesTest, VoxelNodesOfATiltedPlaneFaceTheSensor) {
  // A 20 cm square tilted 30 degrees about x, 1 m ahead, sampled every
  // 2 mm: voxels of 5 mm, normals from a 15 mm neighbourhood.
  const double tilt = 30.0 * M_PI / 180.0;
  const Eigen::Vector3d along_x(1, 0, 0);
  const Eigen::Vector3d along_y(0, std::cos(tilt), std::sin(tilt));
  const Eigen::Vector3d normal = along_x.cross(along_y);  // unit
  PointCloud cloud;
  for (int i = -50; i < 50; ++i) {
    for (int j = -50; j < 50; ++j) {
      cloud.points.push_back(Eigen::Vector3d(0, 0, 1) + 0.002 * i * along_x +
                             0.002 * j * along_y);
    }
  }
  cloud.width = static_cast<uint32_t>(cloud.points.size());
  DetectionParams params;
  size_t valid = 0;
  const NodeSet set = ComputeNodes(cloud, params, &valid);
  EXPECT_FALSE(set.organized);
  EXPECT_EQ(valid, cloud.size());
  ASSERT_EQ(set.node_of_point.size(), cloud.size());
  int total = 0;
  for (const Node& n : set.nodes) total += n.count;
  EXPECT_EQ(static_cast<size_t>(total), cloud.size());
  // Each point lies in its node's voxel.
  for (size_t i = 0; i < cloud.size(); i += 97) {
    const int k = set.node_of_point[i];
    ASSERT_GE(k, 0);
    const Eigen::Vector3d d =
        set.nodes[static_cast<size_t>(k)].p - cloud.points[i];
    EXPECT_LT(d.cwiseAbs().maxCoeff(), params.voxel_size);
  }
  for (const Node& n : set.nodes) {
    ASSERT_TRUE(n.has_normal());
    EXPECT_LT(n.n.dot(n.p), 0.0) << "towards the sensor";
    EXPECT_GT(std::abs(n.n.dot(normal)), std::cos(2.0 * M_PI / 180.0));
  }
}

TEST(DetectionNodesTest, NeighbourhoodFindsNodesWithinTheRadiusNearestFirst) {
  std::vector<Node> nodes(5);
  for (int i = 0; i < 5; ++i) {
    nodes[static_cast<size_t>(i)].p = Eigen::Vector3d(0.01 * (4 - i), 0, 1);
  }
  const NodeNeighbourhood tree(nodes);
  std::vector<int> found;
  // From x = 0.031: nodes at 0.03 (1), 0.04 (0), 0.02 (2) within 15 mm.
  EXPECT_EQ(tree.RadiusSearch(Eigen::Vector3d(0.031, 0, 1), 0.015, &found), 3);
  EXPECT_EQ(found, (std::vector<int>{1, 0, 2}));
  EXPECT_EQ(tree.RadiusSearch(Eigen::Vector3d(1, 1, 1), 0.015, &found), 0);
}

}  // namespace
}  // namespace engram::perception::detection
