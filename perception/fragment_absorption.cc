#include "perception/fragment_absorption.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <utility>

#include "perception/union_find.h"

namespace engram::perception::detection {

std::vector<int> AbsorbFragments(const Graph& g, std::vector<int> root,
                                 const DetectionParams& params) {
  const size_t n = g.nodes.size();
  // Per segment: points, points of solid nodes, and the moments that give
  // its width.
  struct Stats {
    double count = 0.0;
    double solid = 0.0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sum_sq = Eigen::Matrix3d::Zero();
    void Add(const Stats& o) {
      count += o.count;
      solid += o.solid;
      sum += o.sum;
      sum_sq += o.sum_sq;
    }
    // Twice the standard deviation along the second principal axis: the
    // width of a flat strip, about 0.58 of a square's side.
    double Width() const {
      const Eigen::Vector3d mean = sum / count;
      const Eigen::Matrix3d cov = sum_sq / count - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(
          cov, Eigen::EigenvaluesOnly);
      return 2.0 * std::sqrt(std::max(0.0, solver.eigenvalues()(1)));
    }
  };
  std::vector<Stats> stats(n);
  for (size_t i = 0; i < n; ++i) {
    const Node& node = g.nodes[i];
    Stats& s = stats[static_cast<size_t>(root[i])];
    s.count += node.count;
    if (g.solid[i]) s.solid += node.count;
    s.sum += node.count * node.p;
    s.sum_sq += node.count * node.p * node.p.transpose();
  }
  const double min_points = params.min_object_points;
  auto is_object = [&](const Stats& s) {
    return s.solid >= min_points && s.Width() >= params.min_object_width;
  };
  // A segment narrower than min_part_width is no object of its own where
  // it touches one (a handle, a rim, a strip of a curved surface).
  auto stands_apart = [&](const Stats& s) {
    return is_object(s) && s.Width() >= params.min_part_width;
  };
  // Boundary lengths between segments, as sorted (segment, other) runs.
  std::vector<std::pair<int, int>> contacts;
  for (const Edge& e : g.edges) {
    const int a = root[static_cast<size_t>(e.a)];
    const int b = root[static_cast<size_t>(e.b)];
    if (a == b) continue;
    contacts.push_back({a, b});
    contacts.push_back({b, a});
  }
  std::sort(contacts.begin(), contacts.end());
  std::vector<std::pair<double, int>> fragments;
  // Whether each segment stands apart (kept up to date by root as
  // fragments join: a segment that stands apart stays so).
  std::vector<char> apart(n, 0);
  for (size_t r = 0; r < n; ++r) {
    if (root[r] != static_cast<int>(r)) continue;
    apart[r] = stands_apart(stats[r]) ? 1 : 0;
    if (!apart[r]) fragments.push_back({stats[r].count, static_cast<int>(r)});
  }
  std::sort(fragments.begin(), fragments.end());
  // Each fragment joins the segment that stands apart it shares the longest
  // boundary with, smallest fragment first; a fragment that touches only
  // fragments waits until one of them has joined a segment, so that
  // fragments never pile up into an object of their own beside one.
  UnionFind merged(n);
  std::vector<char> placed(fragments.size(), 0);
  std::vector<std::pair<int, int>> lengths;  // segment, boundary length
  for (bool progress = true; progress;) {
    progress = false;
    for (size_t f = 0; f < fragments.size(); ++f) {
      if (placed[f]) continue;
      const int r = fragments[f].second;
      const int self = merged.Find(r);
      lengths.clear();
      for (auto it = std::lower_bound(contacts.begin(), contacts.end(),
                                      std::make_pair(r, -1));
           it != contacts.end() && it->first == r; ++it) {
        const int other = merged.Find(it->second);
        if (other == self || !apart[static_cast<size_t>(other)]) continue;
        auto jt = std::find_if(lengths.begin(), lengths.end(),
                               [&](const auto& l) { return l.first == other; });
        if (jt == lengths.end()) {
          lengths.push_back({other, 1});
        } else {
          ++jt->second;
        }
      }
      if (lengths.empty()) continue;
      const int best = std::max_element(lengths.begin(), lengths.end(),
                                        [](const auto& x, const auto& y) {
                                          return x.second < y.second;
                                        })
                           ->first;
      Stats total = stats[static_cast<size_t>(self)];
      total.Add(stats[static_cast<size_t>(best)]);
      merged.Union(self, best);
      stats[static_cast<size_t>(merged.Find(self))] = total;
      apart[static_cast<size_t>(merged.Find(self))] = 1;
      placed[f] = 1;
      progress = true;
    }
  }
  // Fragments that touch no segment standing apart: the touching ones join
  // each other (a small object seen as several small patches); what is
  // then an object stays.
  for (size_t f = 0; f < fragments.size(); ++f) {
    if (placed[f]) continue;
    const int r = fragments[f].second;
    for (auto it = std::lower_bound(contacts.begin(), contacts.end(),
                                    std::make_pair(r, -1));
         it != contacts.end() && it->first == r; ++it) {
      const int a = merged.Find(r), b = merged.Find(it->second);
      if (a == b) continue;
      Stats total = stats[static_cast<size_t>(a)];
      total.Add(stats[static_cast<size_t>(b)]);
      merged.Union(a, b);
      stats[static_cast<size_t>(merged.Find(a))] = total;
    }
  }
  std::vector<int> label(n, -1);
  std::vector<char> keep(n, -1);
  for (size_t i = 0; i < n; ++i) {
    const int l = merged.Find(root[i]);
    char& k = keep[static_cast<size_t>(l)];
    if (k < 0) k = is_object(stats[static_cast<size_t>(l)]) ? 1 : 0;
    if (k) label[i] = l;
  }
  return label;
}

}  // namespace engram::perception::detection
