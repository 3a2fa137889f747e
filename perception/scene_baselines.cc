#include "perception/scene_baselines.h"

#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/lccp_segmentation.h>
#include <pcl/segmentation/supervoxel_clustering.h>

#include <algorithm>
#include <map>

namespace engram::perception {
namespace {

void SortLargestFirst(std::vector<std::vector<int>>& segments) {
  for (auto& s : segments) std::sort(s.begin(), s.end());
  std::sort(segments.begin(), segments.end(),
            [](const std::vector<int>& a, const std::vector<int>& b) {
              return a.size() != b.size() ? a.size() > b.size() : a[0] < b[0];
            });
}

}  // namespace

StatusOr<std::vector<std::vector<int>>> EuclideanClusterSegments(
    const PointCloud& scene, const EuclideanBaselineParams& params,
    const DetectionParams& table_params) {
  if (!(params.tolerance > 0.0)) {
    return InvalidArgumentError("tolerance: must be positive");
  }
  ASSIGN_OR_RETURN(PointsAboveTable above,
                   FindPointsAboveTable(scene, table_params));
  std::vector<std::vector<int>> segments;
  if (above.indices.empty()) return segments;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(above.indices.size());
  for (int i : above.indices) {
    const Point& p = scene.points[static_cast<size_t>(i)];
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()),
                                   static_cast<float>(p.y()),
                                   static_cast<float>(p.z())));
  }
  cloud->width = static_cast<uint32_t>(cloud->size());
  cloud->height = 1;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(
      new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(params.tolerance);
  ec.setMinClusterSize(std::max(1, params.min_points));
  ec.setMaxClusterSize(static_cast<int>(cloud->size()));
  ec.setSearchMethod(tree);
  ec.setInputCloud(cloud);
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);
  for (const pcl::PointIndices& c : clusters) {
    std::vector<int> segment;
    segment.reserve(c.indices.size());
    for (int k : c.indices)
      segment.push_back(above.indices[static_cast<size_t>(k)]);
    segments.push_back(std::move(segment));
  }
  SortLargestFirst(segments);
  return segments;
}

StatusOr<std::vector<std::vector<int>>> LccpSegments(
    const PointCloud& scene, const LccpBaselineParams& params,
    const DetectionParams& table_params) {
  if (!(params.voxel_resolution > 0.0) || !(params.seed_resolution > 0.0)) {
    return InvalidArgumentError(
        "voxel_resolution, seed_resolution: must be positive");
  }
  ASSIGN_OR_RETURN(PointsAboveTable above,
                   FindPointsAboveTable(scene, table_params));
  std::vector<std::vector<int>> segments;
  if (above.indices.empty()) return segments;
  using PointT = pcl::PointXYZRGBA;
  pcl::PointCloud<PointT>::Ptr cloud(new pcl::PointCloud<PointT>);
  cloud->reserve(above.indices.size());
  for (int i : above.indices) {
    const size_t k = static_cast<size_t>(i);
    const Point& p = scene.points[k];
    PointT q;
    q.x = static_cast<float>(p.x());
    q.y = static_cast<float>(p.y());
    q.z = static_cast<float>(p.z());
    if (scene.has_colors()) {
      q.r = scene.colors[k][0];
      q.g = scene.colors[k][1];
      q.b = scene.colors[k][2];
    }
    q.a = 255;
    cloud->push_back(q);
  }
  cloud->width = static_cast<uint32_t>(cloud->size());
  cloud->height = 1;
  pcl::SupervoxelClustering<PointT> supervoxels(
      static_cast<float>(params.voxel_resolution),
      static_cast<float>(params.seed_resolution));
  supervoxels.setUseSingleCameraTransform(false);
  supervoxels.setInputCloud(cloud);
  supervoxels.setColorImportance(static_cast<float>(params.color_importance));
  supervoxels.setSpatialImportance(
      static_cast<float>(params.spatial_importance));
  supervoxels.setNormalImportance(static_cast<float>(params.normal_importance));
  std::map<std::uint32_t, pcl::Supervoxel<PointT>::Ptr> clusters;
  supervoxels.extract(clusters);
  std::multimap<std::uint32_t, std::uint32_t> adjacency;
  supervoxels.getSupervoxelAdjacency(adjacency);
  pcl::LCCPSegmentation<PointT> lccp;
  lccp.setConcavityToleranceThreshold(
      static_cast<float>(params.concavity_tolerance_deg));
  lccp.setSanityCheck(params.sanity_criterion);
  lccp.setSmoothnessCheck(true, static_cast<float>(params.voxel_resolution),
                          static_cast<float>(params.seed_resolution),
                          static_cast<float>(params.smoothness_threshold));
  lccp.setKFactor(params.extended_convexity ? 1 : 0);
  lccp.setInputSupervoxels(clusters, adjacency);
  lccp.setMinSegmentSize(0);
  lccp.segment();
  pcl::PointCloud<pcl::PointXYZL>::Ptr labeled = supervoxels.getLabeledCloud();
  lccp.relabelCloud(*labeled);
  std::map<std::uint32_t, std::vector<int>> by_label;
  for (size_t k = 0; k < labeled->size() && k < above.indices.size(); ++k) {
    const std::uint32_t label = (*labeled)[k].label;
    if (label == 0) continue;  // not assigned to any supervoxel
    by_label[label].push_back(above.indices[k]);
  }
  for (auto& [label, members] : by_label) {
    if (static_cast<int>(members.size()) >= params.min_points) {
      segments.push_back(std::move(members));
    }
  }
  SortLargestFirst(segments);
  return segments;
}

}  // namespace engram::perception
