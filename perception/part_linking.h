// Part linking: segments that do not stand on the table join the object
// that holds them up.
//
// A segment whose lowest points (5th percentile height) are higher than
// support_height above the table is held up by something. It joins a larger
// segment that reaches lower and that it touches in the segment graph when
// that one's surface at the contact does not face up (a handle on a mug's
// side, a cap on a bottle's shoulder), or when its centroid lies inside the
// volume the larger one occupies: its upright box extended away from the
// sensor by its width, since the hidden back of a round object is about as
// deep as it is wide (the inside of a mug seen over the rim). A part that
// touches nothing it could hang from may still be held across a gap of at
// most part_gap (growing with the range): the band of missing depth along an
// occluding edge (a bottle's handle seen behind its neck). An object resting
// on the top face of another (stacked boxes) meets none of the tests and
// stays apart.
//
// Pure functions of their input; thread-safe.
#ifndef ENGRAM_PERCEPTION_PART_LINKING_H_
#define ENGRAM_PERCEPTION_PART_LINKING_H_

#include <vector>

#include "perception/detection_params.h"
#include "perception/point_cloud.h"
#include "perception/segment_graph.h"
#include "perception/table_plane.h"

namespace engram::perception::detection {

/// The smallest distance between a point of `a` and one of `b`, if at most
/// `limit`; otherwise some value above `limit` (infinity for an empty set or
/// a `limit` that is not positive).
double Gap(const std::vector<Point>& a, const std::vector<Point>& b,
           double limit);

/// One pass: every part (smallest first) joins its holder, if it has one.
/// `label` holds the segment of each node of `g` (-1 for none); changed in
/// place. Returns whether any part joined.
/// @pre label.size() == g.nodes.size(); params valid.
bool LinkPartsOnce(const Graph& g, const TablePlane& table,
                   const DetectionParams& params, std::vector<int>& label);

/// LinkPartsOnce repeated, on the merged segments, until nothing joins (at
/// most 4 passes): a part may touch only another part (a handle on the inside
/// of a mug).
void LinkParts(const Graph& g, const TablePlane& table,
               const DetectionParams& params, std::vector<int>& label);

}  // namespace engram::perception::detection

#endif  // ENGRAM_PERCEPTION_PART_LINKING_H_
