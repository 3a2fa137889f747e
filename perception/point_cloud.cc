#include "perception/point_cloud.h"

#include <cmath>
#include <map>
#include <tuple>

#include "common/check.h"

namespace engram::perception {

PointCloud DropNonFinite(const PointCloud& cloud, size_t* dropped) {
  PointCloud out;
  out.points.reserve(cloud.points.size());
  const bool colors = cloud.has_colors();
  const bool labels = cloud.has_labels();
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    if (!IsFinite(cloud.points[i])) continue;
    out.points.push_back(cloud.points[i]);
    if (colors) out.colors.push_back(cloud.colors[i]);
    if (labels) out.labels.push_back(cloud.labels[i]);
  }
  out.width = static_cast<uint32_t>(out.points.size());
  out.height = 1;
  if (dropped != nullptr) *dropped = cloud.points.size() - out.points.size();
  return out;
}

PointCloud Select(const PointCloud& cloud, const std::vector<int>& indices) {
  PointCloud out;
  out.points.reserve(indices.size());
  for (int i : indices) {
    KS_CHECK(i >= 0 && static_cast<size_t>(i) < cloud.size()) << i;
    const auto k = static_cast<size_t>(i);
    out.points.push_back(cloud.points[k]);
    if (cloud.has_colors()) out.colors.push_back(cloud.colors[k]);
    if (cloud.has_labels()) out.labels.push_back(cloud.labels[k]);
  }
  out.width = static_cast<uint32_t>(out.points.size());
  out.height = 1;
  return out;
}

PointCloud VoxelDownsample(const PointCloud& cloud, double leaf) {
  KS_CHECK(leaf > 0.0) << leaf;
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    Rgb color{0, 0, 0};
  };
  std::map<std::tuple<int64_t, int64_t, int64_t>, Cell> cells;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Point& p = cloud.points[i];
    if (!IsFinite(p)) continue;
    const auto key =
        std::make_tuple(static_cast<int64_t>(std::floor(p.x() / leaf)),
                        static_cast<int64_t>(std::floor(p.y() / leaf)),
                        static_cast<int64_t>(std::floor(p.z() / leaf)));
    Cell& cell = cells[key];
    if (cell.count == 0 && cloud.has_colors()) cell.color = cloud.colors[i];
    cell.sum += p;
    ++cell.count;
  }
  PointCloud out;
  out.points.reserve(cells.size());
  for (const auto& [key, cell] : cells) {
    out.points.push_back(cell.sum / cell.count);
    if (cloud.has_colors()) out.colors.push_back(cell.color);
  }
  out.width = static_cast<uint32_t>(out.points.size());
  out.height = 1;
  return out;
}

}  // namespace engram::perception
