// The two stock PCL segmentation pipelines engram's detection is measured
// against (docs/design.md section 7), run the same way on the same
// scenes: both start from the points above the table found by
// FindPointsAboveTable, so that they differ from engram only in how they
// cluster.
//   - Euclidean clusters (pcl::EuclideanClusterExtraction, 1 cm): merges
//     objects that touch.
//   - Supervoxels plus LCCP (pcl::SupervoxelClustering then
//     pcl::LCCPSegmentation, with the parameters of PCL's LCCP example):
//     splits objects at concave edges.
// Thread-safe (no shared state).
#ifndef ENGRAM_PERCEPTION_SCENE_BASELINES_H_
#define ENGRAM_PERCEPTION_SCENE_BASELINES_H_

#include <vector>

#include "common/status.h"
#include "perception/detection.h"
#include "perception/point_cloud.h"

namespace engram::perception {

struct EuclideanBaselineParams {
  double tolerance = 0.01;  // metres
  int min_points = 100;     // as DetectionParams::min_object_points
};

/// Segments (index lists into `scene`, largest first) from Euclidean
/// clustering of the points above the table. Errors as
/// FindPointsAboveTable.
StatusOr<std::vector<std::vector<int>>> EuclideanClusterSegments(
    const PointCloud& scene, const EuclideanBaselineParams& params = {},
    const DetectionParams& table_params = {});

struct LccpBaselineParams {
  // Supervoxels (PCL's example_lccp_segmentation defaults).
  double voxel_resolution = 0.0075;
  double seed_resolution = 0.03;
  double color_importance = 0.0;
  double spatial_importance = 1.0;
  double normal_importance = 4.0;
  // LCCP.
  double concavity_tolerance_deg = 10.0;
  double smoothness_threshold = 0.1;
  bool extended_convexity = false;
  bool sanity_criterion = false;
  int min_points = 100;  // segments with fewer points are dropped
};

/// Segments from supervoxels + LCCP on the points above the table. Errors as
/// FindPointsAboveTable.
StatusOr<std::vector<std::vector<int>>> LccpSegments(
    const PointCloud& scene, const LccpBaselineParams& params = {},
    const DetectionParams& table_params = {});

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_SCENE_BASELINES_H_
