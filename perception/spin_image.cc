#include "perception/spin_image.h"

#include <cmath>

// PCL's spin_image.hpp default-constructs a placeholder normal that it never
// reads; with sanitizers GCC's -Wmaybe-uninitialized flags it through the
// inlined Eigen code, so the warning is off for this file's PCL code.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <pcl/features/spin_image.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <pcl/features/impl/spin_image.hpp>

namespace engram::perception {
namespace {

// PCL's point type must have the image's size at compile time.
template <int N>
using SpinHistogram = pcl::Histogram<N>;

template <int N>
std::vector<std::vector<float>> Estimate(
    const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud,
    const pcl::PointCloud<pcl::Normal>::Ptr& normals,
    const std::vector<int>& indices, const SpinImageParams& params) {
  pcl::SpinImageEstimation<pcl::PointXYZ, pcl::Normal, SpinHistogram<N>>
      estimation(static_cast<unsigned>(params.image_width), 0.0, 0);
  estimation.setInputCloud(cloud);
  estimation.setInputNormals(normals);
  estimation.setIndices(
      std::make_shared<pcl::Indices>(indices.begin(), indices.end()));
  // Unsorted neighbours: the image is a sum, and sorting every support
  // (thousands of points) dominated the cost.
  estimation.setSearchMethod(
      std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>(false));
  estimation.setRadiusSearch(params.support_length);
  pcl::PointCloud<SpinHistogram<N>> out;
  estimation.compute(out);
  std::vector<std::vector<float>> images(indices.size());
  for (size_t i = 0; i < indices.size(); ++i) {
    images[i].assign(out[i].histogram, out[i].histogram + N);
    // PCL divides by the image's sum, which is 0/0 when nothing fell in
    // the support: that is an empty image, not NaN.
    for (float& v : images[i]) {
      if (!std::isfinite(v)) v = 0.0f;
    }
  }
  return images;
}

}  // namespace

StatusOr<std::vector<std::vector<float>>> ComputeSpinImages(
    const PointCloud& cloud, const std::vector<Eigen::Vector3d>& normals,
    const std::vector<int>& indices, const SpinImageParams& params) {
  if (params.image_width != 8) {
    // Only the paper's width is instantiated (PCL needs the size at compile
    // time); a wider range would be a template per width.
    return InvalidArgumentError(
        "spin image image_width must be 8 (the only width built in)");
  }
  if (!(params.support_length > 0.0) || !std::isfinite(params.support_length)) {
    return InvalidArgumentError(
        "spin image support_length must be positive and finite");
  }
  if (normals.size() != cloud.size()) {
    return InvalidArgumentError("spin images need one normal per point: " +
                                std::to_string(normals.size()) +
                                " normals for " + std::to_string(cloud.size()) +
                                " points");
  }
  auto pcl_cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  auto pcl_normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
  pcl_cloud->reserve(cloud.size());
  pcl_normals->reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Point& p = cloud.points[i];
    if (!IsFinite(p)) {
      return InvalidArgumentError("point " + std::to_string(i) +
                                  " is not finite");
    }
    pcl_cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()),
                                       static_cast<float>(p.y()),
                                       static_cast<float>(p.z())));
    const Eigen::Vector3d& n = normals[i];
    pcl_normals->push_back(pcl::Normal(static_cast<float>(n.x()),
                                       static_cast<float>(n.y()),
                                       static_cast<float>(n.z())));
  }
  for (int index : indices) {
    if (index < 0 || static_cast<size_t>(index) >= cloud.size()) {
      return InvalidArgumentError("spin image index " + std::to_string(index) +
                                  " is outside the cloud of " +
                                  std::to_string(cloud.size()) + " points");
    }
    const Eigen::Vector3d& n = normals[static_cast<size_t>(index)];
    if (!n.allFinite() || std::abs(n.norm() - 1.0) > 1e-3) {
      return InvalidArgumentError("the normal at spin image index " +
                                  std::to_string(index) +
                                  " is not a finite unit vector");
    }
  }
  if (indices.empty()) return std::vector<std::vector<float>>{};
  return Estimate<153>(pcl_cloud, pcl_normals, indices, params);
}

}  // namespace engram::perception

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
