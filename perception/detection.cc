#include "perception/detection.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <time.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>

#include "common/random.h"

namespace engram::perception {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Cos(double degrees) { return std::cos(degrees * kPi / 180.0); }

// CPU time of the calling thread: stage timings that other processes on a
// shared machine do not inflate.
class Stopwatch {
 public:
  Stopwatch() : start_(Now()) {}
  // Seconds since the last call (or construction).
  double Lap() {
    const double now = Now();
    const double s = now - start_;
    start_ = now;
    return s;
  }

 private:
  static double Now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) +
           1e-9 * static_cast<double>(ts.tv_nsec);
  }
  double start_;
};

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n), size_(n, 1) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int Find(int i) {
    while (parent_[static_cast<size_t>(i)] != i) {
      const size_t k = static_cast<size_t>(i);
      parent_[k] = parent_[static_cast<size_t>(parent_[k])];
      i = parent_[k];
    }
    return i;
  }
  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return;
    if (size_[static_cast<size_t>(a)] < size_[static_cast<size_t>(b)]) {
      std::swap(a, b);
    }
    parent_[static_cast<size_t>(b)] = a;
    size_[static_cast<size_t>(a)] += size_[static_cast<size_t>(b)];
  }

 private:
  std::vector<int> parent_;
  std::vector<int> size_;
};

// A group of input points: a pixel block of an organized cloud or a voxel.
struct Node {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::Zero();  // unit, or zero if unknown
  Eigen::Vector3f color = Eigen::Vector3f::Zero();
  double range = 0.0;
  int count = 0;  // 0: no valid point
  bool has_normal() const { return n.squaredNorm() > 0.5; }
};

struct Edge {
  int a;
  int b;
};

// Nodes plus, for organized clouds, their grid.
struct NodeSet {
  std::vector<Node> nodes;
  bool organized = false;
  int grid_width = 0;   // nodes per row (organized)
  int grid_height = 0;  // node rows (organized)
  // Unorganized: the node of each input point (-1 when filtered out).
  std::vector<int> node_of_point;
};

bool InRange(const Point& p, const DetectionParams& params, double* range) {
  if (!IsFinite(p)) return false;
  const double r = p.norm();
  *range = r;
  return r >= params.min_range && r <= params.max_range;
}

// The range-dependent scale of every distance threshold: depth noise grows
// with the square of the range (DepthNoise), normalised to 1 at 1 m.
double NoiseScale(double range) { return DepthNoise(range) / DepthNoise(1.0); }

// ---------------------------------------------------------------- nodes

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
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(NodeCloud(set.nodes));
  std::vector<int> neighbours;
  std::vector<float> distances;
  for (Node& node : set.nodes) {
    const pcl::PointXYZ q(static_cast<float>(node.p.x()),
                          static_cast<float>(node.p.y()),
                          static_cast<float>(node.p.z()));
    if (tree.radiusSearch(q, params.normal_radius, neighbours, distances) < 3) {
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

// ---------------------------------------------------------------- plane

struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};

// Weighted least-squares plane through the nodes in `ids`, normal towards
// the sensor at the origin.
bool FitPlane(const std::vector<Node>& nodes, const std::vector<int>& ids,
              PlaneFit* fit) {
  double weight = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : ids) {
    const Node& n = nodes[static_cast<size_t>(i)];
    mean += n.count * n.p;
    weight += n.count;
  }
  if (weight < 3.0) return false;
  mean /= weight;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : ids) {
    const Node& n = nodes[static_cast<size_t>(i)];
    const Eigen::Vector3d d = n.p - mean;
    cov += n.count * d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  Eigen::Vector3d normal = solver.eigenvectors().col(0);
  if (normal.dot(mean) > 0.0) normal = -normal;
  fit->normal = normal;
  fit->offset = -normal.dot(mean);
  fit->centroid = mean;
  return true;
}

double PlaneTolerance(const DetectionParams& params, double range) {
  return params.plane_distance * std::max(1.0, NoiseScale(range));
}

// Nodes on the plane: near it and (when they have one) with a normal
// parallel to it.
std::vector<int> PlaneInliers(const std::vector<Node>& nodes,
                              const PlaneFit& fit,
                              const DetectionParams& params) {
  const double cos_angle = Cos(params.plane_angle_deg);
  std::vector<int> inliers;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const Node& n = nodes[i];
    if (n.count == 0) continue;
    const double distance = std::abs(fit.normal.dot(n.p) + fit.offset);
    const double tolerance = PlaneTolerance(params, n.range);
    if (distance > tolerance) continue;
    // Normals are noisy (a tenth of the table's exceed 10 degrees): the
    // normal test only decides for nodes in the outer half of the band,
    // where the base of an object meets the table.
    if (2.0 * distance > tolerance && n.has_normal() &&
        n.n.dot(fit.normal) < cos_angle) {
      continue;
    }
    inliers.push_back(static_cast<int>(i));
  }
  return inliers;
}

bool FacesUp(const Eigen::Vector3d& normal, const DetectionParams& params) {
  if (!params.up) return true;
  return std::abs(normal.dot(params.up->normalized())) >=
         Cos(params.max_table_tilt_deg);
}

// Organized: connected planar regions of the node grid; the largest one
// (facing up, when up is known) seeds the table. Returns the seed's nodes.
std::vector<int> OrganizedPlaneSeed(const NodeSet& set,
                                    const DetectionParams& params) {
  const int GW = set.grid_width;
  const int GH = set.grid_height;
  const double cos_angle = Cos(params.plane_angle_deg);
  UnionFind uf(set.nodes.size());
  auto joinable = [&](const Node& a, const Node& b) {
    if (!a.has_normal() || !b.has_normal()) return false;
    if (a.n.dot(b.n) < cos_angle) return false;
    const Eigen::Vector3d d = b.p - a.p;
    const double tol = PlaneTolerance(params, a.range);
    return std::abs(a.n.dot(d)) < tol && std::abs(b.n.dot(d)) < tol;
  };
  for (int v = 0; v < GH; ++v) {
    for (int u = 0; u < GW; ++u) {
      const int i = v * GW + u;
      const Node& a = set.nodes[static_cast<size_t>(i)];
      if (!a.has_normal()) continue;
      if (u + 1 < GW && joinable(a, set.nodes[static_cast<size_t>(i + 1)])) {
        uf.Union(i, i + 1);
      }
      if (v + 1 < GH && joinable(a, set.nodes[static_cast<size_t>(i + GW)])) {
        uf.Union(i, i + GW);
      }
    }
  }
  std::unordered_map<int, std::pair<int, Eigen::Vector3d>> regions;
  for (size_t i = 0; i < set.nodes.size(); ++i) {
    const Node& n = set.nodes[i];
    if (!n.has_normal()) continue;
    auto& region = regions[uf.Find(static_cast<int>(i))];
    if (region.first == 0) region.second = Eigen::Vector3d::Zero();
    region.first += n.count;
    region.second += n.count * n.n;
  }
  int best = -1, best_count = 0;
  for (const auto& [root, region] : regions) {
    if (!FacesUp(region.second.normalized(), params)) continue;
    if (region.first > best_count ||
        (region.first == best_count && root < best)) {
      best = root;
      best_count = region.first;
    }
  }
  std::vector<int> seed;
  if (best < 0) return seed;
  for (size_t i = 0; i < set.nodes.size(); ++i) {
    if (set.nodes[i].has_normal() && uf.Find(static_cast<int>(i)) == best) {
      seed.push_back(static_cast<int>(i));
    }
  }
  return seed;
}

