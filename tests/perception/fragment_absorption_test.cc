// Fragment absorption on hand-built graphs: small and narrow segments join
// the object they touch, isolated ones are dropped, touching fragments that
// together make an object are kept, and low nodes never make one.
#include "perception/fragment_absorption.h"

#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "tests/perception/hand_built_graph.h"

namespace engram::perception::detection {
namespace {

using testing::GraphSketch;
using testing::LabelsOf;

const Eigen::Vector3d kX(0.01, 0, 0), kY(0, 0.01, 0), kFacing(0, 0, -1);

TEST(FragmentAbsorptionTest, FragmentsJoinTheObjectTheyTouch) {
  GraphSketch s;
  // An object: 12 x 12 nodes 1 cm apart, 1 m ahead (144 points, 6.9 cm
  // wide).
  const int object = s.AddGrid({0, 0, 1}, kY, 12, kX, 12, kFacing);
  // A small fragment 1 cm beside it, and a narrow strip (no width) along
  // another side.
  const int small = s.AddGrid({0.12, 0, 1}, kY, 3, kX, 2, kFacing);
  const int strip = s.AddGrid({0, 0.12, 1}, kY, 1, Eigen::Vector3d(0.005, 0, 0),
                              120, kFacing);
  // A small fragment touching nothing.
  const int alone = s.AddGrid({0.5, 0.5, 1}, kY, 2, kX, 2, kFacing);
  DetectionParams params;
  const std::vector<int> label =
      AbsorbFragments(s.Build(0.015), s.segment, params);
  ASSERT_EQ(label.size(), s.nodes.size());
  const std::set<int> of_object = LabelsOf(s, label, object);
  ASSERT_EQ(of_object.size(), 1u);
  EXPECT_GE(*of_object.begin(), 0);
  EXPECT_EQ(LabelsOf(s, label, small), of_object);
  EXPECT_EQ(LabelsOf(s, label, strip), of_object);
  EXPECT_EQ(LabelsOf(s, label, alone), std::set<int>{-1});
}

TEST(FragmentAbsorptionTest, TouchingFragmentsThatMakeAnObjectAreKept) {
  GraphSketch s;
  // Two halves of 60 points each (fewer than min_object_points), touching:
  // together 120 points, 5.7 cm wide.
  const int left = s.AddGrid({1.0, 0, 1}, kY, 10, kX, 6, kFacing);
  const int right = s.AddGrid({1.06, 0, 1}, kY, 10, kX, 6, kFacing);
  // Two touching fragments that stay too small together.
  const int a = s.AddGrid({0, 0.5, 1}, kY, 3, kX, 3, kFacing);
  const int b = s.AddGrid({0.03, 0.5, 1}, kY, 3, kX, 3, kFacing);
  DetectionParams params;
  const std::vector<int> label =
      AbsorbFragments(s.Build(0.015), s.segment, params);
  const std::set<int> of_left = LabelsOf(s, label, left);
  ASSERT_EQ(of_left.size(), 1u);
  EXPECT_GE(*of_left.begin(), 0);
  EXPECT_EQ(LabelsOf(s, label, right), of_left);
  EXPECT_EQ(LabelsOf(s, label, a), std::set<int>{-1});
  EXPECT_EQ(LabelsOf(s, label, b), std::set<int>{-1});
}

TEST(FragmentAbsorptionTest, LowNodesNeverMakeAnObject) {
  GraphSketch s;
  // As large as an object, but of low nodes (near the table) only.
  const int low = s.AddGrid({0, 0, 1}, kY, 12, kX, 12, kFacing, false);
  DetectionParams params;
  const std::vector<int> label =
      AbsorbFragments(s.Build(0.015), s.segment, params);
  EXPECT_EQ(LabelsOf(s, label, low), std::set<int>{-1});
  // The same nodes solid are an object.
  std::fill(s.solid.begin(), s.solid.end(), 1);
  const std::vector<int> solid =
      AbsorbFragments(s.Build(0.015), s.segment, params);
  EXPECT_EQ(LabelsOf(s, solid, low), std::set<int>{low});
}

TEST(FragmentAbsorptionTest, ObjectsThatStandApartStayApart) {
  GraphSketch s;
  // Two objects side by side, touching along a column.
  const int one = s.AddGrid({0, 0, 1}, kY, 12, kX, 12, kFacing);
  const int two = s.AddGrid({0.12, 0, 1}, kY, 12, kX, 12, kFacing);
  DetectionParams params;
  const std::vector<int> label =
      AbsorbFragments(s.Build(0.015), s.segment, params);
  EXPECT_EQ(LabelsOf(s, label, one), std::set<int>{one});
  EXPECT_EQ(LabelsOf(s, label, two), std::set<int>{two});
}

}  // namespace
}  // namespace engram::perception::detection
