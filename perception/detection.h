// Scene detection: the table plane and the objects standing on it.
//
// A robot sends what its RGB-D camera sees; this finds the supporting plane
// (the table) and segments the points above it, inside its convex hull, into
// object candidates (docs/design.md section 7). The pipeline:
//   1. filter: finite points within a range; the points are grouped into
//      nodes (cell_size x cell_size pixel blocks of an organized cloud, or
//      voxels of an unorganized one), each with a surface normal;
//   2. plane: organized clouds grow planar regions over the pixel grid (the
//      idea of PCL's OrganizedMultiPlaneSegmentation); unorganized ones run
//      RANSAC on the voxel nodes. The largest plane (or, when the sensor pose
//      is given, the largest one facing up) is refined by least squares;
//   3. clusters: nodes above the plane and inside its hull are connected by
//      distance, then each cluster is refined by region growing on
//      smoothness (normal angle) and colour into patches, and patches are
//      merged again across convex or smooth boundaries (a concave crease,
//      where two objects touch, keeps them apart; the idea of LCCP, applied
//      to patches of the same cluster only). Small fragments join their
//      largest neighbour.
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
#include "perception/oriented_box.h"
#include "perception/point_cloud.h"

namespace engram::perception {

struct DetectionParams {
  // --- filter
  /// Points nearer or farther than this from the sensor are ignored, metres
  /// (a Kinect-class sensor measures from about 0.4 m to 4 m).
  double min_range = 0.2;
  double max_range = 4.0;
  /// Organized clouds: pixels per side of a node (2: one node per 2x2
  /// block, which also halves the depth noise of the normals).
  int cell_size = 2;
  /// Organized clouds: half-width of the central differences that give a
  /// node's normal, in nodes.
  int normal_step = 2;
  /// Organized clouds: neighbouring nodes whose ranges differ by more than
  /// this fraction of the range are across a depth discontinuity.
  double max_depth_change = 0.03;
  /// Unorganized clouds: voxel side of the nodes, metres.
  double voxel_size = 0.005;
  /// Unorganized clouds: radius of the neighbourhood whose principal axes
  /// give a node's normal, metres.
  double normal_radius = 0.015;

  // --- plane
  /// Largest angle between the normals of neighbouring nodes of one planar
  /// region, and between a table point's normal and the plane's, degrees.
  double plane_angle_deg = 12.0;
  /// Distance of a table point from the plane at 1 m range, metres; it grows
  /// with the square of the range, as depth noise does.
  double plane_distance = 0.008;
  /// Unorganized clouds: RANSAC hypotheses.
  int ransac_iterations = 300;
  /// Fewer table nodes than this: NotFound ("no table").
  int min_table_nodes = 500;
  /// When set, the up direction (against gravity) in the cloud's frame, for
  /// example from the sensor pose: R_WS^T * (0, 0, 1). The table is then the
  /// largest plane whose normal is within max_table_tilt_deg of it.
  std::optional<Eigen::Vector3d> up;
  double max_table_tilt_deg = 30.0;
  /// Where the sensor was, in the cloud's frame, for a cloud that is not in
  /// the sensor's own frame (a robot's base frame, say). Detection reasons
  /// about ranges and what faces the sensor, so it runs on the cloud moved
  /// by -viewpoint and moves its answer back. Unset: the origin.
  std::optional<Eigen::Vector3d> viewpoint;