// Unorganized: RANSAC over the nodes (seeded: the same cloud gives the same
// plane); the hypothesis with most supporting points seeds the table.
std::vector<int> RansacPlaneSeed(const NodeSet& set,
                                 const DetectionParams& params) {
  std::vector<int> candidates;
  for (size_t i = 0; i < set.nodes.size(); ++i) {
    if (set.nodes[i].has_normal()) candidates.push_back(static_cast<int>(i));
  }
  std::vector<int> best;
  if (candidates.size() < 3) return best;
  Rng rng(0x7ab1e);
  const double cos_angle = Cos(params.plane_angle_deg);
  // Score on a subsample: the count only ranks hypotheses.
  std::vector<int> sample = candidates;
  rng.Shuffle(sample);
  if (sample.size() > 4000) sample.resize(4000);
  double best_score = 0.0;
  PlaneFit best_fit;
  for (int it = 0; it < params.ransac_iterations; ++it) {
    const Node& a = set.nodes[static_cast<size_t>(
        candidates[rng.Below(candidates.size())])];
    const Node& b = set.nodes[static_cast<size_t>(
        candidates[rng.Below(candidates.size())])];
    const Node& c = set.nodes[static_cast<size_t>(
        candidates[rng.Below(candidates.size())])];
    Eigen::Vector3d normal = (b.p - a.p).cross(c.p - a.p);
    if (normal.norm() < 1e-9) continue;
    normal.normalize();
    if (normal.dot(a.p) > 0.0) normal = -normal;
    if (!FacesUp(normal, params)) continue;
    PlaneFit fit;
    fit.normal = normal;
    fit.offset = -normal.dot(a.p);
    double score = 0.0;
    for (int i : sample) {
      const Node& n = set.nodes[static_cast<size_t>(i)];
      if (std::abs(normal.dot(n.p) + fit.offset) <
              PlaneTolerance(params, n.range) &&
          std::abs(n.n.dot(normal)) >= cos_angle) {
        score += n.count;
      }
    }
    if (score > best_score) {
      best_score = score;
      best_fit = fit;
    }
  }
  if (best_score <= 0.0) return best;
  return PlaneInliers(set.nodes, best_fit, params);
}

// Andrew's monotone chain; counter-clockwise, no repeated end point.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(),
            [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
              return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
            });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                  const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) -
           (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

// True if q is inside the counter-clockwise convex polygon grown by margin.
bool InsideHull(const std::vector<Eigen::Vector2d>& hull,
                const Eigen::Vector2d& q, double margin) {
  if (hull.size() < 3) return false;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    const Eigen::Vector2d e = b - a;
    const double cross = e.x() * (q.y() - a.y()) - e.y() * (q.x() - a.x());
    if (cross < -margin * e.norm()) return false;
  }
  return true;
}

struct TableFit {
  TablePlane table;
  // Organized: nodes of the table surface (plane inliers connected to the
  // seed region). A node near the plane but not connected to the table (a
  // pot's bottom inside its walls) is not table.
  std::vector<char> on_table;
};

StatusOr<TableFit> FindTable(const NodeSet& set,
                             const DetectionParams& params) {
  std::vector<int> seed = set.organized ? OrganizedPlaneSeed(set, params)
                                        : RansacPlaneSeed(set, params);
  if (static_cast<int>(seed.size()) < params.min_table_nodes) {
    return NotFoundError("no table: the largest plane has " +
                         std::to_string(seed.size()) + " nodes, fewer than " +
                         "min_table_nodes (" +
                         std::to_string(params.min_table_nodes) + ")");
  }
  PlaneFit fit;
  if (!FitPlane(set.nodes, seed, &fit)) {
    return NotFoundError("no table: degenerate plane");
  }
  // Refit on every node near the plane: the seed region may reach a little
  // onto object faces; the inliers do not.
  std::vector<int> inliers;
  for (int round = 0; round < 2; ++round) {
    inliers = PlaneInliers(set.nodes, fit, params);
    if (static_cast<int>(inliers.size()) < params.min_table_nodes ||
        !FitPlane(set.nodes, inliers, &fit)) {
      return NotFoundError("no table: too few nodes on the refined plane");
    }
  }
  if (!FacesUp(fit.normal, params)) {
    return NotFoundError("no table: the refined plane does not face up");
  }
  TableFit out;
  TablePlane& table = out.table;
  table.normal = fit.normal;
  table.offset = fit.offset;
  const Eigen::Vector3d origin =
      fit.centroid - table.Height(fit.centroid) * fit.normal;
  Eigen::Matrix3d R;
  R.col(2) = fit.normal;
  R.col(0) = AnyOrthogonal(fit.normal);
  R.col(1) = R.col(2).cross(R.col(0));
  table.pose.linear() = R;
  table.pose.translation() = origin;
  // The hull of the table points connected to the seed region (inliers
  // elsewhere, on another surface at the same height, do not widen it).
  std::vector<char> in_seed(set.nodes.size(), 0);
  for (int i : seed) in_seed[static_cast<size_t>(i)] = 1;
  std::vector<Eigen::Vector2d> flat;
  auto add = [&](int i) {
    const Eigen::Vector3d q =
        R.transpose() * (set.nodes[static_cast<size_t>(i)].p - origin);
    flat.emplace_back(q.x(), q.y());
  };
  if (set.organized) {
    // Points of a plane seen by a camera map to the image by a homography,
    // which keeps convexity: the hull of each row's two extreme nodes is
    // the hull of all of them.
    std::vector<int> first(static_cast<size_t>(set.grid_height), -1);
    std::vector<int> last(static_cast<size_t>(set.grid_height), -1);
    for (int i : inliers) {
      if (!in_seed[static_cast<size_t>(i)]) continue;
      const size_t row = static_cast<size_t>(i / set.grid_width);
      if (first[row] < 0 || i < first[row]) first[row] = i;
      if (i > last[row]) last[row] = i;
    }
    for (size_t row = 0; row < first.size(); ++row) {
      if (first[row] < 0) continue;
      add(first[row]);
      if (last[row] != first[row]) add(last[row]);
    }
  } else {
    flat.reserve(inliers.size());
    for (int i : inliers) add(i);
  }
  table.hull = ConvexHull(std::move(flat));
  out.on_table.assign(set.nodes.size(), 0);
  if (set.organized) {
    std::vector<char> inlier(set.nodes.size(), 0);
    for (int i : inliers) inlier[static_cast<size_t>(i)] = 1;
    const int GW = set.grid_width, GH = set.grid_height;
    UnionFind uf(set.nodes.size());
    for (int v = 0; v < GH; ++v) {
      for (int u = 0; u < GW; ++u) {
        const int i = v * GW + u;
        if (!inlier[static_cast<size_t>(i)]) continue;
        if (u + 1 < GW && inlier[static_cast<size_t>(i + 1)])
          uf.Union(i, i + 1);
        if (v + 1 < GH && inlier[static_cast<size_t>(i + GW)]) {
          uf.Union(i, i + GW);
        }
      }
    }
    std::vector<char> seed_root(set.nodes.size(), 0);
    for (int i : seed) {
      if (inlier[static_cast<size_t>(i)]) {
        seed_root[static_cast<size_t>(uf.Find(i))] = 1;
      }
    }
    for (int i : inliers) {
      out.on_table[static_cast<size_t>(i)] =
          seed_root[static_cast<size_t>(uf.Find(i))];
    }
  } else {
    for (int i : inliers) out.on_table[static_cast<size_t>(i)] = 1;
  }
  return out;
}

