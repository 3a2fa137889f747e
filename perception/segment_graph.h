// The segment graph: the scene nodes that may belong to objects (above the
// table, inside its hull) and the links between neighbouring ones.
//
// Every segmentation stage (patch segmentation, fragments, part linking)
// works on this graph: its nodes are renumbered 0..n-1, so that per-node
// arrays are as small as the objects, and its links join nodes closer than
// the cluster tolerance (a distance that grows with the range, as a camera's
// pixel spacing does). Organized clouds link nodes up to link_window apart
// on the grid, unorganized ones by radius search.
//
// Pure functions of their input; thread-safe.
#ifndef ENGRAM_PERCEPTION_SEGMENT_GRAPH_H_
#define ENGRAM_PERCEPTION_SEGMENT_GRAPH_H_

#include <vector>

#include "perception/detection_nodes.h"
#include "perception/detection_params.h"
#include "perception/table_plane.h"

namespace engram::perception::detection {

/// A link between nodes a and b.
struct Edge {
  int a;
  int b;
};

/// The candidate nodes and their links.
struct Graph {
  std::vector<Node> nodes;
  std::vector<char> solid;  // 1: above min_object_height
  std::vector<Edge> edges;  // within the cluster tolerance
  /// CSR adjacency: the neighbours of node i are
  /// neighbours[offsets[i] .. offsets[i + 1]).
  std::vector<int> offsets;
  std::vector<int> neighbours;
  std::vector<int> global;  // node index in the NodeSet
};

/// Distance between neighbours allowed inside one cluster at `range`
/// metres: cluster_distance, growing linearly beyond 1 m.
double ClusterTolerance(const DetectionParams& params, double range);

/// One value per node of `set`: 0 for no candidate, 1 ("solid") for a node
/// above min_object_height, 2 ("low") for one above min_height, or nearer
/// the plane but above it and not on the table surface (the bottom inside a
/// pot, the crease at an object's base). Candidates lie below max_height and
/// within hull_margin of the table's hull. Low nodes join objects but never
/// make one: noise and the shadows next to objects make low islands.
/// @pre `table` and `on_table` from FindTable on `set` (TableFit).
std::vector<char> MarkCandidates(const NodeSet& set, const TablePlane& table,
                                 const std::vector<char>& on_table,
                                 const DetectionParams& params);

/// The graph of the nodes of `set` whose `candidate` is non-zero (one value
/// per node, as MarkCandidates gives), linked within ClusterTolerance: grid
/// neighbours up to link_window apart (organized) or radius neighbours
/// (unorganized).
/// @pre candidate.size() == set.nodes.size(); params valid.
Graph BuildSegmentGraph(const NodeSet& set, const std::vector<char>& candidate,
                        const DetectionParams& params);

}  // namespace engram::perception::detection

#endif  // ENGRAM_PERCEPTION_SEGMENT_GRAPH_H_
