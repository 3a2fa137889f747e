// Scene nodes: the groups of input points that scene detection reasons
// about, each with a position, a colour and a surface normal.
//
// An organized cloud is cut into cell_size x cell_size pixel blocks (one
// node per block, on a grid that keeps the image's neighbourhoods); an
// unorganized one into voxels of voxel_size. Working on nodes instead of
// points makes every later stage (table plane, segment graph, patches) a
// few times cheaper and halves the depth noise of the normals. Normals point
// towards the sensor at the origin.
//
// The functions are pure and thread-safe; a NodeNeighbourhood may be
// searched from one thread at a time.
#ifndef ENGRAM_PERCEPTION_DETECTION_NODES_H_
#define ENGRAM_PERCEPTION_DETECTION_NODES_H_

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <vector>

#include "perception/detection_params.h"
#include "perception/point_cloud.h"

namespace engram::perception::detection {

/// A group of input points: a pixel block of an organized cloud or a voxel.
struct Node {
  /// Mean position of its points, sensor frame, metres.
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::Zero();  // unit, or zero if unknown
  /// Mean colour, RGB 0-255 (zero without colours).
  Eigen::Vector3f color = Eigen::Vector3f::Zero();
  /// |p|, metres.
  double range = 0.0;
  int count = 0;  // 0: no valid point
  bool has_normal() const { return n.squaredNorm() > 0.5; }
};

/// Nodes plus, for organized clouds, their grid.
struct NodeSet {
  /// Organized: row-major over the grid, empty blocks included (count 0).
  /// Unorganized: one per occupied voxel, in order of first point.
  std::vector<Node> nodes;
  bool organized = false;
  int grid_width = 0;   // nodes per row (organized)
  int grid_height = 0;  // node rows (organized)
  /// Unorganized: the node of each input point (-1 when filtered out).
  std::vector<int> node_of_point;
};

/// True if `p` is finite and its range (stored in *range) lies within
/// [params.min_range, params.max_range].
bool InRange(const Point& p, const DetectionParams& params, double* range);

/// Nodes of an organized cloud. A block averages its foreground only: the
/// nearest valid pixel and those within max_depth_change of it. Normals come
/// from central differences over normal_step nodes, one-sided next to a depth
/// discontinuity. *valid receives the number of points in range.
/// @pre cloud.is_organized(), params valid (ValidateDetectionParams).
NodeSet OrganizedNodes(const PointCloud& cloud, const DetectionParams& params,
                       size_t* valid);

/// Nodes of an unorganized cloud: voxels of voxel_size, normals from the
/// principal axes of the nodes within normal_radius (none with fewer than 3).
/// *valid receives the number of points in range.
/// @pre params valid.
NodeSet VoxelNodes(const PointCloud& cloud, const DetectionParams& params,
                   size_t* valid);

/// OrganizedNodes for an organized cloud, VoxelNodes otherwise.
NodeSet ComputeNodes(const PointCloud& cloud, const DetectionParams& params,
                     size_t* valid);

/// Radius search over node positions (in single precision, as a k-d tree
/// over the nodes keeps them). Holds its own copy of the positions.
class NodeNeighbourhood {
 public:
  explicit NodeNeighbourhood(const std::vector<Node>& nodes);
  ~NodeNeighbourhood();
  NodeNeighbourhood(const NodeNeighbourhood&) = delete;
  NodeNeighbourhood& operator=(const NodeNeighbourhood&) = delete;

  /// The indices (into the constructor's `nodes`) of the nodes within
  /// `radius` of `p`, nearest first, into *neighbours; returns their number.
  int RadiusSearch(const Eigen::Vector3d& p, double radius,
                   std::vector<int>* neighbours) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace engram::perception::detection

#endif  // ENGRAM_PERCEPTION_DETECTION_NODES_H_
