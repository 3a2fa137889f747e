// TriangleMesh: the geometry the simulated depth camera renders.
//
// A plain indexed triangle list (metres, double precision) plus the few
// constructive primitives the household catalogue is built from: surfaces of
// revolution (lathe), boxes, ellipsoids, swept tubes and extruded convex
// polygons. Meshes need not be closed or manifold: the ray caster only needs
// triangles. Each triangle may carry a colour (the surface's albedo, sRGB),
// which the primitives leave unset and the catalogue paints per part.
// Value type; all functions are pure and thread-safe.
#ifndef ENGRAM_TOOLS_DATAGEN_MESH_H_
#define ENGRAM_TOOLS_DATAGEN_MESH_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "perception/point_cloud.h"

namespace engram::datagen {

/// The colour of a triangle that was never painted: a mid grey.
inline constexpr perception::Rgb kUnpaintedColour = {128, 128, 128};

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  /// Indices into `vertices`, counter-clockwise seen from outside where the
  /// primitive has an outside.
  std::vector<std::array<uint32_t, 3>> triangles;
  /// Empty (unpainted), or one surface colour per triangle.
  std::vector<perception::Rgb> colors;

  bool empty() const { return triangles.empty(); }
  bool has_colors() const { return !colors.empty(); }
};

/// Appends `part` to `mesh` (indices re-based). If either is painted, the
/// result is, the unpainted one's triangles in kUnpaintedColour.
void Append(TriangleMesh& mesh, const TriangleMesh& part);

/// The colour of triangle `t`: colors[t], or kUnpaintedColour when the mesh
/// is unpainted. @pre t < triangles.size().
perception::Rgb TriangleColour(const TriangleMesh& mesh, size_t t);

/// p -> X * p for every vertex.
TriangleMesh Transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& X);

/// p -> scale.cwiseProduct(p) for every vertex.
TriangleMesh Scaled(const TriangleMesh& mesh, const Eigen::Vector3d& scale);

/// Axis-aligned bounds of the vertices (empty box for an empty mesh).
Eigen::AlignedBox3d Bounds(const TriangleMesh& mesh);

/// Total triangle area, square metres.
double SurfaceArea(const TriangleMesh& mesh);

/// The surface swept by revolving the polyline `profile` of (radius, z)
/// points about the z axis with `segments` facets. A profile point with
/// radius 0 closes the surface at the axis (no degenerate triangles).
/// @pre segments >= 3, profile.size() >= 2, every radius >= 0.
TriangleMesh Lathe(const std::vector<Eigen::Vector2d>& profile, int segments);

/// Closed box with sides `dims`, its base centred at the origin (z in
/// [0, dims.z]).
TriangleMesh BoxMesh(const Eigen::Vector3d& dims);

/// Closed ellipsoid centred at the origin with semi-axes `radii`.
/// @pre rings >= 2, segments >= 3.
TriangleMesh EllipsoidMesh(const Eigen::Vector3d& radii, int rings = 16,
                           int segments = 24);

/// A tube of circular cross-section swept along `path`, with radius
/// `radii[i]` at `path[i]`; ends closed with flat caps when `caps`.
/// @pre path.size() >= 2, radii.size() == path.size(), segments >= 3,
/// consecutive path points distinct.
TriangleMesh TubeMesh(const std::vector<Eigen::Vector3d>& path,
                      const std::vector<double>& radii, int segments = 12,
                      bool caps = true);

/// A convex polygon in the xy plane (counter-clockwise), extruded to z in
/// [-thickness/2, thickness/2], closed. @pre polygon.size() >= 3,
/// thickness > 0.
TriangleMesh ExtrudedPolygon(const std::vector<Eigen::Vector2d>& polygon,
                             double thickness);

}  // namespace engram::datagen

#endif  // ENGRAM_TOOLS_DATAGEN_MESH_H_
