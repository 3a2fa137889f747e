// The parameters of scene detection (perception/detection.h) and the
// range-dependent scales its thresholds share.
//
// Every stage of the detection pipeline (nodes, table plane, segment graph,
// patch segmentation, fragments, part linking) reads its thresholds from one
// DetectionParams, so the struct lives apart from the stages. docs/scenes.md
// explains each default and gives the measured figures.
//
// Plain data and pure functions; thread-safe.
#ifndef ENGRAM_PERCEPTION_DETECTION_PARAMS_H_
#define ENGRAM_PERCEPTION_DETECTION_PARAMS_H_

#include <Eigen/Core>
#include <cmath>
#include <optional>

#include "common/status.h"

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

/// Depth noise of a Kinect-class sensor at `range` metres (standard
/// deviation, metres; Nguyen, Izadi and Lovell 2012): 0.0012 +
/// 0.0019 (range - 0.4)^2. The thresholds above that grow with range follow
/// it.
double DepthNoise(double range);

namespace detection {

inline constexpr double kPi = 3.14159265358979323846;

/// The cosine of an angle given in degrees (the parameters' unit).
inline double Cos(double degrees) { return std::cos(degrees * kPi / 180.0); }

/// The range-dependent scale of every distance threshold: depth noise grows
/// with the square of the range (DepthNoise), normalised to 1 at 1 m.
inline double NoiseScale(double range) {
  return DepthNoise(range) / DepthNoise(1.0);
}

}  // namespace detection
}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_DETECTION_PARAMS_H_
