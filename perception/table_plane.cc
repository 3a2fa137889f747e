#include "perception/table_plane.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <utility>

#include "common/random.h"
#include "perception/detection_nodes.h"
#include "perception/oriented_box.h"
#include "perception/union_find.h"

namespace engram::perception::detection {

double PlaneTolerance(const DetectionParams& params, double range) {
  return params.plane_distance * std::max(1.0, NoiseScale(range));
}

namespace {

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

}  // namespace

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

}  // namespace engram::perception::detection
