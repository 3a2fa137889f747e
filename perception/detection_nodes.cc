#include "perception/detection_nodes.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>
#include <unordered_map>

namespace engram::perception::detection {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr NodeCloud(const std::vector<Node>& nodes) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  out->reserve(nodes.size());
  for (const Node& n : nodes) {
    out->push_back(pcl::PointXYZ(static_cast<float>(n.p.x()),
                                 static_cast<float>(n.p.y()),
                                 static_cast<float>(n.p.z())));
  }
  out->width = static_cast<uint32_t>(out->size());
  out->height = 1;
  out->is_dense = true;
  return out;
}

}  // namespace

struct NodeNeighbourhood::Impl {
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  std::vector<float> distances;  // scratch of RadiusSearch
};

NodeNeighbourhood::NodeNeighbourhood(const std::vector<Node>& nodes)
    : impl_(std::make_unique<Impl>()) {
  impl_->tree.setInputCloud(NodeCloud(nodes));
}

NodeNeighbourhood::~NodeNeighbourhood() = default;

int NodeNeighbourhood::RadiusSearch(const Eigen::Vector3d& p, double radius,
                                    std::vector<int>* neighbours) const {
  const pcl::PointXYZ q(static_cast<float>(p.x()), static_cast<float>(p.y()),
                        static_cast<float>(p.z()));
  return impl_->tree.radiusSearch(q, radius, *neighbours, impl_->distances);
}

bool InRange(const Point& p, const DetectionParams& params, double* range) {
  if (!IsFinite(p)) return false;
  const double r = p.norm();
  *range = r;
  return r >= params.min_range && r <= params.max_range;
}

NodeSet OrganizedNodes(const PointCloud& cloud, const DetectionParams& params,
                       size_t* valid) {
  NodeSet set;
  set.organized = true;
  const int cs = params.cell_size;
  const int W = static_cast<int>(cloud.width);
  const int H = static_cast<int>(cloud.height);
  set.grid_width = (W + cs - 1) / cs;
  set.grid_height = (H + cs - 1) / cs;
  set.nodes.resize(static_cast<size_t>(set.grid_width) *
                   static_cast<size_t>(set.grid_height));
  const bool colors = cloud.has_colors();
  size_t valid_points = 0;
  std::vector<double> ranges(static_cast<size_t>(cs * cs));
  std::vector<size_t> members(static_cast<size_t>(cs * cs));
  for (int v = 0; v < set.grid_height; ++v) {
    for (int u = 0; u < set.grid_width; ++u) {
      // The block's foreground: the nearest valid pixel and those within
      // max_depth_change of it, so that a block on a depth edge does not
      // average two surfaces.
      size_t m = 0;
      double nearest = std::numeric_limits<double>::infinity();
      for (int y = v * cs; y < std::min(H, (v + 1) * cs); ++y) {
        for (int x = u * cs; x < std::min(W, (u + 1) * cs); ++x) {
          const size_t i = static_cast<size_t>(y) * static_cast<size_t>(W) +
                           static_cast<size_t>(x);
          double r = 0.0;
          if (!InRange(cloud.points[i], params, &r)) continue;
          members[m] = i;
          ranges[m] = r;
          nearest = std::min(nearest, r);
          ++m;
        }
      }
      valid_points += m;
      if (m == 0) continue;
      Node& node = set.nodes[static_cast<size_t>(v) *
                                 static_cast<size_t>(set.grid_width) +
                             static_cast<size_t>(u)];
      const double limit = nearest * (1.0 + params.max_depth_change);
      for (size_t k = 0; k < m; ++k) {
        if (ranges[k] > limit) continue;
        node.p += cloud.points[members[k]];
        if (colors) {
          const Rgb& c = cloud.colors[members[k]];
          node.color += Eigen::Vector3f(c[0], c[1], c[2]);
        }
        ++node.count;
      }
      node.p /= node.count;
      node.color /= static_cast<float>(node.count);
      node.range = node.p.norm();
    }
  }
  *valid = valid_points;

  // Normals from central differences over normal_step nodes, one-sided next
  // to a depth discontinuity.
  const int s = params.normal_step;
  const int GW = set.grid_width;
  const int GH = set.grid_height;
  auto at = [&](int u, int v) -> const Node* {
    if (u < 0 || v < 0 || u >= GW || v >= GH) return nullptr;
    const Node& n = set.nodes[static_cast<size_t>(v) * static_cast<size_t>(GW) +
                              static_cast<size_t>(u)];
    return n.count > 0 ? &n : nullptr;
  };
  for (int v = 0; v < GH; ++v) {
    for (int u = 0; u < GW; ++u) {
      Node& c = set.nodes[static_cast<size_t>(v) * static_cast<size_t>(GW) +
                          static_cast<size_t>(u)];
      if (c.count == 0) continue;
      const double jump = params.max_depth_change * c.range * s;
      auto arm = [&](int du, int dv) -> const Node* {
        const Node* n = at(u + du, v + dv);
        if (n == nullptr || std::abs(n->range - c.range) > jump) return nullptr;
        return n;
      };
      auto difference = [&](const Node* minus, const Node* plus,
                            Eigen::Vector3d* d) {
        if (minus != nullptr && plus != nullptr) {
          *d = plus->p - minus->p;
        } else if (plus != nullptr) {
          *d = plus->p - c.p;
        } else if (minus != nullptr) {
          *d = c.p - minus->p;
        } else {
          return false;
        }
        return true;
      };
      Eigen::Vector3d dx, dy;
      if (!difference(arm(-s, 0), arm(s, 0), &dx) ||
          !difference(arm(0, -s), arm(0, s), &dy)) {
        continue;
      }
      Eigen::Vector3d n = dx.cross(dy);
      const double norm = n.norm();
      if (!(norm > 1e-12)) continue;
      n /= norm;
      if (n.dot(c.p) > 0.0) n = -n;  // towards the sensor at the origin
      c.n = n;
    }
  }
  return set;
}

