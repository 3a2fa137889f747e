// Disjoint sets: unions join, representatives are shared within a set and
// differ between sets, and the larger set's representative stays.
#include "perception/union_find.h"

#include <gtest/gtest.h>

namespace engram::perception {
namespace {

TEST(UnionFindTest, EachElementStartsAlone) {
  UnionFind uf(4);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(uf.Find(i), i);
}

TEST(UnionFindTest, UnionsJoinSetsTransitively) {
  UnionFind uf(6);
  uf.Union(0, 1);
  uf.Union(2, 3);
  uf.Union(1, 3);
  EXPECT_EQ(uf.Find(0), uf.Find(2));
  EXPECT_EQ(uf.Find(1), uf.Find(3));
  EXPECT_NE(uf.Find(0), uf.Find(4));
  EXPECT_NE(uf.Find(4), uf.Find(5));
  uf.Union(3, 3);
  uf.Union(0, 2);  // already joined
  EXPECT_EQ(uf.Find(3), uf.Find(0));
}

TEST(UnionFindTest, TheLargerSetKeepsItsRepresentative) {
  UnionFind uf(5);
  uf.Union(3, 4);  // {3, 4}: representative 3
  uf.Union(3, 2);  // {2, 3, 4}: still 3
  EXPECT_EQ(uf.Find(2), 3);
  uf.Union(0, 2);  // {0} joins the larger set
  EXPECT_EQ(uf.Find(0), 3);
  uf.Union(1, 1);
  EXPECT_EQ(uf.Find(1), 1);
}

}  // namespace
}  // namespace engram::perception
