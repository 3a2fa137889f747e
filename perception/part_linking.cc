#include "perception/part_linking.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <unordered_map>
#include <utility>

#include "perception/oriented_box.h"

namespace engram::perception::detection {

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

void LinkParts(const Graph& g, const TablePlane& table,
               const DetectionParams& params, std::vector<int>& label) {
  for (int pass = 0; pass < 4 && LinkPartsOnce(g, table, params, label);
       ++pass) {
  }
}

}  // namespace engram::perception::detection