// ---------------------------------------------------------------- clusters

// Distance between neighbours allowed inside one cluster: it grows with the
// range as the spacing of a camera's pixels does.
double ClusterTolerance(const DetectionParams& params, double range) {
  return params.cluster_distance * std::max(1.0, range);
}

std::vector<Edge> OrganizedEdges(const NodeSet& set,
                                 const std::vector<char>& candidate,
                                 const DetectionParams& params) {
  std::vector<Edge> edges;
  const int GW = set.grid_width;
  const int GH = set.grid_height;
  const int w = params.link_window;
  for (int v = 0; v < GH; ++v) {
    for (int u = 0; u < GW; ++u) {
      const int i = v * GW + u;
      if (!candidate[static_cast<size_t>(i)]) continue;
      // Each unordered pair once: the half window after (u, v).
      for (int dv = 0; dv <= w; ++dv) {
        for (int du = -w; du <= w; ++du) {
          if (dv == 0 && du <= 0) continue;
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || uu >= GW || vv >= GH) continue;
          const int j = vv * GW + uu;
          if (candidate[static_cast<size_t>(j)]) edges.push_back({i, j});
        }
      }
    }
  }
  return edges;
}

std::vector<Edge> RadiusEdges(const NodeSet& set,
                              const std::vector<char>& candidate,
                              const DetectionParams& params) {
  std::vector<int> ids;
  for (size_t i = 0; i < set.nodes.size(); ++i) {
    if (candidate[i]) ids.push_back(static_cast<int>(i));
  }
  std::vector<Edge> edges;
  if (ids.empty()) return edges;
  std::vector<Node> nodes;
  nodes.reserve(ids.size());
  double farthest = 0.0;
  for (int i : ids) {
    nodes.push_back(set.nodes[static_cast<size_t>(i)]);
    farthest = std::max(farthest, nodes.back().range);
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(NodeCloud(nodes));
  std::vector<int> neighbours;
  std::vector<float> distances;
  for (size_t k = 0; k < nodes.size(); ++k) {
    const Node& n = nodes[k];
    const double radius = ClusterTolerance(params, n.range);
    const pcl::PointXYZ q(static_cast<float>(n.p.x()),
                          static_cast<float>(n.p.y()),
                          static_cast<float>(n.p.z()));
    tree.radiusSearch(q, radius, neighbours, distances);
    for (int j : neighbours) {
      if (static_cast<size_t>(j) > k)
        edges.push_back({ids[k], ids[static_cast<size_t>(j)]});
    }
  }
  return edges;
}

// The candidate nodes and their links, renumbered 0..n-1 so that every
// per-node array of the segmentation is as small as the objects.
struct Graph {
  std::vector<Node> nodes;
  std::vector<char> solid;  // 1: above min_object_height
  std::vector<Edge> edges;  // within the cluster tolerance
  // CSR adjacency.
  std::vector<int> offsets;
  std::vector<int> neighbours;
  std::vector<int> global;  // node index in the NodeSet
};

Graph BuildGraph(const NodeSet& set, const std::vector<char>& candidate,
                 const std::vector<Edge>& all_edges,
                 const DetectionParams& params) {
  Graph g;
  std::vector<int> local(set.nodes.size(), -1);
  for (size_t i = 0; i < set.nodes.size(); ++i) {
    if (!candidate[i]) continue;
    local[i] = static_cast<int>(g.nodes.size());
    g.nodes.push_back(set.nodes[i]);
    g.solid.push_back(candidate[i] == 1 ? 1 : 0);
    g.global.push_back(static_cast<int>(i));
  }
  std::vector<int> degree(g.nodes.size() + 1, 0);
  for (const Edge& e : all_edges) {
    const int a = local[static_cast<size_t>(e.a)];
    const int b = local[static_cast<size_t>(e.b)];
    const Node& na = g.nodes[static_cast<size_t>(a)];
    const Node& nb = g.nodes[static_cast<size_t>(b)];
    if ((na.p - nb.p).squaredNorm() >
        std::pow(ClusterTolerance(params, std::max(na.range, nb.range)), 2)) {
      continue;
    }
    g.edges.push_back({a, b});
    ++degree[static_cast<size_t>(a) + 1];
    ++degree[static_cast<size_t>(b) + 1];
  }
  std::partial_sum(degree.begin(), degree.end(), degree.begin());
  g.offsets = degree;
  g.neighbours.resize(2 * g.edges.size());
  std::vector<int> fill(degree.begin(), degree.end() - 1);
  for (const Edge& e : g.edges) {
    g.neighbours[static_cast<size_t>(fill[static_cast<size_t>(e.a)]++)] = e.b;
    g.neighbours[static_cast<size_t>(fill[static_cast<size_t>(e.b)]++)] = e.a;
  }
  return g;
}

// Fragments (segments of too few solid points, or too narrow) join the
// neighbour they share the longest boundary with, smallest first; fragments
// left on their own are dropped. `root` holds each node's segment (a node
// index of `g`); returns the final segment of each node, -1 for none.
std::vector<int> AbsorbFragments(const Graph& g, std::vector<int> root,
                                 const DetectionParams& params) {
  const size_t n = g.nodes.size();
  // Per segment: points, points of solid nodes, and the moments that give
  // its width.
  struct Stats {
    double count = 0.0;
    double solid = 0.0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sum_sq = Eigen::Matrix3d::Zero();
    void Add(const Stats& o) {
      count += o.count;
      solid += o.solid;
      sum += o.sum;
      sum_sq += o.sum_sq;
    }
    // Twice the standard deviation along the second principal axis: the
    // width of a flat strip, about 0.58 of a square's side.
    double Width() const {
      const Eigen::Vector3d mean = sum / count;
      const Eigen::Matrix3d cov = sum_sq / count - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(
          cov, Eigen::EigenvaluesOnly);
      return 2.0 * std::sqrt(std::max(0.0, solver.eigenvalues()(1)));
    }
  };
  std::vector<Stats> stats(n);
  for (size_t i = 0; i < n; ++i) {
    const Node& node = g.nodes[i];
    Stats& s = stats[static_cast<size_t>(root[i])];
    s.count += node.count;
    if (g.solid[i]) s.solid += node.count;
    s.sum += node.count * node.p;
    s.sum_sq += node.count * node.p * node.p.transpose();
  }
  const double min_points = params.min_object_points;
  auto is_object = [&](const Stats& s) {
    return s.solid >= min_points && s.Width() >= params.min_object_width;
  };
  // A segment narrower than min_part_width is no object of its own where
  // it touches one (a handle, a rim, a strip of a curved surface).
  auto stands_apart = [&](const Stats& s) {
    return is_object(s) && s.Width() >= params.min_part_width;
  };
  // Boundary lengths between segments, as sorted (segment, other) runs.
  std::vector<std::pair<int, int>> contacts;
  for (const Edge& e : g.edges) {
    const int a = root[static_cast<size_t>(e.a)];
    const int b = root[static_cast<size_t>(e.b)];
    if (a == b) continue;
    contacts.push_back({a, b});
    contacts.push_back({b, a});
  }
  std::sort(contacts.begin(), contacts.end());
  std::vector<std::pair<double, int>> fragments;
  // Whether each segment stands apart (kept up to date by root as
  // fragments join: a segment that stands apart stays so).
  std::vector<char> apart(n, 0);
  for (size_t r = 0; r < n; ++r) {
    if (root[r] != static_cast<int>(r)) continue;
    apart[r] = stands_apart(stats[r]) ? 1 : 0;
    if (!apart[r]) fragments.push_back({stats[r].count, static_cast<int>(r)});
  }
  std::sort(fragments.begin(), fragments.end());
  // Each fragment joins the segment that stands apart it shares the longest
  // boundary with, smallest fragment first; a fragment that touches only
  // fragments waits until one of them has joined a segment, so that
  // fragments never pile up into an object of their own beside one.
  UnionFind merged(n);
  std::vector<char> placed(fragments.size(), 0);
  std::vector<std::pair<int, int>> lengths;  // segment, boundary length
  for (bool progress = true; progress;) {
    progress = false;
    for (size_t f = 0; f < fragments.size(); ++f) {
      if (placed[f]) continue;
      const int r = fragments[f].second;
      const int self = merged.Find(r);
      lengths.clear();
      for (auto it = std::lower_bound(contacts.begin(), contacts.end(),
                                      std::make_pair(r, -1));
           it != contacts.end() && it->first == r; ++it) {
        const int other = merged.Find(it->second);
        if (other == self || !apart[static_cast<size_t>(other)]) continue;
        auto jt = std::find_if(lengths.begin(), lengths.end(),
                               [&](const auto& l) { return l.first == other; });
        if (jt == lengths.end()) {
          lengths.push_back({other, 1});
        } else {
          ++jt->second;
        }
      }
      if (lengths.empty()) continue;
      const int best = std::max_element(lengths.begin(), lengths.end(),
                                        [](const auto& x, const auto& y) {
                                          return x.second < y.second;
                                        })
                           ->first;
      Stats total = stats[static_cast<size_t>(self)];
      total.Add(stats[static_cast<size_t>(best)]);
      merged.Union(self, best);
      stats[static_cast<size_t>(merged.Find(self))] = total;
      apart[static_cast<size_t>(merged.Find(self))] = 1;
      placed[f] = 1;
      progress = true;
    }
  }
  // Fragments that touch no segment standing apart: the touching ones join
  // each other (a small object seen as several small patches); what is
  // then an object stays.
  for (size_t f = 0; f < fragments.size(); ++f) {
    if (placed[f]) continue;
    const int r = fragments[f].second;
    for (auto it = std::lower_bound(contacts.begin(), contacts.end(),
                                    std::make_pair(r, -1));
         it != contacts.end() && it->first == r; ++it) {
      const int a = merged.Find(r), b = merged.Find(it->second);
      if (a == b) continue;
      Stats total = stats[static_cast<size_t>(a)];
      total.Add(stats[static_cast<size_t>(b)]);
      merged.Union(a, b);
      stats[static_cast<size_t>(merged.Find(a))] = total;
    }
  }
  std::vector<int> label(n, -1);
  std::vector<char> keep(n, -1);
  for (size_t i = 0; i < n; ++i) {
    const int l = merged.Find(root[i]);
    char& k = keep[static_cast<size_t>(l)];
    if (k < 0) k = is_object(stats[static_cast<size_t>(l)]) ? 1 : 0;
    if (k) label[i] = l;
  }
  return label;
}

// Labels every node of `g` with its segment (-1 for none).
std::vector<int> SegmentNodes(const Graph& g, const DetectionParams& params) {
  const size_t n = g.nodes.size();
  const std::vector<Node>& nodes = g.nodes;
  auto neighbours_of = [&](size_t i) {
    return std::make_pair(g.neighbours.begin() + g.offsets[i],
                          g.neighbours.begin() + g.offsets[i + 1]);
  };
  // 1. Clusters by distance (the graph's edges).
  if (!params.refine) {
    UnionFind uf(n);
    for (const Edge& e : g.edges) uf.Union(e.a, e.b);
    std::vector<int> root(n);
    for (size_t i = 0; i < n; ++i) root[i] = uf.Find(static_cast<int>(i));
    return AbsorbFragments(g, std::move(root), params);
  }
  // 2. Patches: region growing on smoothness and colour. A node joins a
  // patch when its normal is within smoothness_angle_deg of the neighbour
  // it is reached from and within patch_angle_deg of the patch's mean
  // normal: the second test keeps a patch from creeping around a gradual
  // crease, which noisy normals make of every edge. Seeds are taken
  // flattest first, so that patches start inside faces, not on edges.
  const double cos_smooth = Cos(params.smoothness_angle_deg);
  const double cos_patch = Cos(params.patch_angle_deg);
  const double color2 = params.color_distance * params.color_distance;
  std::vector<std::pair<double, int>> order;
  order.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const Node& a = nodes[i];
    if (!a.has_normal()) continue;
    double flatness = 0.0;
    const auto [begin, end] = neighbours_of(i);
    for (auto it = begin; it != end; ++it) {
      const Node& b = nodes[static_cast<size_t>(*it)];
      if (b.has_normal()) flatness += 1.0 - a.n.dot(b.n);
    }
    const double degree = static_cast<double>(end - begin);
    order.push_back(
        {degree > 0 ? flatness / degree : 2.0, static_cast<int>(i)});
  }
  std::sort(order.begin(), order.end());
  std::vector<int> patch(n, -1);
  for (size_t i = 0; i < n; ++i) {
    // Nodes without a normal stand alone; step 4 places them.
    if (!nodes[i].has_normal()) patch[i] = static_cast<int>(i);
  }
  std::vector<int> grow;
  for (const auto& [flatness, seed] : order) {
    if (patch[static_cast<size_t>(seed)] >= 0) continue;
    patch[static_cast<size_t>(seed)] = seed;
    Eigen::Vector3d sum_n = nodes[static_cast<size_t>(seed)].n;
    grow.assign(1, seed);
    for (size_t q = 0; q < grow.size(); ++q) {
      const Node& a = nodes[static_cast<size_t>(grow[q])];
      const Eigen::Vector3d mean_n = sum_n.normalized();
      const auto [begin, end] = neighbours_of(static_cast<size_t>(grow[q]));
      for (auto it = begin; it != end; ++it) {
        const int j = *it;
        if (patch[static_cast<size_t>(j)] >= 0) continue;
        const Node& b = nodes[static_cast<size_t>(j)];
        if (!b.has_normal() || a.n.dot(b.n) < cos_smooth ||
            b.n.dot(mean_n) < cos_patch) {
          continue;
        }
        if (params.color_distance > 0.0 &&
            static_cast<double>((a.color - b.color).squaredNorm()) > color2) {
          continue;
        }
        patch[static_cast<size_t>(j)] = seed;
        sum_n += b.n;
        grow.push_back(j);
      }
    }
  }
  // 3. Merge patches across convex or smooth boundaries, as LCCP does, but
  // judged on the band of each patch next to the boundary (a patch may bend
  // around a rounded edge, so its overall centroid and normal say little
  // about one boundary) and only where the surface continues across the
  // boundary: a step between two parallel faces (a box lying on another and
  // overhanging it) is no smooth boundary. Patches smaller than an object
  // are left to step 4: a thin strip along a crease looks convex to both
  // sides and would bridge them.
  std::vector<int> patch_points(n, 0);
  for (size_t i = 0; i < n; ++i) {
    patch_points[static_cast<size_t>(patch[i])] += nodes[i].count;
  }
  struct Crossing {
    int a, b;            // patches, a < b
    int node_a, node_b;  // the edge's node in each
    bool operator<(const Crossing& o) const {
      return a != o.a ? a < o.a : b < o.b;
    }
  };
  std::vector<Crossing> crossings;
  for (const Edge& e : g.edges) {
    int a = patch[static_cast<size_t>(e.a)],
        b = patch[static_cast<size_t>(e.b)];
    if (a == b) continue;
    if (patch_points[static_cast<size_t>(a)] < params.min_object_points ||
        patch_points[static_cast<size_t>(b)] < params.min_object_points) {
      continue;
    }
    int na = e.a, nb = e.b;
    if (a > b) {
      std::swap(a, b);
      std::swap(na, nb);
    }
    crossings.push_back({a, b, na, nb});
  }
  std::sort(crossings.begin(), crossings.end());
  std::vector<int> stamp(n, -1);
  int next_stamp = 0;
  struct Band {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  };
  std::vector<std::pair<int, int>> queue;  // node, the seed it came from
  // Nodes of patch `own` within boundary_band of one of `seeds`, by a
  // search inside the patch.
  auto band_of = [&](const std::vector<int>& seeds, int own) {
    const int id = next_stamp++;
    queue.clear();
    for (int s : seeds) {
      if (stamp[static_cast<size_t>(s)] == id) continue;
      stamp[static_cast<size_t>(s)] = id;
      queue.push_back({s, s});
    }
    Band band;
    double weight = 0.0;
    for (size_t q = 0; q < queue.size(); ++q) {
      const auto [i, origin] = queue[q];
      const Node& node = nodes[static_cast<size_t>(i)];
      band.centroid += node.count * node.p;
      band.normal += node.count * node.n;
      weight += node.count;
      const Node& o = nodes[static_cast<size_t>(origin)];
      const double radius2 =
          std::pow(params.boundary_band * std::max(1.0, o.range), 2);
      const auto [begin, end] = neighbours_of(static_cast<size_t>(i));
      for (auto it = begin; it != end; ++it) {
        const int j = *it;
        if (stamp[static_cast<size_t>(j)] == id ||
            patch[static_cast<size_t>(j)] != own) {
          continue;
        }
        if ((nodes[static_cast<size_t>(j)].p - o.p).squaredNorm() > radius2) {
          continue;
        }
        stamp[static_cast<size_t>(j)] = id;
        queue.push_back({j, origin});
      }
    }
    band.centroid /= weight;
    if (band.normal.squaredNorm() > 0.0) band.normal.normalize();
    return band;
  };
  const double cos_concave = Cos(params.concavity_tolerance_deg);
  const double max_step_sine =
      std::sin(params.boundary_continuity_deg * kPi / 180.0);
  UnionFind segments(n);
  std::vector<int> side_a, side_b;
  for (size_t k = 0; k < crossings.size();) {
    const int a = crossings[k].a, b = crossings[k].b;
    side_a.clear();
    side_b.clear();
    for (; k < crossings.size() && crossings[k].a == a && crossings[k].b == b;
         ++k) {
      side_a.push_back(crossings[k].node_a);
      side_b.push_back(crossings[k].node_b);
    }
    const Band A = band_of(side_a, a);
    const Band B = band_of(side_b, b);
    if (A.normal.squaredNorm() <= 0.0 || B.normal.squaredNorm() <= 0.0) {
      continue;
    }
    const Eigen::Vector3d d = A.centroid - B.centroid;
    const Eigen::Vector3d m = A.normal + B.normal;
    const double dn = d.norm(), mn = m.norm();
    const double step_sine =
        dn > 0.0 && mn > 0.0 ? std::abs(m.dot(d)) / (dn * mn) : 0.0;
    if (step_sine > max_step_sine) continue;
    const bool smooth = A.normal.dot(B.normal) >= cos_concave;
    const bool convex = (A.normal - B.normal).dot(d) > 0.0;
    if (smooth || convex) segments.Union(a, b);
  }
  std::vector<int> root(n);
  for (size_t i = 0; i < n; ++i) root[i] = segments.Find(patch[i]);
  return AbsorbFragments(g, std::move(root), params);
}

