#include "perception/baselines.h"

#include <pcl/features/esf.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/vfh.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <exception>

namespace engram::perception {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const PointCloud& cloud) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  out->reserve(cloud.size());
  for (const auto& p : cloud.points) {
    if (IsFinite(p)) {
      out->push_back(pcl::PointXYZ(static_cast<float>(p.x()),
                                   static_cast<float>(p.y()),
                                   static_cast<float>(p.z())));
    }
  }
  out->width = static_cast<uint32_t>(out->size());
  out->height = 1;
  out->is_dense = true;
  return out;
}

}  // namespace

StatusOr<std::vector<float>> ComputeEsf(const PointCloud& cloud) {
  auto input = ToPcl(cloud);
  if (input->size() < 3) {
    return InvalidArgumentError("ESF needs at least 3 finite points");
  }
  try {
    pcl::ESFEstimation<pcl::PointXYZ, pcl::ESFSignature640> esf;
    esf.setInputCloud(input);
    pcl::PointCloud<pcl::ESFSignature640> out;
    esf.compute(out);
    if (out.empty()) return InternalError("ESF produced no signature");
    return std::vector<float>(std::begin(out[0].histogram),
                              std::end(out[0].histogram));
  } catch (const std::exception& e) {
    return InternalError(std::string("ESF failed: ") + e.what());
  }
}

StatusOr<std::vector<float>> ComputeVfh(const PointCloud& cloud,
                                        const VfhParams& params) {
  auto input = ToPcl(cloud);
  if (input->size() < 3) {
    return InvalidArgumentError("VFH needs at least 3 finite points");
  }
  try {
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(
        new pcl::search::KdTree<pcl::PointXYZ>);
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(input);
    ne.setSearchMethod(tree);
    ne.setKSearch(params.normal_neighbours);
    pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
    ne.compute(*normals);
    pcl::VFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> vfh;
    vfh.setInputCloud(input);
    vfh.setInputNormals(normals);
    vfh.setSearchMethod(tree);
    pcl::PointCloud<pcl::VFHSignature308> out;
    vfh.compute(out);
    if (out.empty()) return InternalError("VFH produced no signature");
    return std::vector<float>(std::begin(out[0].histogram),
                              std::end(out[0].histogram));
  } catch (const std::exception& e) {
    return InternalError(std::string("VFH failed: ") + e.what());
  }
}

}  // namespace engram::perception
