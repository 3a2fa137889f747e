#include "perception/normals.h"

#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <limits>
#include <numeric>

namespace engram::perception {

StatusOr<std::vector<Eigen::Vector3d>> EstimateNormalsAt(
    const PointCloud& cloud, const std::vector<int>& indices,
    const NormalParams& params) {
  if (!(params.radius > 0.0) || !std::isfinite(params.radius)) {
    return InvalidArgumentError("normal radius must be positive and finite");
  }
  if (params.viewpoint && !params.viewpoint->allFinite()) {
    return InvalidArgumentError("normal viewpoint has a non-finite value");
  }
  if (cloud.empty()) {
    return InvalidArgumentError("cannot estimate normals of an empty cloud");
  }
  auto pcl_cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  pcl_cloud->reserve(cloud.size());
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Point& p = cloud.points[i];
    if (!IsFinite(p)) {
      return InvalidArgumentError("point " + std::to_string(i) +
                                  " is not finite");
    }
    centroid += p;
    pcl_cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()),
                                       static_cast<float>(p.y()),
                                       static_cast<float>(p.z())));
  }
  centroid /= static_cast<double>(cloud.size());
  for (int index : indices) {
    if (index < 0 || static_cast<size_t>(index) >= cloud.size()) {
      return InvalidArgumentError("normal index " + std::to_string(index) +
                                  " is outside the cloud of " +
                                  std::to_string(cloud.size()) + " points");
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector3d> normals(cloud.size(),
                                       Eigen::Vector3d::Constant(nan));
  if (indices.empty()) return normals;

  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setInputCloud(pcl_cloud);
  estimation.setIndices(
      std::make_shared<pcl::Indices>(indices.begin(), indices.end()));
  // Unsorted neighbours: the PCA does not care about their order, and
  // sorting thousands of neighbours per point was most of the cost.
  estimation.setSearchMethod(
      std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>(false));
  estimation.setRadiusSearch(params.radius);
  pcl::PointCloud<pcl::Normal> pcl_normals;
  estimation.compute(pcl_normals);

  for (size_t k = 0; k < indices.size(); ++k) {
    const pcl::Normal& pn = pcl_normals[k];
    Eigen::Vector3d n(pn.normal_x, pn.normal_y, pn.normal_z);
    // PCL leaves NaN where the neighbourhood has fewer than 3 points.
    if (!n.allFinite() || n.norm() < 0.5) continue;
    n.normalize();
    const size_t i = static_cast<size_t>(indices[k]);
    const Eigen::Vector3d& p = cloud.points[i];
    // PCL's own flip (towards its viewpoint) is replaced by ours.
    const bool flip = params.viewpoint ? n.dot(*params.viewpoint - p) < 0.0
                                       : n.dot(p - centroid) < 0.0;
    normals[i] = flip ? -n : n;
  }
  return normals;
}

StatusOr<std::vector<Eigen::Vector3d>> EstimateNormals(
    const PointCloud& cloud, const NormalParams& params) {
  std::vector<int> all(cloud.size());
  std::iota(all.begin(), all.end(), 0);
  return EstimateNormalsAt(cloud, all, params);
}

}  // namespace engram::perception