// The smallest distance between a point of `a` and one of `b`, if at most
// `limit`; otherwise some value above `limit`.
double Gap(const std::vector<Point>& a, const std::vector<Point>& b,
           double limit) {
  if (a.empty() || b.empty() || !(limit > 0.0)) {
    return std::numeric_limits<double>::infinity();
  }
  const std::vector<Point>& small = a.size() <= b.size() ? a : b;
  const std::vector<Point>& large = a.size() <= b.size() ? b : a;
  auto key = [limit](const Point& p) {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / limit)),
                           static_cast<int>(std::floor(p.y() / limit)),
                           static_cast<int>(std::floor(p.z() / limit)));
  };
  auto hash = [](const Eigen::Vector3i& k) {
    return (static_cast<uint64_t>(static_cast<uint32_t>(k.x())) * 73856093u) ^
           (static_cast<uint64_t>(static_cast<uint32_t>(k.y())) * 19349663u) ^
           (static_cast<uint64_t>(static_cast<uint32_t>(k.z())) * 83492791u);
  };
  std::unordered_map<uint64_t, std::vector<int>> cells;
  for (size_t i = 0; i < small.size(); ++i) {
    cells[hash(key(small[i]))].push_back(static_cast<int>(i));
  }
  double best2 = std::numeric_limits<double>::infinity();
  for (const Point& p : large) {
    const Eigen::Vector3i k = key(p);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells.find(hash(k + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells.end()) continue;
          for (int i : it->second) {
            best2 = std::min(best2,
                             (small[static_cast<size_t>(i)] - p).squaredNorm());
          }
        }
      }
    }
  }
  return std::sqrt(best2);
}

