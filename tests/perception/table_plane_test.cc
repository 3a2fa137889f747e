// The table plane: found on rendered tables with boxes, by the organized
// path (region growing over the node grid) and the voxel path (RANSAC), and
// the hull that bounds where objects may be.
#include "perception/table_plane.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "perception/detection_nodes.h"
#include "tests/perception/rendered_table_scene.h"
#include "tests/testing/status_matchers.h"

namespace engram::perception::detection {
namespace {

using testing::RenderTableScene;
using testing::TableBox;
using testing::TableScene;

constexpr double kDegree = M_PI / 180.0;

std::vector<TableBox> TwoBoxes() {
  return {{{0.08, 0.06, 0.12}, {-0.12, 0.0, 0.0}, 10},
          {{0.10, 0.10, 0.05}, {0.12, 0.05, 0.0}, 11}};
}

// The angle between two unit vectors, degrees.
double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, a.dot(b))) / kDegree;
}

void ExpectTableOf(const TableScene& scene, const TablePlane& table) {
  // The normal within half a degree of the table's, pointing up.
  EXPECT_LT(AngleDeg(table.normal, scene.TableNormal_C()), 0.5);
  // The plane through the table top, within a millimetre.
  for (const Eigen::Vector3d& p_T :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.3, 0.3, 0)}) {
    EXPECT_NEAR(table.Height(scene.InCamera(p_T)), 0.0, 1e-3);
  }
  // The box tops stand at their heights above it.
  EXPECT_NEAR(table.Height(scene.InCamera({-0.12, 0.0, 0.12})), 0.12, 2e-3);
  // The frame: z along the normal, origin on the plane.
  EXPECT_LT((table.pose.linear().col(2) - table.normal).norm(), 1e-9);
  EXPECT_NEAR(table.Height(table.pose.translation()), 0.0, 1e-9);
  EXPECT_EQ(table.inliers, 0u) << "counted by detection, not here";
  // The hull: the table's middle is inside, a point 2 m away is not.
  ASSERT_GE(table.hull.size(), 3u);
  const Eigen::Isometry3d X_TS = table.pose.inverse();
  const Eigen::Vector3d middle = X_TS * scene.InCamera({0, 0.1, 0});
  EXPECT_TRUE(InsideHull(table.hull, middle.head<2>(), 0.0));
  const Eigen::Vector3d far = X_TS * scene.InCamera({2.0, 0.1, 0});
  EXPECT_FALSE(InsideHull(table.hull, far.head<2>(), 0.02));
}

TEST(TablePlaneTest, OrganizedCloudFindsTheTableUnderTheBoxes) {
  const TableScene scene = RenderTableScene(TwoBoxes());
  DetectionParams params;
  size_t valid = 0;
  const NodeSet set = OrganizedNodes(scene.cloud, params, &valid);
  StatusOr<TableFit> fit = FindTable(set, params);
  ASSERT_OK(fit);
  ExpectTableOf(scene, fit->table);
  // The table surface: nodes near the plane; no box top is on it.
  ASSERT_EQ(fit->on_table.size(), set.nodes.size());
  int on = 0, box_top_on = 0;
  for (size_t i = 0; i < set.nodes.size(); ++i) {
    if (!fit->on_table[i]) continue;
    ++on;
    EXPECT_LT(std::abs(fit->table.Height(set.nodes[i].p)), 0.01);
    if (fit->table.Height(set.nodes[i].p) > 0.04) ++box_top_on;
  }
  EXPECT_GT(on, params.min_table_nodes);
  EXPECT_EQ(box_top_on, 0);
}

TEST(TablePlaneTest, UnorganizedCloudFindsTheTableByRansac) {
  const TableScene scene = RenderTableScene(TwoBoxes(), 65.0);
  const PointCloud cloud = testing::Unorganized(scene.cloud);
  DetectionParams params;
  size_t valid = 0;
  const NodeSet set = VoxelNodes(cloud, params, &valid);
  StatusOr<TableFit> fit = FindTable(set, params);
  ASSERT_OK(fit);
  ExpectTableOf(scene, fit->table);
}

TEST(TablePlaneTest, UpDirectionKeepsOnlyPlanesFacingUp) {
  // With up known, the table is the largest plane within
  // max_table_tilt_deg of it.
  const TableScene scene = RenderTableScene(TwoBoxes());
  DetectionParams params;
  params.up = scene.TableNormal_C();
  size_t valid = 0;
  const NodeSet set = OrganizedNodes(scene.cloud, params, &valid);
  StatusOr<TableFit> fit = FindTable(set, params);
  ASSERT_OK(fit);
  EXPECT_LT(AngleDeg(fit->table.normal, scene.TableNormal_C()), 0.5);
  // An up direction no plane of the scene faces: no table.
  params.up = scene.X_TC.linear().transpose() * Eigen::Vector3d::UnitX();
  EXPECT_EQ(FindTable(set, params).status().code(), StatusCode::kNotFound);
}

TEST(TablePlaneTest, TooSmallAPlaneIsNoTable) {
  const TableScene scene = RenderTableScene(TwoBoxes());
  DetectionParams params;
  params.min_table_nodes = 1000000;
  size_t valid = 0;
  const NodeSet set = OrganizedNodes(scene.cloud, params, &valid);
  EXPECT_EQ(FindTable(set, params).status().code(), StatusCode::kNotFound);
}

TEST(TablePlaneTest, PlaneToleranceGrowsWithTheDepthNoise) {
  DetectionParams params;
  EXPECT_DOUBLE_EQ(PlaneTolerance(params, 0.5), params.plane_distance);
  EXPECT_DOUBLE_EQ(PlaneTolerance(params, 1.0), params.plane_distance);
  EXPECT_NEAR(PlaneTolerance(params, 2.0),
              params.plane_distance * DepthNoise(2.0) / DepthNoise(1.0), 1e-15);
  EXPECT_GT(PlaneTolerance(params, 2.0), 2.0 * params.plane_distance);
}

TEST(TablePlaneTest, ConvexHullIsCounterClockwiseWithoutInnerPoints) {
  std::vector<Eigen::Vector2d> pts = {{0, 0},     {1, 0},     {1, 1}, {0, 1},
                                      {0.5, 0.5}, {0.2, 0.7}, {1, 0}};
  const std::vector<Eigen::Vector2d> hull = ConvexHull(pts);
  ASSERT_EQ(hull.size(), 4u);
  EXPECT_EQ(hull[0], Eigen::Vector2d(0, 0));
  EXPECT_EQ(hull[1], Eigen::Vector2d(1, 0));
  EXPECT_EQ(hull[2], Eigen::Vector2d(1, 1));
  EXPECT_EQ(hull[3], Eigen::Vector2d(0, 1));
  EXPECT_TRUE(InsideHull(hull, {0.5, 0.5}, 0.0));
  EXPECT_FALSE(InsideHull(hull, {1.05, 0.5}, 0.0));
  EXPECT_TRUE(InsideHull(hull, {1.05, 0.5}, 0.1)) << "within the margin";
  EXPECT_FALSE(InsideHull({{0, 0}, {1, 0}}, {0.5, 0}, 1.0)) << "no polygon";
}

}  // namespace
}  // namespace engram::perception::detection
