// Candidate key points: where on the target a plan looks for a template's
// key point.
//
// Scoring every point of a view is costly (a spin image each), so a plan
// scores in two passes: first one point per occupied voxel of side
// `candidate_spacing` (the coarse pass), then every not yet tried point near
// the best coarse matches (the refinement), so that the key point is not
// limited to the coarse spacing.
//
// Pure functions: thread-safe.
#ifndef ENGRAM_MODELS_GRASP_KEY_POINTS_H_
#define ENGRAM_MODELS_GRASP_KEY_POINTS_H_

#include <vector>

#include "models/grasp_scoring.h"
#include "perception/point_cloud.h"

namespace engram::models {

/// The coarse pass: of the points `usable` (cloud indices), one per occupied
/// voxel of side `spacing` (the point nearest the voxel members' centroid),
/// in voxel order (x, then y, then z index).
/// @pre spacing > 0; every index is < cloud.size().
std::vector<int> CoarseKeyPoints(const perception::PointCloud& cloud,
                                 const std::vector<int>& usable,
                                 double spacing);

/// The refinement: every point of `cloud` not yet `tried` within
/// `refine_radius` of a seed, in index order. The seeds are the points of
/// the `refine_count` best matches and the best match of every template (so
/// that each template is refined where it fits best).
/// @pre `matches` is sorted by MatchBefore and indexes `cloud`;
/// tried.size() == cloud.size().
std::vector<int> RefinementKeyPoints(const perception::PointCloud& cloud,
                                     const std::vector<KeyPointMatch>& matches,
                                     const std::vector<bool>& tried,
                                     int refine_count, double refine_radius);

}  // namespace engram::models

#endif  // ENGRAM_MODELS_GRASP_KEY_POINTS_H_