// Step 5: parts that are no objects of their own. A segment that does not
// stand on the table (its lowest points are higher than support_height) is
// held up by something. It joins a larger segment that reaches lower and
// that it touches (linked in the graph) when that one's surface at the contact
// does not face up (a handle on a mug's side, a cap on a bottle's shoulder), or
// when its centroid lies inside the volume the larger one occupies: its upright
// box, extended away from the sensor by its width, since the hidden back of a
// round object is about as deep as it is wide (the inside of a mug seen over
// the rim). An object resting on the top face of another (stacked boxes) meets
// neither test and stays apart. `label` holds the segment of each graph node;
// changed in place.
bool LinkPartsOnce(const Graph& g, const TablePlane& table,
                   const DetectionParams& params, std::vector<int>& label) {
  const size_t n = g.nodes.size();
  struct Segment {
    double count = 0.0;
    std::vector<double> heights;
    double low = 0.0;      // 5th percentile height
    double top = 0.0;      // 95th percentile height
    double highest = 0.0;  // of its nodes
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::vector<Point> points;
    OrientedBox box;
  };
  std::unordered_map<int, Segment> segments;
  for (size_t i = 0; i < n; ++i) {
    if (label[i] < 0) continue;
    Segment& s = segments[label[i]];
    s.count += g.nodes[i].count;
    s.heights.push_back(table.Height(g.nodes[i].p));
    s.sum += g.nodes[i].count * g.nodes[i].p;
    s.points.push_back(g.nodes[i].p);
  }
  if (segments.size() < 2) return false;
  for (auto& [id, s] : segments) {
    std::vector<double>& h = s.heights;
    const size_t lo = h.size() / 20;
    std::nth_element(h.begin(), h.begin() + static_cast<long>(lo), h.end());
    s.low = h[lo];
    const size_t hi = h.size() - 1 - lo;
    std::nth_element(h.begin(), h.begin() + static_cast<long>(hi), h.end());
    s.top = h[hi];
    s.highest = *std::max_element(h.begin(), h.end());
    auto box = ComputeUprightBox(s.points, table.normal);
    if (box.ok()) s.box = *box;
  }
  // Touching segments, with the boundary's length and the second segment's
  // normals along it.
  struct Contact {
    int length = 0;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  };
  std::map<std::pair<int, int>, Contact> touching;
  for (const Edge& e : g.edges) {
    const int a = label[static_cast<size_t>(e.a)];
    const int b = label[static_cast<size_t>(e.b)];
    if (a < 0 || b < 0 || a == b) continue;
    Contact& ab = touching[{a, b}];
    ++ab.length;
    ab.normal += g.nodes[static_cast<size_t>(e.b)].n;
    Contact& ba = touching[{b, a}];
    ++ba.length;
    ba.normal += g.nodes[static_cast<size_t>(e.a)].n;
  }
  // A face within 45 degrees of horizontal carries what rests on it.
  const double cos_support = Cos(45.0);
  // Is p inside `box` extended away from the sensor by the box's width?
  auto inside_volume = [&](const OrientedBox& box, const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = box.pose.inverse() * p;
    const Eigen::Vector3d half = 0.5 * box.dimensions;
    if (std::abs(q.z()) > half.z()) return false;
    // Away from the sensor, in the box frame's xy plane.
    Eigen::Vector3d away = box.pose.inverse().linear() * box.center();
    away.z() = 0.0;
    if (away.norm() < 1e-9) return false;
    away.normalize();
    const Eigen::Vector2d across(-away.y(), away.x());
    const Eigen::Vector2d flat(q.x(), q.y());
    const double width = std::max(box.dimensions.x(), box.dimensions.y());
    // Extent of the box along `away` and `across`.
    const double reach_away =
        half.x() * std::abs(away.x()) + half.y() * std::abs(away.y());
    const double reach_across =
        half.x() * std::abs(across.x()) + half.y() * std::abs(across.y());
    const double along = flat.dot(Eigen::Vector2d(away.x(), away.y()));
    return std::abs(flat.dot(across)) <= reach_across && along >= -reach_away &&
           along <= reach_away + width;
  };
  std::vector<std::pair<double, int>> order;
  for (const auto& [id, s] : segments) order.push_back({s.count, id});
  std::sort(order.begin(), order.end());
  std::unordered_map<int, int> joined;  // part -> holder
  auto final_of = [&](int id) {
    while (joined.count(id)) id = joined[id];
    return id;
  };
  for (const auto& [count, id] : order) {
    const Segment& s = segments[id];
    if (s.low <= params.support_height) continue;
    const Eigen::Vector3d centroid = s.sum / s.count;
    int holder = -1, best = 0;
    for (auto it = touching.lower_bound({id, std::numeric_limits<int>::min()});
         it != touching.end() && it->first.first == id; ++it) {
      const Segment& other = segments[it->first.second];
      const Contact& contact = it->second;
      // The holder is larger and reaches lower: it carries the part, not
      // the other way round.
      if (other.count <= s.count || other.low >= s.low) continue;
      const bool supports =
          contact.normal.squaredNorm() > 0.0 &&
          contact.normal.normalized().dot(table.normal) >= cos_support;
      if ((!supports || inside_volume(other.box, centroid)) &&
          contact.length > best) {
        best = contact.length;
        holder = it->first.second;
      }
    }
    // A part that touches nothing it could hang from may still be held
    // across a gap: the band of missing depth along an occluding edge (a
    // bottle's handle seen behind its neck). It joins the nearest larger
    // segment that reaches lower, holds its centroid in its volume and
    // reaches as high as the part does (an occluded object, seen over what
    // hides it, rises higher), if the gap is at most part_gap.
    if (holder < 0 && params.part_gap > 0.0) {
      const double gap = params.part_gap * centroid.norm();
      double nearest = std::numeric_limits<double>::infinity();
      for (const auto& [other_id, other] : segments) {
        if (other_id == id || other.count <= s.count || other.low >= s.low ||
            other.highest < s.top || !inside_volume(other.box, centroid)) {
          continue;
        }
        const double d = Gap(s.points, other.points, gap);
        if (d <= gap && d < nearest) {
          nearest = d;
          holder = other_id;
        }
      }
    }
    if (holder >= 0) joined[id] = holder;
  }
  if (joined.empty()) return false;
  for (size_t i = 0; i < n; ++i) {
    if (label[i] >= 0) label[i] = final_of(label[i]);
  }
  return true;
}

