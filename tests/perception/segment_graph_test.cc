// The segment graph: the nodes above the table are its candidates, and its
// links join the nodes of one box (its faces touch) but never two boxes
// standing apart, on the organized and the voxel path.
#include "perception/segment_graph.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <vector>

#include "perception/union_find.h"
#include "tests/perception/rendered_table_scene.h"
#include "tests/testing/status_matchers.h"

namespace engram::perception::detection {
namespace {

using testing::RenderTableScene;
using testing::TableBox;
using testing::TableScene;

struct Built {
  NodeSet set;
  TablePlane table;
  std::vector<char> candidate;
  Graph graph;
};

Built Build(const PointCloud& cloud, const DetectionParams& params) {
  Built b;
  size_t valid = 0;
  b.set = ComputeNodes(cloud, params, &valid);
  StatusOr<TableFit> fit = FindTable(b.set, params);
  EXPECT_OK(fit);
  if (!fit.ok()) return b;
  b.table = fit->table;
  b.candidate = MarkCandidates(b.set, b.table, fit->on_table, params);
  b.graph = BuildSegmentGraph(b.set, b.candidate, params);
  return b;
}

// Two boxes 20 cm apart: which box (-1 left, +1 right) a graph node is on,
// by its position along the table's x axis, given in the camera frame.
int SideOf(const TableScene& scene, const Node& n) {
  return (scene.X_TC * n.p).x() < 0.0 ? -1 : 1;
}

// Checks the graph's adjacency and returns its connected components' roots
// per graph node.
std::vector<int> Components(const Graph& g) {
  const size_t n = g.nodes.size();
  EXPECT_EQ(g.solid.size(), n);
  EXPECT_EQ(g.global.size(), n);
  EXPECT_EQ(g.offsets.size(), n + 1);
  EXPECT_EQ(g.neighbours.size(), 2 * g.edges.size());
  std::set<std::pair<int, int>> adjacent;
  for (size_t i = 0; i < n; ++i) {
    for (int k = g.offsets[i]; k < g.offsets[i + 1]; ++k) {
      adjacent.insert(
          {static_cast<int>(i), g.neighbours[static_cast<size_t>(k)]});
    }
  }
  UnionFind uf(n);
  for (const Edge& e : g.edges) {
    EXPECT_NE(e.a, e.b);
    EXPECT_TRUE(adjacent.count({e.a, e.b}) && adjacent.count({e.b, e.a}));
    uf.Union(e.a, e.b);
  }
  std::vector<int> root(n);
  for (size_t i = 0; i < n; ++i) root[i] = uf.Find(static_cast<int>(i));
  return root;
}

void ExpectOneComponentPerBox(const TableScene& scene, const Built& b,
                              const DetectionParams& params) {
  const Graph& g = b.graph;
  ASSERT_GT(g.nodes.size(), 200u);
  // The graph's nodes are the candidates, renumbered.
  size_t candidates = 0;
  for (char c : b.candidate) candidates += c != 0 ? 1 : 0;
  EXPECT_EQ(g.nodes.size(), candidates);
  for (size_t k = 0; k < g.nodes.size(); ++k) {
    const size_t i = static_cast<size_t>(g.global[k]);
    EXPECT_EQ(g.nodes[k].p, b.set.nodes[i].p);
    EXPECT_EQ(g.solid[k], b.candidate[i] == 1 ? 1 : 0);
  }
  // Links stay within the cluster tolerance and never cross between boxes.
  for (const Edge& e : g.edges) {
    const Node& na = g.nodes[static_cast<size_t>(e.a)];
    const Node& nb = g.nodes[static_cast<size_t>(e.b)];
    EXPECT_LE((na.p - nb.p).norm(),
              ClusterTolerance(params, std::max(na.range, nb.range)) + 1e-12);
    EXPECT_EQ(SideOf(scene, na), SideOf(scene, nb));
  }
  // Each box's solid nodes (its faces, which touch along its edges) are
  // nearly all one component; a few on faces seen at a grazing angle, where
  // the nodes lie farther apart than the cluster tolerance, are not.
  const std::vector<int> root = Components(g);
  std::map<int, std::map<int, int>> roots_of_side;
  for (size_t k = 0; k < g.nodes.size(); ++k) {
    if (g.solid[k]) ++roots_of_side[SideOf(scene, g.nodes[k])][root[k]];
  }
  ASSERT_EQ(roots_of_side.size(), 2u);
  for (const auto& [side, roots] : roots_of_side) {
    int total = 0, largest = 0;
    for (const auto& [r, count] : roots) {
      total += count;
      largest = std::max(largest, count);
    }
    EXPECT_GT(largest, 0.95 * total) << "box on side " << side;
  }
}

std::vector<TableBox> TwoBoxesApart() {
  return {{{0.08, 0.08, 0.10}, {-0.14, 0.0, 0.0}, 10},
          {{0.08, 0.08, 0.10}, {0.14, 0.0, 0.0}, 11}};
}

TEST(SegmentGraphTest, OrganizedLinksJoinABoxButNotTwoApart) {
  const TableScene scene = RenderTableScene(TwoBoxesApart());
  DetectionParams params;
  const Built b = Build(scene.cloud, params);
  EXPECT_TRUE(b.set.organized);
  ExpectOneComponentPerBox(scene, b, params);
}

TEST(SegmentGraphTest, RadiusLinksJoinABoxButNotTwoApart) {
  const TableScene scene = RenderTableScene(TwoBoxesApart(), 65.0);
  DetectionParams params;
  const Built b = Build(testing::Unorganized(scene.cloud), params);
  EXPECT_FALSE(b.set.organized);
  ExpectOneComponentPerBox(scene, b, params);
}

TEST(SegmentGraphTest, CandidatesAreAboveTheTableSolidWhenHigh) {
  const TableScene scene = RenderTableScene(TwoBoxesApart());
  DetectionParams params;
  const Built b = Build(scene.cloud, params);
  ASSERT_EQ(b.candidate.size(), b.set.nodes.size());
  int solid = 0;
  for (size_t i = 0; i < b.set.nodes.size(); ++i) {
    const Node& n = b.set.nodes[i];
    if (n.count == 0) {
      EXPECT_EQ(b.candidate[i], 0);
      continue;
    }
    const double h = b.table.Height(n.p);
    if (h > params.min_object_height && h < params.max_height) {
      EXPECT_EQ(b.candidate[i], 1) << "height " << h;
      ++solid;
    } else if (h <= 0.0) {
      EXPECT_EQ(b.candidate[i], 0) << "height " << h;
    } else if (b.candidate[i] != 0) {
      EXPECT_EQ(b.candidate[i], 2) << "height " << h;
    }
  }
  EXPECT_GT(solid, 200);
}

TEST(SegmentGraphTest, ClusterToleranceGrowsLinearlyBeyondAMetre) {
  DetectionParams params;
  EXPECT_DOUBLE_EQ(ClusterTolerance(params, 0.5), params.cluster_distance);
  EXPECT_DOUBLE_EQ(ClusterTolerance(params, 2.0),
                   2.0 * params.cluster_distance);
}

}  // namespace
}  // namespace engram::perception::detection
