// Fragment absorption: segments too small or too narrow to be objects join
// the neighbour they belong to, or are dropped.
//
// Region growing and patch merging leave pieces behind: a rim, a handle, a
// strip of a curved surface that noisy normals cut out, islands of low nodes
// next to an object. A segment is an object when it has min_object_points
// points in solid nodes and is min_object_width wide (twice the standard
// deviation of its points along their second principal axis); it stands
// apart when it is also min_part_width wide. Every other segment is a
// fragment and joins the segment standing apart that it shares the longest
// boundary with (boundary: links of the segment graph), smallest fragment
// first; fragments touching only fragments join each other and are kept if
// together they make an object.
//
// Pure function of its input; thread-safe.
#ifndef ENGRAM_PERCEPTION_FRAGMENT_ABSORPTION_H_
#define ENGRAM_PERCEPTION_FRAGMENT_ABSORPTION_H_

#include <vector>

#include "perception/detection_params.h"
#include "perception/segment_graph.h"

namespace engram::perception::detection {

/// `root` holds each node's segment: a node index of `g`, and each segment's
/// own node is its root (root[root[i]] == root[i]). Returns the final segment
/// of each node (a node index of `g`), -1 for a node of no object.
/// @pre root.size() == g.nodes.size(); params valid.
std::vector<int> AbsorbFragments(const Graph& g, std::vector<int> root,
                                 const DetectionParams& params);

}  // namespace engram::perception::detection

#endif  // ENGRAM_PERCEPTION_FRAGMENT_ABSORPTION_H_
