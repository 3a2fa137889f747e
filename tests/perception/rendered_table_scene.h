// Rendered test scenes for the detection stages: boxes on a 1 m x 1 m table,
// seen by a noiseless Kinect-class depth camera, with each pixel's mesh id
// as its label (kTableLabel for the table, 0 for no return). No shared data
// needed.
//
// Test-only helper; each call builds its own ray caster, so it is
// thread-safe.
#ifndef ENGRAM_TESTS_PERCEPTION_RENDERED_TABLE_SCENE_H_
#define ENGRAM_TESTS_PERCEPTION_RENDERED_TABLE_SCENE_H_

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <vector>

#include "common/random.h"
#include "perception/point_cloud.h"
#include "tests/testing/status_matchers.h"
#include "tools/datagen/depth_camera.h"
#include "tools/datagen/mesh.h"
#include "tools/datagen/ray_caster.h"

namespace engram::perception::testing {

inline constexpr uint32_t kTableLabel = 1;

/// A box standing on the table.
struct TableBox {
  Eigen::Vector3d dims;  // sides, metres
  Eigen::Vector3d base;  // centre of its bottom face, table frame T
  uint32_t id;           // its pixels' label, > kTableLabel
};

/// An organized cloud in the camera frame C and where the camera was.
struct TableScene {
  PointCloud cloud;
  Eigen::Isometry3d X_TC = Eigen::Isometry3d::Identity();

  /// The table's upward normal in the camera frame.
  Eigen::Vector3d TableNormal_C() const {
    return X_TC.linear().transpose() * Eigen::Vector3d::UnitZ();
  }
  /// A point of the table frame in the camera frame.
  Eigen::Vector3d InCamera(const Eigen::Vector3d& p_T) const {
    return X_TC.inverse() * p_T;
  }
};

/// Renders `boxes` on a table whose top is the plane z = 0 of T, from 0.8 m
/// away, `elevation_deg` above the table, looking along +y at (0, 0, 0.1).
inline TableScene RenderTableScene(const std::vector<TableBox>& boxes,
                                   double elevation_deg = 50.0) {
  TableScene scene;
  auto caster = datagen::RayCaster::Create();
  EXPECT_OK(caster);
  if (!caster.ok()) return scene;
  EXPECT_OK((*caster)->AddMesh(
      datagen::Transformed(
          datagen::BoxMesh({1.0, 1.0, 0.03}),
          Eigen::Isometry3d(Eigen::Translation3d(0, 0, -0.03))),
      kTableLabel));
  for (const TableBox& b : boxes) {
    EXPECT_OK((*caster)->AddMesh(
        datagen::Transformed(datagen::BoxMesh(b.dims),
                             Eigen::Isometry3d(Eigen::Translation3d(b.base))),
        b.id));
  }
  EXPECT_OK((*caster)->Commit());
  datagen::DepthCameraParams camera;
  camera.noise_coefficient = 0.0;
  camera.disparity_step = 0.0;
  const double elevation = elevation_deg * M_PI / 180.0, distance = 0.8;
  scene.X_TC =
      datagen::LookAt(Eigen::Vector3d(0, -distance * std::cos(elevation),
                                      distance * std::sin(elevation)),
                      Eigen::Vector3d(0, 0, 0.1));
  Rng rng(1);
  const datagen::DepthFrame frame =
      datagen::RenderDepth(**caster, scene.X_TC, camera, rng);
  scene.cloud = datagen::ToOrganizedCloud(frame, camera);
  scene.cloud.labels.resize(scene.cloud.size());
  for (size_t i = 0; i < scene.cloud.size(); ++i) {
    scene.cloud.labels[i] =
        frame.mesh_id[i] == datagen::DepthFrame::kNoMesh ? 0 : frame.mesh_id[i];
  }
  return scene;
}

/// The finite points of `cloud` as an unorganized cloud (labels kept).
inline PointCloud Unorganized(const PointCloud& cloud) {
  PointCloud out;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!IsFinite(cloud.points[i])) continue;
    out.points.push_back(cloud.points[i]);
    if (cloud.has_labels()) out.labels.push_back(cloud.labels[i]);
  }
  out.width = static_cast<uint32_t>(out.points.size());
  out.height = 1;
  return out;
}

}  // namespace engram::perception::testing

#endif  // ENGRAM_TESTS_PERCEPTION_RENDERED_TABLE_SCENE_H_
