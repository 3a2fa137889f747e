#include "tools/grasp_bench/ray_cast_camera.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/testing/status_matchers.h"

namespace engram::grasp_bench {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using ::engram::testing::StatusIs;

// A noise-free 20 x 10 camera.
datagen::DepthCameraParams ExactCamera() {
  datagen::DepthCameraParams c;
  c.width = 20;
  c.height = 10;
  c.fx = c.fy = 20.0;
  c.cx = 9.5;
  c.cy = 4.5;
  c.noise_coefficient = 0.0;
  c.disparity_step = 0.0;
  return c;
}

// Every pixel hits a plane facing the camera at `depth`; the left half of
// the image is surface 1 (the object), the right half surface 0.
RayHits FrontalPlane(const datagen::DepthCameraParams& c, double depth) {
  RayHits hits;
  hits.rect = {0, 0, c.width, c.height};
  const size_t n = static_cast<size_t>(c.width * c.height);
  hits.depth.assign(n, depth);
  hits.surface.assign(n, 0);
  hits.on_object.assign(n, 0);
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width / 2; ++u) {
      const size_t i = static_cast<size_t>(v * c.width + u);
      hits.surface[i] = 1;
      hits.on_object[i] = 1;
    }
  }
  return hits;
}

TEST(RayCastCameraTest, ExactHitsBackProjectToTheirDepth) {
  const auto camera = ExactCamera();
  Isometry3d X_WC = Isometry3d::Identity();
  X_WC.translation() = Vector3d(0.0, 0.0, -1.0);
  Rng rng(1);
  const perception::PointCloud cloud =
      SenseRayHits(camera, X_WC, FrontalPlane(camera, 1.5), rng, false);
  // Only the object's half, no labels.
  ASSERT_EQ(cloud.points.size(), 100u);
  EXPECT_TRUE(cloud.labels.empty());
  EXPECT_EQ(cloud.width, 100u);
  EXPECT_EQ(cloud.height, 1u);
  for (const Vector3d& p : cloud.points) {
    EXPECT_NEAR(p.z(), 0.5, 1e-12);
    EXPECT_LT(p.x(), 0.0);
  }
  // The first pixel's ray, scaled to the depth.
  EXPECT_TRUE(
      cloud.points[0].isApprox(X_WC * (CameraRay(camera, 0, 0) * 1.5), 1e-12));
}

TEST(RayCastCameraTest, WithTableLabelsEveryHit) {
  const auto camera = ExactCamera();
  Rng rng(1);
  const perception::PointCloud cloud = SenseRayHits(
      camera, Isometry3d::Identity(), FrontalPlane(camera, 1.0), rng, true);
  ASSERT_EQ(cloud.points.size(), 200u);
  ASSERT_EQ(cloud.labels.size(), 200u);
  size_t on_object = 0;
  for (uint32_t label : cloud.labels) on_object += label;
  EXPECT_EQ(on_object, 100u);
}

TEST(RayCastCameraTest, MissesAndOutOfRangeDepthsReturnNothing) {
  const auto camera = ExactCamera();
  RayHits hits = FrontalPlane(camera, 1.0);
  hits.depth[0] = -1.0;  // a miss
  hits.depth[1] = 0.1;   // nearer than min_depth
  Rng rng(1);
  const perception::PointCloud cloud =
      SenseRayHits(camera, Isometry3d::Identity(), hits, rng, false);
  EXPECT_EQ(cloud.points.size(), 98u);
}

TEST(RayCastCameraTest, ObliqueIncidenceReturnsNothing) {
  // A frontal plane is seen ever more obliquely towards the image's edge:
  // the cosine of incidence at a pixel is 1 / |CameraRay|.
  auto camera = ExactCamera();
  camera.min_incidence_cos = 0.95;
  Rng rng(1);
  const perception::PointCloud cloud = SenseRayHits(
      camera, Isometry3d::Identity(), FrontalPlane(camera, 1.0), rng, false);
  EXPECT_GT(cloud.points.size(), 0u);
  EXPECT_LT(cloud.points.size(), 100u);
  for (const Vector3d& p : cloud.points) {
    EXPECT_GE(p.normalized().z(), 0.95 - 1e-9);
  }
}

TEST(RayCastCameraTest, NoiseIsDeterministicForTheSeed) {
  datagen::DepthCameraParams camera = ExactCamera();
  camera.noise_coefficient = 1.6e-3;
  camera.disparity_step = 0.125;
  const RayHits hits = FrontalPlane(camera, 1.2);
  Rng a(7);
  Rng b(7);
  const auto first = SenseRayHits(camera, Isometry3d::Identity(), hits, a, 0);
  const auto second = SenseRayHits(camera, Isometry3d::Identity(), hits, b, 0);
  ASSERT_EQ(first.points.size(), second.points.size());
  ASSERT_FALSE(first.points.empty());
  for (size_t i = 0; i < first.points.size(); ++i) {
    EXPECT_EQ(first.points[i], second.points[i]);
    EXPECT_NEAR(first.points[i].z(), 1.2, 0.05);
  }
}

TEST(RayCastCameraTest, BadCameraIsInvalidArgument) {
  auto camera = ExactCamera();
  EXPECT_OK(ValidateRayCastCamera(camera, Isometry3d::Identity()));
  camera.fx = 0.0;
  EXPECT_THAT(ValidateRayCastCamera(camera, Isometry3d::Identity()),
              StatusIs(StatusCode::kInvalidArgument));
  camera = ExactCamera();
  Isometry3d scaled = Isometry3d::Identity();
  scaled.linear() *= 2.0;
  EXPECT_THAT(ValidateRayCastCamera(camera, scaled),
              StatusIs(StatusCode::kInvalidArgument));
}

}  // namespace
}  // namespace engram::grasp_bench
