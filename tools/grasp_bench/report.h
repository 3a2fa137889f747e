// Reports of the grasp benchmark: the markdown tables of docs/evaluation.md,
// the JSON of every record, and SVG pictures of grasps.
//
// The pictures are plots, not renderings: MuJoCo's offscreen renderer needs
// an OpenGL context, which a headless machine does not have. Each shows the
// partial view engram saw and the gripper at the commanded pose, from above
// and from the side. Pure functions: thread-safe.
#ifndef ENGRAM_TOOLS_GRASP_BENCH_REPORT_H_
#define ENGRAM_TOOLS_GRASP_BENCH_REPORT_H_

#include <string>

#include "perception/point_cloud.h"
#include "perception/pose.h"
#include "tools/grasp_bench/grasp_sim.h"
#include "tools/grasp_bench/protocol.h"

namespace engram::grasp_bench {

/// Markdown: success per method and round beside the paper's figures,
/// failure reasons, per-object outcomes, and what was taught.
std::string SummaryMarkdown(const BenchmarkResult& result,
                            const BenchmarkParams& params);

/// Every teach and trial record as JSON (one object with "teaching" and
/// "trials" arrays, plus the run's wall and simulated seconds).
std::string ResultJson(const BenchmarkResult& result,
                       const BenchmarkParams& params);

/// An SVG of `view` (points in W) and the gripper at X_WG with its pads
/// `opening` metres apart: a top view (W's xy plane) and a side view (W's xz
/// plane) side by side, the table line in the side view, `title` above.
std::string GraspSvg(const perception::PointCloud& view,
                     const perception::Pose& X_WG, double opening,
                     const GripperParams& gripper, const std::string& title);

}  // namespace engram::grasp_bench

#endif  // ENGRAM_TOOLS_GRASP_BENCH_REPORT_H_