// A part may touch only another part (a handle on the inside of a mug):
// passes repeat, on the merged segments, until nothing joins.
void LinkParts(const Graph& g, const TablePlane& table,
               const DetectionParams& params, std::vector<int>& label) {
  for (int pass = 0; pass < 4 && LinkPartsOnce(g, table, params, label);
       ++pass) {
  }
}

}  // namespace

double DepthNoise(double range) {
  const double d = range - 0.4;
  return 0.0012 + 0.0019 * d * d;
}

Status ValidateDetectionParams(const DetectionParams& p) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  auto angle = [](double v) { return std::isfinite(v) && v > 0.0 && v < 90.0; };
  if (!non_negative(p.min_range) || !positive(p.max_range) ||
      p.max_range <= p.min_range) {
    return InvalidArgumentError(
        "min_range, max_range: need 0 <= min_range < max_range");
  }
  if (p.cell_size < 1 || p.cell_size > 16) {
    return InvalidArgumentError("cell_size: must be in 1..16");
  }
  if (p.link_window < 1 || p.link_window > 8) {
    return InvalidArgumentError("link_window: must be in 1..8");
  }
  if (p.normal_step < 1 || p.normal_step > 16) {
    return InvalidArgumentError("normal_step: must be in 1..16");
  }
  if (!positive(p.max_depth_change)) {
    return InvalidArgumentError("max_depth_change: must be positive");
  }
  if (!positive(p.voxel_size)) {
    return InvalidArgumentError("voxel_size: must be positive");
  }
  if (!positive(p.normal_radius)) {
    return InvalidArgumentError("normal_radius: must be positive");
  }
  if (!angle(p.plane_angle_deg)) {
    return InvalidArgumentError("plane_angle_deg: must be in (0, 90)");
  }
  if (!positive(p.plane_distance)) {
    return InvalidArgumentError("plane_distance: must be positive");
  }
  if (p.ransac_iterations < 1) {
    return InvalidArgumentError("ransac_iterations: must be at least 1");
  }
  if (p.min_table_nodes < 3) {
    return InvalidArgumentError("min_table_nodes: must be at least 3");
  }
  if (p.up && (!p.up->allFinite() || p.up->norm() < 1e-9)) {
    return InvalidArgumentError("up: must be a finite non-zero vector");
  }
  if (!angle(p.max_table_tilt_deg)) {
    return InvalidArgumentError("max_table_tilt_deg: must be in (0, 90)");
  }
  if (!non_negative(p.min_height) || !positive(p.max_height) ||
      p.max_height <= p.min_height) {
    return InvalidArgumentError(
        "min_height, max_height: need 0 <= min_height < max_height");
  }
  if (!non_negative(p.hull_margin)) {
    return InvalidArgumentError("hull_margin: must be non-negative");
  }
  if (!positive(p.cluster_distance)) {
    return InvalidArgumentError("cluster_distance: must be positive");
  }
  if (!angle(p.smoothness_angle_deg)) {
    return InvalidArgumentError("smoothness_angle_deg: must be in (0, 90)");
  }
  if (!angle(p.patch_angle_deg)) {
    return InvalidArgumentError("patch_angle_deg: must be in (0, 90)");
  }
  if (!non_negative(p.color_distance)) {
    return InvalidArgumentError("color_distance: must be non-negative");
  }
  if (!angle(p.concavity_tolerance_deg)) {
    return InvalidArgumentError("concavity_tolerance_deg: must be in (0, 90)");
  }
  if (!angle(p.boundary_continuity_deg)) {
    return InvalidArgumentError("boundary_continuity_deg: must be in (0, 90)");
  }
  if (!positive(p.boundary_band)) {
    return InvalidArgumentError("boundary_band: must be positive");
  }
  if (!non_negative(p.min_object_height) ||
      p.min_object_height < p.min_height) {
    return InvalidArgumentError(
        "min_object_height: must be at least min_height");
  }
  if (!non_negative(p.min_object_width)) {
    return InvalidArgumentError("min_object_width: must be non-negative");
  }
  if (!non_negative(p.min_part_width)) {
    return InvalidArgumentError("min_part_width: must be non-negative");
  }
  if (!non_negative(p.support_height)) {
    return InvalidArgumentError("support_height: must be non-negative");
  }
  if (p.viewpoint && !p.viewpoint->allFinite()) {
    return InvalidArgumentError("viewpoint: must be finite");
  }
  if (!non_negative(p.part_gap)) {
    return InvalidArgumentError("part_gap: must be non-negative");
  }
  if (p.min_object_points < 1) {
    return InvalidArgumentError("min_object_points: must be at least 1");
  }
  return OkStatus();
}

