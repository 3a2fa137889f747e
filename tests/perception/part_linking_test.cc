// Part linking on hand-built graphs of a body standing on a table: a handle
// touching its side joins it, so does a part behind it across a gap within
// part_gap; a far part and a box stacked on its top stay apart.
#include "perception/part_linking.h"

#include <gtest/gtest.h>

#include <limits>
#include <set>
#include <vector>

#include "tests/perception/hand_built_graph.h"

namespace engram::perception::detection {
namespace {

using testing::GraphSketch;
using testing::LabelsOf;

// The sensor at the origin looks along +y; the table top is the plane
// z = -0.4 (height = z + 0.4). Nodes are 1 cm apart.
constexpr double kTableZ = -0.4;
const Eigen::Vector3d kX(0.01, 0, 0), kY(0, 0.01, 0), kZ(0, 0, 0.01);
const Eigen::Vector3d kFront(0, -1, 0), kUp(0, 0, 1);

TablePlane Table() {
  TablePlane t;
  t.normal = Eigen::Vector3d::UnitZ();
  t.offset = -kTableZ;
  t.pose.translation() = Eigen::Vector3d(0, 0.7, kTableZ);
  return t;
}

// A point `h` above the table.
Eigen::Vector3d At(double x, double y, double h) {
  return Eigen::Vector3d(x, y, kTableZ + h);
}

// The body: 8 x 8 cm, 15 cm high, its front face at y = 0.70 and its top
// seen behind it (216 nodes).
int AddBody(GraphSketch& s) {
  const int body = s.AddGrid(At(-0.04, 0.70, 0.0), kZ, 16, kX, 9, kFront);
  s.AddToSegment(body, At(-0.04, 0.71, 0.15), kY, 8, kX, 9, kUp);
  return body;
}

TEST(PartLinkingTest, AHandleOnTheSideJoinsAndAFarPartStaysApart) {
  GraphSketch s;
  const int body = AddBody(s);
  // A handle touching the body's side, 5 to 10 cm above the table.
  const int handle = s.AddGrid(At(0.05, 0.70, 0.05), kZ, 6, kX, 2, kFront);
  // The same 35 cm away.
  const int far = s.AddGrid(At(0.40, 0.70, 0.05), kZ, 6, kX, 2, kFront);
  const Graph g = s.Build(0.015);
  std::vector<int> label = s.segment;
  DetectionParams params;
  LinkParts(g, Table(), params, label);
  EXPECT_EQ(LabelsOf(s, label, body), std::set<int>{body});
  EXPECT_EQ(LabelsOf(s, label, handle), std::set<int>{body});
  EXPECT_EQ(LabelsOf(s, label, far), std::set<int>{far});
}

TEST(PartLinkingTest, APartBehindTheBodyJoinsAcrossASmallGap) {
  GraphSketch s;
  const int body = AddBody(s);
  // 2 cm behind the body's back, 10 to 14 cm high: no link reaches it,
  // but it lies within the body's volume and 2.2 cm from its top.
  const int part = s.AddGrid(At(-0.01, 0.80, 0.10), kZ, 5, kX, 3, kFront);
  const Graph g = s.Build(0.015);
  DetectionParams params;
  std::vector<int> label = s.segment;
  EXPECT_TRUE(LinkPartsOnce(g, Table(), params, label));
  EXPECT_EQ(LabelsOf(s, label, part), std::set<int>{body});
  // Without the gap rule it stays apart.
  params.part_gap = 0.0;
  label = s.segment;
  EXPECT_FALSE(LinkPartsOnce(g, Table(), params, label));
  EXPECT_EQ(LabelsOf(s, label, part), std::set<int>{part});
  // Nor does it join across a gap wider than part_gap (2 cm at 1 m, 1.7 cm
  // at this range).
  params.part_gap = 0.02;
  label = s.segment;
  EXPECT_FALSE(LinkPartsOnce(g, Table(), params, label));
}

TEST(PartLinkingTest, ABoxStackedOnTheTopStaysApart) {
  GraphSketch s;
  const int body = AddBody(s);
  // A box resting on the body's top: it touches only the top face, which
  // faces up, and rises above the body.
  const int stacked = s.AddGrid(At(-0.02, 0.72, 0.16), kZ, 5, kX, 5, kFront);
  const Graph g = s.Build(0.015);
  std::vector<int> label = s.segment;
  DetectionParams params;
  EXPECT_FALSE(LinkPartsOnce(g, Table(), params, label));
  EXPECT_EQ(LabelsOf(s, label, body), std::set<int>{body});
  EXPECT_EQ(LabelsOf(s, label, stacked), std::set<int>{stacked});
}

TEST(PartLinkingTest, GapIsTheSmallestDistanceWithinTheLimit) {
  std::vector<Point> a, b;
  for (int i = 0; i < 10; ++i) {
    a.push_back(Point(0.01 * i, 0, 1));
    b.push_back(Point(0.01 * i, 0.03, 1.04));
  }
  EXPECT_NEAR(Gap(a, b, 0.1), 0.05, 1e-12);
  EXPECT_GT(Gap(a, b, 0.04), 0.04);
  EXPECT_EQ(Gap(a, {}, 0.1), std::numeric_limits<double>::infinity());
  EXPECT_EQ(Gap(a, b, 0.0), std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace engram::perception::detection
