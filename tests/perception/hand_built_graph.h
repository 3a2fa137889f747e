// Segment graphs built by hand for the tests of the segmentation stages:
// nodes placed on grids, linked when closer than a distance, with the
// segment each node starts in.
//
// Test-only helper; plain functions, thread-safe.
#ifndef ENGRAM_TESTS_PERCEPTION_HAND_BUILT_GRAPH_H_
#define ENGRAM_TESTS_PERCEPTION_HAND_BUILT_GRAPH_H_

#include <Eigen/Core>
#include <set>
#include <vector>

#include "perception/segment_graph.h"

namespace engram::perception::testing {

/// Nodes under construction and the segment (a node index: the segment's
/// first node) each starts in.
struct GraphSketch {
  std::vector<detection::Node> nodes;
  std::vector<char> solid;
  std::vector<int> segment;

  /// Adds a segment of rows x cols nodes at origin + i * row_step +
  /// j * col_step, each of one point with normal `normal`; returns the
  /// segment (its first node's index).
  int AddGrid(const Eigen::Vector3d& origin, const Eigen::Vector3d& row_step,
              int rows, const Eigen::Vector3d& col_step, int cols,
              const Eigen::Vector3d& normal, bool is_solid = true) {
    const int first = static_cast<int>(nodes.size());
    AddToSegment(first, origin, row_step, rows, col_step, cols, normal,
                 is_solid);
    return first;
  }

  /// Adds nodes as AddGrid does, to the existing segment `id`.
  void AddToSegment(int id, const Eigen::Vector3d& origin,
                    const Eigen::Vector3d& row_step, int rows,
                    const Eigen::Vector3d& col_step, int cols,
                    const Eigen::Vector3d& normal, bool is_solid = true) {
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) {
        detection::Node n;
        n.p = origin + i * row_step + j * col_step;
        n.n = normal.normalized();
        n.range = n.p.norm();
        n.count = 1;
        nodes.push_back(n);
        solid.push_back(is_solid ? 1 : 0);
        segment.push_back(id);
      }
    }
  }

  /// The graph of the nodes, linking every pair closer than
  /// `link_distance`, with CSR adjacency.
  detection::Graph Build(double link_distance) const {
    detection::Graph g;
    g.nodes = nodes;
    g.solid = solid;
    const size_t n = nodes.size();
    for (size_t i = 0; i < n; ++i) {
      g.global.push_back(static_cast<int>(i));
      for (size_t j = i + 1; j < n; ++j) {
        if ((nodes[i].p - nodes[j].p).norm() < link_distance) {
          g.edges.push_back({static_cast<int>(i), static_cast<int>(j)});
        }
      }
    }
    g.offsets.assign(n + 1, 0);
    for (const detection::Edge& e : g.edges) {
      ++g.offsets[static_cast<size_t>(e.a) + 1];
      ++g.offsets[static_cast<size_t>(e.b) + 1];
    }
    for (size_t i = 0; i < n; ++i) g.offsets[i + 1] += g.offsets[i];
    g.neighbours.resize(2 * g.edges.size());
    std::vector<int> fill(g.offsets.begin(), g.offsets.end() - 1);
    for (const detection::Edge& e : g.edges) {
      g.neighbours[static_cast<size_t>(fill[static_cast<size_t>(e.a)]++)] = e.b;
      g.neighbours[static_cast<size_t>(fill[static_cast<size_t>(e.b)]++)] = e.a;
    }
    return g;
  }
};

/// The labels (a stage's output, one per node of `s`) of the nodes that
/// start in segment `id`.
inline std::set<int> LabelsOf(const GraphSketch& s,
                              const std::vector<int>& label, int id) {
  std::set<int> out;
  for (size_t i = 0; i < label.size(); ++i) {
    if (s.segment[i] == id) out.insert(label[i]);
  }
  return out;
}

}  // namespace engram::perception::testing

#endif  // ENGRAM_TESTS_PERCEPTION_HAND_BUILT_GRAPH_H_