  // --- objects
  /// Object points lie between min_height and max_height above the plane,
  /// metres, and within hull_margin of the table's convex hull.
  double min_height = 0.008;
  double max_height = 0.5;
  double hull_margin = 0.02;
  /// Neighbouring nodes closer than this at 1 m range (growing linearly with
  /// the range, as the pixel spacing does) belong to one cluster, metres.
  double cluster_distance = 0.015;
  /// Organized clouds: nodes up to this many apart on the grid are
  /// neighbours, so that a missing pixel or two (common on object rims)
  /// does not cut a surface.
  int link_window = 2;
  /// Refine distance clusters by smoothness, colour and convexity.
  bool refine = true;
  /// Neighbouring nodes whose normals differ by less than this grow into one
  /// patch, degrees.
  double smoothness_angle_deg = 10.0;
  /// ... and whose normal is within this of the patch's mean normal, so that
  /// a patch stays nearly planar (a cylinder becomes several patches, joined
  /// again across their convex boundaries), degrees.
  double patch_angle_deg = 25.0;
  /// Neighbouring nodes whose colours differ by more than this (Euclidean,
  /// RGB 0-255) do not grow into one patch; 0 disables the colour test.
  double color_distance = 0.0;
  /// Two patches whose mean normals differ by less than this are joined even
  /// across a concave boundary, degrees (a gently curved surface).
  double concavity_tolerance_deg = 40.0;
  /// Two patches are judged on their bands along the boundary: the nodes of
  /// each within this distance of the boundary (at 1 m range, growing with
  /// it), metres.
  double boundary_band = 0.02;
  /// Two patches are joined only where the surface continues across their
  /// boundary: the angle between the step from one band's centroid to the
  /// other's and the surface stays below this, degrees. A step between
  /// parallel faces (one box lying on another and overhanging it) is large.
  double boundary_continuity_deg = 20.0;
  /// Parts: a segment whose lowest points (5th percentile) are higher than
  /// support_height above the table does not stand on it. It joins a larger
  /// segment reaching lower that it touches where that one's surface does not
  /// face up (a handle on a mug's side, a cap on a bottle's shoulder) or whose
  /// volume (its upright box extended away from the sensor by its width) holds
  /// its centroid (the inside of a mug, seen over the rim). An object resting
  /// on another's top face (stacked boxes) stays apart.
  bool link_parts = true;
  double support_height = 0.015;
  /// A part that touches no segment it could hang from joins the nearest
  /// larger one that reaches lower, reaches as high, and whose volume holds
  /// the part's centroid, across a gap of at most this at 1 m range (growing
  /// linearly with the range), metres: depth is missing along occluding
  /// edges, so a bottle's handle seen behind its neck is cut off from it.
  /// 0 disables.
  double part_gap = 0.05;
  /// An object has at least min_object_points points higher than
  /// min_object_height above the table, and is at least min_object_width
  /// wide (twice the standard deviation of its points along their second
  /// principal axis). Segments that are no object, or narrower than
  /// min_part_width, are fragments: each joins the wider neighbour it shares
  /// the longest boundary with; fragments touching only fragments join each
  /// other, and are kept if they then make an object.
  int min_object_points = 100;
  double min_object_height = 0.012;
  double min_object_width = 0.01;
  /// A segment narrower than this (measured as min_object_width is) that
  /// touches a wider one is a part of it, not an object (a handle, a rim,
  /// the inside of a cup, a strip of a curved surface its noisy normals cut
  /// out). On its own, a segment min_object_width wide is an object (a
  /// marker).
  double min_part_width = 0.03;
};

/// OK, or InvalidArgument naming the first bad field.
Status ValidateDetectionParams(const DetectionParams& params);

/// The supporting plane: n . p + offset = 0, n of unit length.
struct TablePlane {
  /// The plane's normal in the cloud's frame, pointing up: away from the
  /// table, towards the side the sensor sees it from.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  /// X_ST: the table frame T in the cloud's frame S. Origin at the centroid
  /// of the table points (on the plane), z = normal.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  /// The convex hull of the table points in T's xy plane, counter-clockwise.
  std::vector<Eigen::Vector2d> hull;
  /// Input points on the table (organized clouds: in the table's nodes).
  size_t inliers = 0;

  /// Signed height of `p` above the plane.
  double Height(const Eigen::Vector3d& p) const {
    return normal.dot(p) + offset;
  }
};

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

/// Depth noise of a Kinect-class sensor at `range` metres (standard
/// deviation, metres; Nguyen, Izadi and Lovell 2012): 0.0012 +
/// 0.0019 (range - 0.4)^2. The thresholds above that grow with range follow
/// it.
double DepthNoise(double range);

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_DETECTION_H_
