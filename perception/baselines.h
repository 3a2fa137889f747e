// The global descriptors a user would otherwise pick from PCL, wrapped so that
// benchmarks and the evaluation can compare GOOD against them in one run.
//
// ESF (Wohlkinger and Vincze 2011, 640 values) and VFH (Rusu et al. 2010,
// 308 values, including the normal estimation it needs). Thread-safe.
#ifndef ENGRAM_PERCEPTION_BASELINES_H_
#define ENGRAM_PERCEPTION_BASELINES_H_

#include <vector>

#include "common/status.h"
#include "perception/point_cloud.h"

namespace engram::perception {

/// PCL's ESFEstimation on the finite points. InvalidArgument below 3 points.
StatusOr<std::vector<float>> ComputeEsf(const PointCloud& cloud);

struct VfhParams {
  /// Neighbours used by the normal estimation.
  int normal_neighbours = 10;
};

/// PCL's NormalEstimation (k nearest neighbours) then VFHEstimation.
/// InvalidArgument below 3 points.
StatusOr<std::vector<float>> ComputeVfh(const PointCloud& cloud,
                                        const VfhParams& params = {});

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_BASELINES_H_
