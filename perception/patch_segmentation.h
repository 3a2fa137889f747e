// Patch segmentation: the nodes of the segment graph labelled with their
// segment, by smoothness, colour and convexity.
//
// With params.refine unset the segments are the graph's connected
// components (clusters by distance). Otherwise nodes grow into nearly planar
// patches (region growing on the normal angle to the neighbour and to the
// patch's mean, and on colour; seeds flattest first), and patches join again
// across convex or smooth boundaries where the surface continues: the idea
// of LCCP, judged on the band of each patch along the boundary. A concave
// crease, where two objects touch, keeps them apart; so does a step between
// parallel faces (a box lying on another and overhanging it). Either way,
// fragments then join their neighbours (perception/fragment_absorption.h).
//
// Pure function of its input; thread-safe.
#ifndef ENGRAM_PERCEPTION_PATCH_SEGMENTATION_H_
#define ENGRAM_PERCEPTION_PATCH_SEGMENTATION_H_

#include <vector>

#include "perception/detection_params.h"
#include "perception/segment_graph.h"

namespace engram::perception::detection {

/// The segment of every node of `g` (a node index of `g` naming the segment),
/// -1 for a node of no object.
/// @pre params valid (ValidateDetectionParams).
std::vector<int> SegmentNodes(const Graph& g, const DetectionParams& params);

}  // namespace engram::perception::detection

#endif  // ENGRAM_PERCEPTION_PATCH_SEGMENTATION_H_
