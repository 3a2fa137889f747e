// Disjoint sets over 0..n-1 (union by size, path halving): the connected
// components that every grouping step of scene detection (planar regions,
// patches, segments) is built from.
//
// Not thread-safe: Find compresses paths, so even lookups write.
#ifndef ENGRAM_PERCEPTION_UNION_FIND_H_
#define ENGRAM_PERCEPTION_UNION_FIND_H_

#include <cstddef>
#include <numeric>
#include <utility>
#include <vector>

namespace engram::perception {

/// Elements are 0..n-1; each starts in a set of its own.
class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n), size_(n, 1) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  /// The representative of i's set. @pre 0 <= i < n.
  int Find(int i) {
    while (parent_[static_cast<size_t>(i)] != i) {
      const size_t k = static_cast<size_t>(i);
      parent_[k] = parent_[static_cast<size_t>(parent_[k])];
      i = parent_[k];
    }
    return i;
  }
  /// Joins the sets of a and b; the larger set's representative stays.
  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return;
    if (size_[static_cast<size_t>(a)] < size_[static_cast<size_t>(b)]) {
      std::swap(a, b);
    }
    parent_[static_cast<size_t>(b)] = a;
    size_[static_cast<size_t>(a)] += size_[static_cast<size_t>(b)];
  }

 private:
  std::vector<int> parent_;
  std::vector<int> size_;
};

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_UNION_FIND_H_
