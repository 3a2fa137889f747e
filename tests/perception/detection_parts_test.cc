// Detection on rendered scenes that need no shared data: a handle cut off
// from its bottle by the band of missing depth along an occluding edge joins
// the bottle (DetectionParams::part_gap), what the gap rule must not join
// stays apart, and a cloud in a robot's base frame is detected as in the
// sensor's frame when the viewpoint is given.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/random.h"
#include "perception/detection.h"
#include "tests/testing/status_matchers.h"
#include "tools/datagen/depth_camera.h"
#include "tools/datagen/mesh.h"
#include "tools/datagen/ray_caster.h"

namespace engram::perception {
namespace {

constexpr uint32_t kTable = 1;

struct Part {
  Eigen::Vector3d dims;  // box sides
  Eigen::Vector3d base;  // centre of its bottom face, table frame
  uint32_t id;
};

// Renders boxes on a 1 m x 1 m table from 0.8 m away, `elevation_deg` above
// the table, looking along +y; noise and quantisation off, so that the only
// missing depth is what occlusion hides. `labels` holds each pixel's mesh id.
PointCloud Render(const std::vector<Part>& parts, double elevation_deg = 50.0,
                  Eigen::Isometry3d* X_TC_out = nullptr) {
  auto caster = datagen::RayCaster::Create();
  EXPECT_OK(caster);
  EXPECT_OK((*caster)->AddMesh(
      datagen::Transformed(
          datagen::BoxMesh({1.0, 1.0, 0.03}),
          Eigen::Isometry3d(Eigen::Translation3d(0, 0, -0.03))),
      kTable));
  for (const Part& p : parts) {
    EXPECT_OK((*caster)->AddMesh(
        datagen::Transformed(datagen::BoxMesh(p.dims),
                             Eigen::Isometry3d(Eigen::Translation3d(p.base))),
        p.id));
  }
  EXPECT_OK((*caster)->Commit());
  datagen::DepthCameraParams camera;
  camera.noise_coefficient = 0.0;
  camera.disparity_step = 0.0;
  const double elevation = elevation_deg * M_PI / 180.0, distance = 0.8;
  const Eigen::Isometry3d X_TC =
      datagen::LookAt(Eigen::Vector3d(0, -distance * std::cos(elevation),
                                      distance * std::sin(elevation)),
                      Eigen::Vector3d(0, 0, 0.1));
  if (X_TC_out != nullptr) *X_TC_out = X_TC;
  Rng rng(1);
  const datagen::DepthFrame frame =
      datagen::RenderDepth(**caster, X_TC, camera, rng);
  PointCloud cloud = datagen::ToOrganizedCloud(frame, camera);
  cloud.labels.resize(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    cloud.labels[i] =
        frame.mesh_id[i] == datagen::DepthFrame::kNoMesh ? 0 : frame.mesh_id[i];
  }
  return cloud;
}

// The detected object holding most pixels of mesh `id`, or -1.
int ObjectOf(const SceneDetection& d, const PointCloud& cloud, uint32_t id) {
  int best = -1;
  size_t most = 0;
  for (size_t k = 0; k < d.objects.size(); ++k) {
    const size_t n = static_cast<size_t>(std::count_if(
        d.objects[k].indices.begin(), d.objects[k].indices.end(),
        [&](int i) { return cloud.labels[static_cast<size_t>(i)] == id; }));
    if (n > most) {
      most = n;
      best = static_cast<int>(k);
    }
  }
  return best;
}

// A bottle: a body with a neck at its front; the handle floats behind the
// neck, 2.5 cm from it and from the body's top face, wider than the neck
// (seen on both sides of it) and no higher. Nothing connects it in the
// image: more than cluster_distance lies between it and either surface.
std::vector<Part> Bottle() {
  return {{{0.10, 0.08, 0.16}, {0, 0, 0}, 10},
          {{0.03, 0.03, 0.07}, {0, -0.025, 0.16}, 11},
          {{0.07, 0.02, 0.04}, {0, 0.025, 0.185}, 12}};
}

TEST(DetectionPartsTest, HandleAcrossADepthGapJoinsItsBottle) {
  const PointCloud cloud = Render(Bottle());
  StatusOr<SceneDetection> d = DetectObjects(cloud);
  ASSERT_OK(d);
  const int body = ObjectOf(*d, cloud, 10);
  ASSERT_GE(body, 0);
  EXPECT_EQ(ObjectOf(*d, cloud, 11), body) << "the neck";
  EXPECT_EQ(ObjectOf(*d, cloud, 12), body) << "the handle";
  EXPECT_EQ(d->objects.size(), 1u);

  // The rule is what joins it: without it the handle is an object.
  DetectionParams no_gap;
  no_gap.part_gap = 0.0;
  StatusOr<SceneDetection> apart = DetectObjects(cloud, no_gap);
  ASSERT_OK(apart);
  ASSERT_GE(ObjectOf(*apart, cloud, 12), 0);
  EXPECT_NE(ObjectOf(*apart, cloud, 12), ObjectOf(*apart, cloud, 10));
}

TEST(DetectionPartsTest, WhatRisesAboveTheNearerObjectStaysApart) {
  // A board standing 2.5 cm behind a box, seen from steeply above: the box
  // hides the board's lower half, so the board does not seem to stand on
  // the table, and what is seen of it lies within the box's volume, near
  // it. But it rises above the box: an occluded object, not a part.
  const std::vector<Part> parts = {{{0.12, 0.08, 0.14}, {0, 0, 0}, 10},
                                   {{0.08, 0.01, 0.155}, {0, 0.07, 0}, 20}};
  const PointCloud cloud = Render(parts, 70.0);
  StatusOr<SceneDetection> d = DetectObjects(cloud);
  ASSERT_OK(d);
  const int front = ObjectOf(*d, cloud, 10), back = ObjectOf(*d, cloud, 20);
  ASSERT_GE(front, 0);
  ASSERT_GE(back, 0);
  EXPECT_NE(front, back);
}

TEST(DetectionPartsTest, FarAwayPartsStayApart) {
  // The same handle 8 cm behind the neck is beyond part_gap (5 cm at 1 m,
  // 4 cm at this range): an object of its own.
  std::vector<Part> parts = Bottle();
  parts[2].base.y() = 0.08;
  const PointCloud cloud = Render(parts);
  StatusOr<SceneDetection> d = DetectObjects(cloud);
  ASSERT_OK(d);
  ASSERT_GE(ObjectOf(*d, cloud, 12), 0);
  EXPECT_NE(ObjectOf(*d, cloud, 12), ObjectOf(*d, cloud, 10));
}

// The cloud moved into frame T (the table's: a robot's base frame), as a
// robot that transforms its clouds sends it.
PointCloud InFrame(const PointCloud& cloud_C, const Eigen::Isometry3d& X_TC) {
  PointCloud cloud_T = cloud_C;
  for (Point& p : cloud_T.points) p = X_TC * p;
  return cloud_T;
}

TEST(DetectionFramesTest, BaseFrameCloudWithViewpointMatchesSensorFrame) {
  Eigen::Isometry3d X_TC;
  std::vector<Part> parts = Bottle();
  parts.push_back({{0.06, 0.06, 0.12}, {0.2, 0.05, 0}, 20});
  const PointCloud cloud_C = Render(parts, 50.0, &X_TC);
  StatusOr<SceneDetection> in_C = DetectObjects(cloud_C);
  ASSERT_OK(in_C);
  ASSERT_EQ(in_C->objects.size(), 2u);

  const PointCloud cloud_T = InFrame(cloud_C, X_TC);
  DetectionParams params;
  params.viewpoint = X_TC.translation();
  params.up = Eigen::Vector3d::UnitZ();
  StatusOr<SceneDetection> in_T = DetectObjects(cloud_T, params);
  ASSERT_OK(in_T);
  ASSERT_EQ(in_T->objects.size(), in_C->objects.size());
  for (size_t k = 0; k < in_C->objects.size(); ++k) {
    const DetectedObject& a = in_C->objects[k];
    const DetectedObject& b = in_T->objects[k];
    EXPECT_EQ(a.indices, b.indices) << "object " << k;
    EXPECT_LT((X_TC * a.box.center() - b.box.center()).norm(), 1e-3);
    EXPECT_LT((X_TC * a.centroid - b.centroid).norm(), 1e-6);
    ASSERT_EQ(a.points.size(), b.points.size());
    EXPECT_LT((X_TC * a.points.points[0] - b.points.points[0]).norm(), 1e-6);
    EXPECT_NEAR(a.box.dimensions.z(), b.box.dimensions.z(), 1e-3);
  }
  // Without the viewpoint, ranges and what faces the sensor are judged from
  // T's origin: the objects are lost.
  DetectionParams up_only;
  up_only.up = Eigen::Vector3d::UnitZ();
  StatusOr<SceneDetection> blind = DetectObjects(cloud_T, up_only);
  if (blind.ok()) {
    EXPECT_LT(blind->objects.size(), in_C->objects.size());
  }
  // The table, in T: the plane z = 0, its frame on it.
  EXPECT_GT(in_T->table.normal.z(), 0.999);
  EXPECT_NEAR(in_T->table.Height(Eigen::Vector3d(0.1, -0.1, 0.0)), 0.0, 3e-3);
  EXPECT_NEAR(in_T->table.pose.translation().z(), 0.0, 3e-3);

  // The same for the points alone (unorganized, the voxel path).
  PointCloud loose_C = DropNonFinite(cloud_C);
  PointCloud loose_T = DropNonFinite(cloud_T);
  StatusOr<SceneDetection> loose_in_C = DetectObjects(loose_C);
  StatusOr<SceneDetection> loose_in_T = DetectObjects(loose_T, params);
  ASSERT_OK(loose_in_C);
  ASSERT_OK(loose_in_T);
  ASSERT_EQ(loose_in_T->objects.size(), loose_in_C->objects.size());
  EXPECT_EQ(loose_in_T->objects[0].indices, loose_in_C->objects[0].indices);
}

TEST(DetectionFramesTest, NonFiniteViewpointIsRejected) {
  DetectionParams p;
  p.viewpoint = Eigen::Vector3d(0, std::nan(""), 0);
  const Status s = ValidateDetectionParams(p);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("viewpoint"), std::string::npos);
}

TEST(DetectionPartsTest, NegativePartGapIsRejected) {
  DetectionParams p;
  p.part_gap = -0.01;
  const Status s = ValidateDetectionParams(p);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("part_gap"), std::string::npos);
}

}  // namespace
}  // namespace engram::perception
