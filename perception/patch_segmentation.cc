#include "perception/patch_segmentation.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "perception/fragment_absorption.h"
#include "perception/union_find.h"

namespace engram::perception::detection {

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
  // 4. Fragments join their neighbours.
  std::vector<int> root(n);
  for (size_t i = 0; i < n; ++i) root[i] = segments.Find(patch[i]);
  return AbsorbFragments(g, std::move(root), params);
}

}  // namespace engram::perception::detection
