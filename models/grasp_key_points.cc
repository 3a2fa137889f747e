#include "models/grasp_key_points.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <tuple>

namespace engram::models {

std::vector<int> CoarseKeyPoints(const perception::PointCloud& cloud,
                                 const std::vector<int>& usable,
                                 double spacing) {
  using Key = std::tuple<int64_t, int64_t, int64_t>;
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::vector<int> members;
  };
  std::map<Key, Cell> cells;
  for (int i : usable) {
    const Eigen::Vector3d& p = cloud.points[static_cast<size_t>(i)];
    const Key key{static_cast<int64_t>(std::floor(p.x() / spacing)),
                  static_cast<int64_t>(std::floor(p.y() / spacing)),
                  static_cast<int64_t>(std::floor(p.z() / spacing))};
    Cell& cell = cells[key];
    cell.sum += p;
    cell.members.push_back(i);
  }
  std::vector<int> out;
  out.reserve(cells.size());
  for (const auto& [key, cell] : cells) {
    const Eigen::Vector3d centre =
        cell.sum / static_cast<double>(cell.members.size());
    int best = cell.members.front();
    double best_d = std::numeric_limits<double>::infinity();
    for (int i : cell.members) {
      const double d = (cloud.points[static_cast<size_t>(i)] - centre).norm();
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    out.push_back(best);
  }
  return out;
}

std::vector<int> RefinementKeyPoints(const perception::PointCloud& cloud,
                                     const std::vector<KeyPointMatch>& matches,
                                     const std::vector<bool>& tried,
                                     int refine_count, double refine_radius) {
  std::vector<int> seeds;
  std::set<int64_t> seeded_templates;
  for (size_t m = 0; m < matches.size(); ++m) {
    const bool overall = m < static_cast<size_t>(refine_count);
    if (overall || seeded_templates.insert(matches[m].template_id).second) {
      seeded_templates.insert(matches[m].template_id);
      seeds.push_back(matches[m].point);
    }
  }
  std::sort(seeds.begin(), seeds.end());
  seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
  std::vector<int> refine;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (tried[i]) continue;
    for (int seed : seeds) {
      if ((cloud.points[i] - cloud.points[static_cast<size_t>(seed)]).norm() <=
          refine_radius) {
        refine.push_back(static_cast<int>(i));
        break;
      }
    }
  }
  return refine;
}

}  // namespace engram::models
