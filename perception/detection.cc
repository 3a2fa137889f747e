#include "perception/detection.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <utility>

#include "perception/detection_nodes.h"
#include "perception/part_linking.h"
#include "perception/patch_segmentation.h"
#include "perception/segment_graph.h"
#include "perception/table_plane.h"

namespace engram::perception {

using detection::ClusterTolerance;
using detection::ComputeNodes;
using detection::Graph;
using detection::InRange;
using detection::InsideHull;
using detection::NodeSet;
using detection::PlaneTolerance;
using detection::TableFit;

namespace {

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
  const NodeSet set = ComputeNodes(scene, params, &valid);
  PointsAboveTable out;
  ASSIGN_OR_RETURN(TableFit fit, detection::FindTable(set, params));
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
  const NodeSet set = ComputeNodes(scene, params, &result.valid_points);
  result.timings.filter = watch.Lap();

  // 2. The table.
  ASSIGN_OR_RETURN(TableFit fit, detection::FindTable(set, params));
  result.table = std::move(fit.table);
  const TablePlane& table = result.table;
  result.timings.plane = watch.Lap();

  // 3. Candidates above the table (perception/segment_graph.h), their
  // segments, the parts joined to what holds them.
  const std::vector<char> candidate =
      detection::MarkCandidates(set, table, fit.on_table, params);
  const Graph graph = detection::BuildSegmentGraph(set, candidate, params);
  std::vector<int> local_label = detection::SegmentNodes(graph, params);
  if (params.link_parts) {
    detection::LinkParts(graph, table, params, local_label);
  }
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
