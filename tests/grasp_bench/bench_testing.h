// Helpers of the grasp-benchmark tests: generated objects by number, and a
// brisk protocol that keeps a benchmark run short.
#ifndef ENGRAM_TESTS_GRASP_BENCH_BENCH_TESTING_H_
#define ENGRAM_TESTS_GRASP_BENCH_BENCH_TESTING_H_

#include <vector>

#include "tools/grasp_bench/bench_object.h"
#include "tools/grasp_bench/protocol.h"

namespace engram::grasp_bench {

/// The generated objects whose numbers are in `numbers`, in the generator's
/// order.
inline std::vector<BenchObject> ObjectsNumbered(
    const std::vector<int>& numbers) {
  std::vector<BenchObject> out;
  for (const BenchObject& o : GeneratedObjects()) {
    for (int n : numbers) {
      if (o.number == n) out.push_back(o);
    }
  }
  return out;
}

/// Makes `p` brisk: a faster motion for the robot and the demonstrations
/// (2.2 simulated seconds a grasp instead of 5.1) and 4 mm voxels of the
/// view.
inline void MakeBrisk(BenchmarkParams& p) {
  GraspMotion& m = p.motion;
  m.approach_time = 0.4;
  m.close_time = 0.4;
  m.lift_time = 0.5;
  m.carry_time = 0.6;
  m.hold_time = 0.3;
  p.demonstration.motion = m;
  p.view_voxel = 0.004;
}

}  // namespace engram::grasp_bench

#endif  // ENGRAM_TESTS_GRASP_BENCH_BENCH_TESTING_H_
