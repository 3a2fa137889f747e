// TriangleMesh: the geometry the simulated depth camera renders.
//
// A plain indexed triangle list (metres, double precision) plus the few
// constructive primitives the household catalogue is built from: surfaces of
// revolution (lathe), boxes, ellipsoids, swept tubes and extruded convex
// polygons. Meshes need not be closed or manifold: the ray caster only needs
// triangles. Value type; all functions are pure and thread-safe.
#ifndef ENGRAM_TOOLS_DATAGEN_MESH_H_
#define ENGRAM_TOOLS_DATAGEN_MESH_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

namespace engram::datagen {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  /// Indices into `vertices`, counter-clockwise seen from outside where the
  /// primitive has an outside.
  std::vector<std::array<uint32_t, 3>> triangles;

  bool empty() const { return triangles.empty(); }
};

/// Appends `part` to `mesh` (indices re-based).
void Append(TriangleMesh& mesh, const TriangleMesh& part);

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