namespace {

// The scene moved so that the sensor is at the origin, and the parameters
// for it; nullopt when params.viewpoint is unset or already the origin.
std::optional<std::pair<PointCloud, DetectionParams>> AtViewpoint(
    const PointCloud& scene, const DetectionParams& params) {
  if (!params.viewpoint || params.viewpoint->squaredNorm() == 0.0) {
    return std::nullopt;
  }
  std::pair<PointCloud, DetectionParams> out(scene, params);
  for (Point& p : out.first.points) p -= *params.viewpoint;
  out.second.viewpoint.reset();
  return out;
}

// Moves a table found at the viewpoint back into the scene's frame.
void MoveBack(const Eigen::Vector3d& viewpoint, TablePlane& table) {
  table.offset -= table.normal.dot(viewpoint);
  table.pose.translation() += viewpoint;
}

Status ValidateScene(const PointCloud& scene, const DetectionParams& params) {
  RETURN_IF_ERROR(ValidateDetectionParams(params));
  if (scene.has_colors() && scene.colors.size() != scene.size()) {
    return InvalidArgumentError("colors: not one per point");
  }
  if (scene.has_labels() && scene.labels.size() != scene.size()) {
    return InvalidArgumentError("labels: not one per point");
  }
  return OkStatus();
}

}  // namespace

StatusOr<PointsAboveTable> FindPointsAboveTable(const PointCloud& scene,
                                                const DetectionParams& params) {
  RETURN_IF_ERROR(ValidateScene(scene, params));
  if (auto moved = AtViewpoint(scene, params)) {
    ASSIGN_OR_RETURN(PointsAboveTable out,
                     FindPointsAboveTable(moved->first, moved->second));
    MoveBack(*params.viewpoint, out.table);
    return out;
  }
  size_t valid = 0;
  const NodeSet set = scene.is_organized()
                          ? OrganizedNodes(scene, params, &valid)
                          : VoxelNodes(scene, params, &valid);
  PointsAboveTable out;
  ASSIGN_OR_RETURN(TableFit fit, FindTable(set, params));
  out.table = std::move(fit.table);
  const Eigen::Isometry3d X_TS = out.table.pose.inverse();
  for (size_t i = 0; i < scene.size(); ++i) {
    double r = 0.0;
    const Point& p = scene.points[i];
    if (!InRange(p, params, &r)) continue;
    const double h = out.table.Height(p);
    if (std::abs(h) <= PlaneTolerance(params, r)) ++out.table.inliers;
    if (h <= params.min_height || h >= params.max_height) continue;
    const Eigen::Vector3d q = X_TS * p;
    if (!InsideHull(out.table.hull, q.head<2>(), params.hull_margin)) continue;
    out.indices.push_back(static_cast<int>(i));
  }
  return out;
}

