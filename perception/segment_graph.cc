#include "perception/segment_graph.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace engram::perception::detection {

double ClusterTolerance(const DetectionParams& params, double range) {
  return params.cluster_distance * std::max(1.0, range);
}

namespace {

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
  for (int i : ids) nodes.push_back(set.nodes[static_cast<size_t>(i)]);
  const NodeNeighbourhood tree(nodes);
  std::vector<int> neighbours;
  for (size_t k = 0; k < nodes.size(); ++k) {
    const Node& n = nodes[k];
    const double radius = ClusterTolerance(params, n.range);
    tree.RadiusSearch(n.p, radius, &neighbours);
    for (int j : neighbours) {
      if (static_cast<size_t>(j) > k)
        edges.push_back({ids[k], ids[static_cast<size_t>(j)]});
    }
  }
  return edges;
}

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

}  // namespace

std::vector<char> MarkCandidates(const NodeSet& set, const TablePlane& table,
                                 const std::vector<char>& on_table,
                                 const DetectionParams& params) {
  const Eigen::Isometry3d X_TS = table.pose.inverse();
  std::vector<char> candidate(set.nodes.size(), 0);
  for (size_t i = 0; i < set.nodes.size(); ++i) {
    const Node& n = set.nodes[i];
    if (n.count == 0) continue;
    const double h = table.Height(n.p);
    if (h >= params.max_height) continue;
    if (h <= params.min_height && (h <= 0.0 || on_table[i])) continue;
    const Eigen::Vector3d q = X_TS * n.p;
    if (!InsideHull(table.hull, q.head<2>(), params.hull_margin)) continue;
    candidate[i] = h > params.min_object_height ? 1 : 2;
  }
  return candidate;
}

Graph BuildSegmentGraph(const NodeSet& set, const std::vector<char>& candidate,
                        const DetectionParams& params) {
  const std::vector<Edge> edges = set.organized
                                      ? OrganizedEdges(set, candidate, params)
                                      : RadiusEdges(set, candidate, params);
  return BuildGraph(set, candidate, edges, params);
}

}  // namespace engram::perception::detection