NodeSet VoxelNodes(const PointCloud& cloud, const DetectionParams& params,
                   size_t* valid) {
  NodeSet set;
  set.node_of_point.assign(cloud.size(), -1);
  const double leaf = params.voxel_size;
  const bool colors = cloud.has_colors();
  struct KeyHash {
    size_t operator()(const std::tuple<int64_t, int64_t, int64_t>& k) const {
      const auto [x, y, z] = k;
      return static_cast<size_t>(x * 73856093LL ^ y * 19349663LL ^
                                 z * 83492791LL);
    }
  };
  std::unordered_map<std::tuple<int64_t, int64_t, int64_t>, int, KeyHash> ids;
  size_t valid_points = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    double r = 0.0;
    const Point& p = cloud.points[i];
    if (!InRange(p, params, &r)) continue;
    ++valid_points;
    const auto key =
        std::make_tuple(static_cast<int64_t>(std::floor(p.x() / leaf)),
                        static_cast<int64_t>(std::floor(p.y() / leaf)),
                        static_cast<int64_t>(std::floor(p.z() / leaf)));
    auto [it, inserted] = ids.emplace(key, static_cast<int>(set.nodes.size()));
    if (inserted) set.nodes.emplace_back();
    Node& node = set.nodes[static_cast<size_t>(it->second)];
    node.p += p;
    if (colors) {
      const Rgb& c = cloud.colors[i];
      node.color += Eigen::Vector3f(c[0], c[1], c[2]);
    }
    ++node.count;
    set.node_of_point[i] = it->second;
  }
  *valid = valid_points;
  for (Node& node : set.nodes) {
    node.p /= node.count;
    node.color /= static_cast<float>(node.count);
    node.range = node.p.norm();
  }
  if (set.nodes.empty()) return set;
  const NodeNeighbourhood tree(set.nodes);
  std::vector<int> neighbours;
  for (Node& node : set.nodes) {
    if (tree.RadiusSearch(node.p, params.normal_radius, &neighbours) < 3) {
      continue;
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int k : neighbours) mean += set.nodes[static_cast<size_t>(k)].p;
    mean /= static_cast<double>(neighbours.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int k : neighbours) {
      const Eigen::Vector3d d = set.nodes[static_cast<size_t>(k)].p - mean;
      cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
    Eigen::Vector3d n = solver.eigenvectors().col(0);
    if (n.dot(node.p) > 0.0) n = -n;
    node.n = n;
  }
  return set;
}

NodeSet ComputeNodes(const PointCloud& cloud, const DetectionParams& params,
                     size_t* valid) {
  return cloud.is_organized() ? OrganizedNodes(cloud, params, valid)
                              : VoxelNodes(cloud, params, valid);
}

}  // namespace engram::perception::detection
