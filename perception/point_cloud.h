// PointCloud: engram's own point cloud, the currency between all layers.
//
// A plain value type (no PCL in headers, so that models/, storage/ and api/
// never compile PCL). Points are in metres in whatever frame the producer
// says. Colours and labels are optional and, when present, parallel to
// `points`. An organized cloud (from a depth camera) has width * height ==
// points.size() and keeps non-finite points so that indices map to pixels.
// Thread-compatible.
#ifndef ENGRAM_PERCEPTION_POINT_CLOUD_H_
#define ENGRAM_PERCEPTION_POINT_CLOUD_H_

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace engram::perception {

using Rgb = std::array<uint8_t, 3>;

/// Points are double precision so that geometric tests (a rotated copy of a
/// cloud) are exact to 1e-16 and not to float rounding; files still carry
/// float32.
using Point = Eigen::Vector3d;

struct PointCloud {
  std::vector<Point> points;
  /// Empty, or one colour per point.
  std::vector<Rgb> colors;
  /// Empty, or one label per point (the mOSD convention for scenes: 0 invalid,
  /// 1-9 table, 10*k+j part j of object k).
  std::vector<uint32_t> labels;
  /// Organized layout; width == points.size() and height == 1 when
  /// unorganized.
  uint32_t width = 0;
  uint32_t height = 1;

  size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_colors() const { return !colors.empty(); }
  bool has_labels() const { return !labels.empty(); }
  bool is_organized() const {
    return height > 1 && static_cast<size_t>(width) * height == points.size();
  }
};

inline bool IsFinite(const Point& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

/// Returns a copy without non-finite points (colours and labels follow), as
/// an unorganized cloud; `dropped` (optional) receives how many went.
PointCloud DropNonFinite(const PointCloud& cloud, size_t* dropped = nullptr);

/// Returns the points of `cloud` at `indices`, unorganized. @pre every index
/// is < cloud.size().
PointCloud Select(const PointCloud& cloud, const std::vector<int>& indices);

/// One point per occupied cubic voxel of side `leaf` metres: the centroid of
/// the finite points inside it (colour of the first point, labels dropped),
/// in increasing voxel order. @pre leaf > 0.
PointCloud VoxelDownsample(const PointCloud& cloud, double leaf);

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_POINT_CLOUD_H_
