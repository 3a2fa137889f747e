// Patch segmentation on rendered boxes: the faces of one box become one
// segment (convex edges join), two boxes touching along a concave crease
// stay two, and without refinement they are one distance cluster.
#include "perception/patch_segmentation.h"

#include <gtest/gtest.h>

#include <map>
#include <vector>

#include "tests/perception/rendered_table_scene.h"
#include "tests/testing/status_matchers.h"

namespace engram::perception::detection {
namespace {

using testing::RenderTableScene;
using testing::TableBox;
using testing::TableScene;

// The segment each box's pixels mostly fall in, by the nodes of the graph:
// box label -> (segment -> points).
using Votes = std::map<uint32_t, std::map<int, int>>;

// Segments the objects of an organized `cloud` and counts, per box label,
// the points of the solid nodes of each segment.
Votes Segment(const PointCloud& cloud, const DetectionParams& params) {
  Votes votes;
  size_t valid = 0;
  const NodeSet set = OrganizedNodes(cloud, params, &valid);
  StatusOr<TableFit> fit = FindTable(set, params);
  EXPECT_OK(fit);
  if (!fit.ok()) return votes;
  const Graph g = BuildSegmentGraph(
      set, MarkCandidates(set, fit->table, fit->on_table, params), params);
  const std::vector<int> label = SegmentNodes(g, params);
  EXPECT_EQ(label.size(), g.nodes.size());
  const int cs = params.cell_size;
  for (size_t k = 0; k < g.nodes.size(); ++k) {
    if (!g.solid[k]) continue;
    // The label of the block's top-left valid pixel names the node's box.
    const int u = g.global[k] % set.grid_width;
    const int v = g.global[k] / set.grid_width;
    uint32_t box = 0;
    for (int y = v * cs; y < (v + 1) * cs && box == 0; ++y) {
      for (int x = u * cs; x < (u + 1) * cs && box == 0; ++x) {
        box = cloud.labels[static_cast<size_t>(y) * cloud.width +
                           static_cast<size_t>(x)];
      }
    }
    if (box > testing::kTableLabel) {
      votes[box][label[k]] += g.nodes[k].count;
    }
  }
  return votes;
}

// The segment holding most of the box's points (-1 for none) and the
// fraction of them it holds.
std::pair<int, double> Majority(const std::map<int, int>& segments) {
  int best = -1, most = 0, total = 0;
  for (const auto& [segment, points] : segments) {
    total += points;
    if (points > most) {
      most = points;
      best = segment;
    }
  }
  return {best, total > 0 ? static_cast<double>(most) / total : 0.0};
}

TEST(PatchSegmentationTest, TheFacesOfOneBoxAreOneSegment) {
  const TableScene scene =
      RenderTableScene({{{0.10, 0.08, 0.12}, {0.0, 0.0, 0.0}, 10}});
  DetectionParams params;
  const Votes votes = Segment(scene.cloud, params);
  ASSERT_EQ(votes.count(10), 1u);
  const auto [segment, fraction] = Majority(votes.at(10));
  EXPECT_GE(segment, 0);
  EXPECT_GT(fraction, 0.97);
}

// A tall box and a low one touching its side, 2 cm further forward: the
// low box's top meets the tall box's side in a concave crease.
std::vector<TableBox> TouchingBoxes() {
  return {{{0.08, 0.08, 0.12}, {-0.30, 0.0, 0.0}, 10},
          {{0.08, 0.08, 0.06}, {-0.22, -0.02, 0.0}, 11}};
}

TEST(PatchSegmentationTest, BoxesTouchingAlongAConcaveCreaseStayApart) {
  const TableScene scene = RenderTableScene(TouchingBoxes());
  DetectionParams params;
  const Votes votes = Segment(scene.cloud, params);
  ASSERT_EQ(votes.count(10), 1u);
  ASSERT_EQ(votes.count(11), 1u);
  const auto [tall, tall_fraction] = Majority(votes.at(10));
  const auto [low, low_fraction] = Majority(votes.at(11));
  ASSERT_GE(tall, 0);
  ASSERT_GE(low, 0);
  EXPECT_NE(tall, low);
  EXPECT_GT(tall_fraction, 0.9);
  EXPECT_GT(low_fraction, 0.9);
}

TEST(PatchSegmentationTest, WithoutRefinementTouchingBoxesAreOneCluster) {
  const TableScene scene = RenderTableScene(TouchingBoxes());
  DetectionParams params;
  params.refine = false;
  const Votes votes = Segment(scene.cloud, params);
  ASSERT_EQ(votes.count(10), 1u);
  ASSERT_EQ(votes.count(11), 1u);
  const auto [tall, tall_fraction] = Majority(votes.at(10));
  const auto [low, low_fraction] = Majority(votes.at(11));
  EXPECT_GE(tall, 0);
  EXPECT_EQ(tall, low);
  EXPECT_GT(tall_fraction, 0.99);
  EXPECT_GT(low_fraction, 0.99);
}

}  // namespace
}  // namespace engram::perception::detection
