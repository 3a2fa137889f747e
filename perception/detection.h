// Scene detection: the table plane and the objects standing on it.
//
// A robot sends what its RGB-D camera sees; this finds the supporting plane
// (the table) and segments the points above it, inside its convex hull, into
// object candidates. DetectObjects runs the pipeline, one stage per header:
//   1. nodes (perception/detection_nodes.h): finite points within a range,
//      grouped into nodes (cell_size x cell_size pixel blocks of an organized
//      cloud, or voxels of an unorganized one), each with a surface normal;
//   2. table (perception/table_plane.h): organized clouds grow planar regions
//      over the node grid (the idea of PCL's OrganizedMultiPlaneSegmentation);
//      unorganized ones run RANSAC on the voxel nodes. The largest plane (or,
//      when the sensor pose is given, the largest one facing up) is refined
//      by least squares;
//   3. segments: the nodes above the plane and inside its hull, linked by
//      distance (perception/segment_graph.h), are refined by region growing
//      on smoothness (normal angle) and colour into patches, and patches are
//      merged again across convex or smooth boundaries (a concave crease,
//      where two objects touch, keeps them apart; the idea of LCCP, applied
//      to patches of the same cluster only; perception/patch_segmentation.h).
//      Small fragments join their largest neighbour
//      (perception/fragment_absorption.h), and parts that do not stand on
//      the table join what holds them (perception/part_linking.h);
//   4. each object: its point indices into the input cloud, its points, an
//      upright oriented box and the table normal.
// docs/scenes.md explains each default and gives the measured figures.
//
// Pure functions of their input; thread-safe.
#ifndef ENGRAM_PERCEPTION_DETECTION_H_
#define ENGRAM_PERCEPTION_DETECTION_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "common/status.h"
#include "perception/detection_params.h"
#include "perception/oriented_box.h"
#include "perception/point_cloud.h"
#include "perception/table_plane.h"

namespace engram::perception {

struct DetectedObject {
  /// Indices of the object's points in the input cloud, ascending.
  std::vector<int> indices;
  /// Those points (with their colours when the input has them).
  PointCloud points;
  /// Upright box: z = the table normal (see ComputeUprightBox), in the
  /// cloud's frame.
  OrientedBox box;
  /// Mean position of the points.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};

/// CPU seconds of the calling thread per stage of one DetectObjects call
/// (for the benchmarks; not part of the answer).
struct DetectionTimings {
  double filter = 0.0;    // nodes and normals
  double plane = 0.0;     // table plane, inliers, hull
  double clusters = 0.0;  // objects above the table, clusters, refinement
  double objects = 0.0;   // indices, points and boxes of the objects
};

struct SceneDetection {
  TablePlane table;
  /// Largest first (ties by smallest first index).
  std::vector<DetectedObject> objects;
  /// Finite points within range.
  size_t valid_points = 0;
  DetectionTimings timings;
};

/// Finds the table and the objects on it in `scene`, which is in the sensor
/// frame (the sensor at the origin) unless params.viewpoint says where the
/// sensor was; the answer is in the scene's frame. Organized clouds (width x
/// height, with their non-finite points kept) take the organized path, others
/// the voxel path. Errors: InvalidArgument for bad params or colours/labels not
/// parallel to the points; NotFound when no plane with min_table_nodes nodes
/// is found ("no table"). An empty table is a normal answer (no objects).
StatusOr<SceneDetection> DetectObjects(const PointCloud& scene,
                                       const DetectionParams& params = {});

/// The table of `scene` and the indices of the points above it (between
/// min_height and max_height, within hull_margin of its hull), ascending:
/// what every clustering starts from. The baselines of
/// perception/scene_baselines.h use it, so that methods differ only in how
/// they cluster. Errors as DetectObjects.
struct PointsAboveTable {
  TablePlane table;
  std::vector<int> indices;
};
StatusOr<PointsAboveTable> FindPointsAboveTable(
    const PointCloud& scene, const DetectionParams& params = {});

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_DETECTION_H_