StatusOr<SceneDetection> DetectObjects(const PointCloud& scene,
                                       const DetectionParams& params) {
  RETURN_IF_ERROR(ValidateScene(scene, params));
  if (auto moved = AtViewpoint(scene, params)) {
    ASSIGN_OR_RETURN(SceneDetection out,
                     DetectObjects(moved->first, moved->second));
    const Eigen::Vector3d& v = *params.viewpoint;
    MoveBack(v, out.table);
    for (DetectedObject& o : out.objects) {
      for (Point& p : o.points.points) p += v;
      o.box.pose.translation() += v;
      o.centroid += v;
    }
    return out;
  }
  SceneDetection result;
  Stopwatch watch;
  // 1. Nodes and normals.
  const NodeSet set = scene.is_organized()
                          ? OrganizedNodes(scene, params, &result.valid_points)
                          : VoxelNodes(scene, params, &result.valid_points);
  result.timings.filter = watch.Lap();

  // 2. The table.
  ASSIGN_OR_RETURN(TableFit fit, FindTable(set, params));
  result.table = std::move(fit.table);
  const TablePlane& table = result.table;
  const Eigen::Isometry3d X_TS = table.pose.inverse();
  result.timings.plane = watch.Lap();

  // 3. Candidates above the table, clusters, refinement.
  // 1 ("solid"): above min_object_height; 2 ("low"): above min_height, or
  // nearer the plane but not on the table surface (the bottom inside a pot,
  // the crease at an object's base). Low nodes join objects but never make
  // one: noise and the shadows next to objects make low islands.
  std::vector<char> candidate(set.nodes.size(), 0);
  for (size_t i = 0; i < set.nodes.size(); ++i) {
    const Node& n = set.nodes[i];
    if (n.count == 0) continue;
    const double h = table.Height(n.p);
    if (h >= params.max_height) continue;
    if (h <= params.min_height && (h <= 0.0 || fit.on_table[i])) continue;
    const Eigen::Vector3d q = X_TS * n.p;
    if (!InsideHull(table.hull, q.head<2>(), params.hull_margin)) continue;
    candidate[i] = h > params.min_object_height ? 1 : 2;
  }
  const std::vector<Edge> edges = set.organized
                                      ? OrganizedEdges(set, candidate, params)
                                      : RadiusEdges(set, candidate, params);
  const Graph graph = BuildGraph(set, candidate, edges, params);
  std::vector<int> local_label = SegmentNodes(graph, params);
  if (params.link_parts) LinkParts(graph, table, params, local_label);
  std::vector<int> node_label(set.nodes.size(), -1);
  for (size_t k = 0; k < local_label.size(); ++k) {
    if (local_label[k] >= 0) {
      node_label[static_cast<size_t>(graph.global[k])] = local_label[k];
    }
  }
  result.timings.clusters = watch.Lap();

  // 4. Input points to segments. An organized pixel takes the segment of
  // the nearest labelled node of its own or a neighbouring block (so pixels
  // left out of their block's foreground still find their surface), if it
  // is itself above the table.
  std::vector<int> point_label(scene.size(), -1);
  size_t on_table = 0;
  if (set.organized) {
    const int cs = params.cell_size;
    const int W = static_cast<int>(scene.width);
    const int H = static_cast<int>(scene.height);
    const int GW = set.grid_width, GH = set.grid_height;
    // Nodes with a labelled node in their 3 x 3 neighbourhood: only their
    // pixels can be an object's.
    std::vector<char> near(set.nodes.size(), 0);
    for (int v = 0; v < GH; ++v) {
      for (int u = 0; u < GW; ++u) {
        if (node_label[static_cast<size_t>(v * GW + u)] < 0) continue;
        for (int dv = -1; dv <= 1; ++dv) {
          for (int du = -1; du <= 1; ++du) {
            const int uu = u + du, vv = v + dv;
            if (uu < 0 || vv < 0 || uu >= GW || vv >= GH) continue;
            near[static_cast<size_t>(vv * GW + uu)] = 1;
          }
        }
      }
    }
    for (size_t i = 0; i < set.nodes.size(); ++i) {
      if (fit.on_table[i]) on_table += static_cast<size_t>(set.nodes[i].count);
    }
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x) {
        const int u = x / cs, v = y / cs;
        if (!near[static_cast<size_t>(v * GW + u)]) continue;
        const size_t i = static_cast<size_t>(y) * static_cast<size_t>(W) +
                         static_cast<size_t>(x);
        double r = 0.0;
        const Point& p = scene.points[i];
        if (!InRange(p, params, &r)) continue;
        const double h = table.Height(p);
        if (h <= 0.0 || h >= params.max_height) continue;
        // Near the plane only where the pixel's own node is an object's.
        if (h <= params.min_height &&
            node_label[static_cast<size_t>(v) * static_cast<size_t>(GW) +
                       static_cast<size_t>(u)] < 0) {
          continue;
        }
        int best = -1;
        double best_d2 = std::numeric_limits<double>::infinity();
        for (int dv = -1; dv <= 1; ++dv) {
          for (int du = -1; du <= 1; ++du) {
            const int uu = u + du, vv = v + dv;
            if (uu < 0 || vv < 0 || uu >= GW || vv >= GH) continue;
            const size_t k = static_cast<size_t>(vv) * static_cast<size_t>(GW) +
                             static_cast<size_t>(uu);
            if (node_label[k] < 0) continue;
            const double d2 = (set.nodes[k].p - p).squaredNorm();
            if (d2 < best_d2) {
              best_d2 = d2;
              best = node_label[k];
            }
          }
        }
        const double tol = ClusterTolerance(params, r);
        if (best >= 0 && best_d2 <= tol * tol) point_label[i] = best;
      }
    }
  } else {
    for (size_t i = 0; i < scene.size(); ++i) {
      const int node = set.node_of_point[i];
      if (node < 0) continue;
      const Point& p = scene.points[i];
      const double h = table.Height(p);
      if (std::abs(h) <=
          PlaneTolerance(params, set.nodes[static_cast<size_t>(node)].range)) {
        ++on_table;
      }
      if (h <= params.min_height || h >= params.max_height) continue;
      point_label[i] = node_label[static_cast<size_t>(node)];
    }
  }
  result.table.inliers = on_table;

  // 5. Objects.
  std::unordered_map<int, size_t> slot;
  std::vector<std::vector<int>> members;
  for (size_t i = 0; i < scene.size(); ++i) {
    const int l = point_label[i];
    if (l < 0) continue;
    auto [it, inserted] = slot.emplace(l, members.size());
    if (inserted) members.emplace_back();
    members[it->second].push_back(static_cast<int>(i));
  }
  std::sort(members.begin(), members.end(),
            [](const std::vector<int>& a, const std::vector<int>& b) {
              return a.size() != b.size() ? a.size() > b.size() : a[0] < b[0];
            });
  for (std::vector<int>& indices : members) {
    if (static_cast<int>(indices.size()) < params.min_object_points) break;
    DetectedObject object;
    object.points = Select(scene, indices);
    object.points.labels.clear();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const Point& p : object.points.points) sum += p;
    object.centroid = sum / static_cast<double>(object.points.size());
    ASSIGN_OR_RETURN(object.box,
                     ComputeUprightBox(object.points.points, table.normal));
    object.indices = std::move(indices);
    result.objects.push_back(std::move(object));
  }
  result.timings.objects = watch.Lap();
  return result;
}

}  // namespace engram::perception
