// Shared by the benchmark files: synthetic views and the real-data root.
#ifndef ENGRAM_BENCH_BENCH_UTIL_H_
#define ENGRAM_BENCH_BENCH_UTIL_H_

#include <cstdlib>
#include <string>

#include "common/random.h"
#include "perception/point_cloud.h"
#include "tools/synthetic_shapes.h"

namespace engram::bench {

/// A seeded partial view of a mug-like object with exactly `points` points.
inline perception::PointCloud SyntheticView(int points, uint64_t seed = 1) {
  Rng rng(seed);
  perception::PointCloud full =
      synthetic::SampleMug(0.045, 0.11, 2 * points + 64, rng);
  perception::PointCloud view =
      synthetic::FacingPoints(full, Eigen::Vector3d(0.6, 0.25, 0.5));
  while (static_cast<int>(view.size()) < points) {
    view.points.push_back(view.points[view.size() % 7]);
  }
  view.points.resize(static_cast<size_t>(points));
  view.width = static_cast<uint32_t>(points);
  return view;
}

inline std::string SharedDataRoot() {
  if (const char* env = std::getenv("ENGRAM_SHARED_DATA")) return env;
  return std::string(ENGRAM_SOURCE_DIR) + "/../shared/data";
}

}  // namespace engram::bench

#endif  // ENGRAM_BENCH_BENCH_UTIL_H_
