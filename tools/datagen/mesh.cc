#include "tools/datagen/mesh.h"

#include <cmath>

#include "common/check.h"

namespace engram::datagen {
namespace {

constexpr double kPi = 3.14159265358979323846;

uint32_t Index(size_t i) { return static_cast<uint32_t>(i); }

void AddQuad(TriangleMesh& m, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  m.triangles.push_back({a, b, c});
  m.triangles.push_back({a, c, d});
}

}  // namespace

void Append(TriangleMesh& mesh, const TriangleMesh& part) {
  if (mesh.has_colors() || part.has_colors()) {
    mesh.colors.resize(mesh.triangles.size(), kUnpaintedColour);
    if (part.has_colors()) {
      mesh.colors.insert(mesh.colors.end(), part.colors.begin(),
                         part.colors.end());
    } else {
      mesh.colors.resize(mesh.triangles.size() + part.triangles.size(),
                         kUnpaintedColour);
    }
  }
  const uint32_t base = Index(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), part.vertices.begin(),
                       part.vertices.end());
  for (const auto& t : part.triangles) {
    mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
}

perception::Rgb TriangleColour(const TriangleMesh& mesh, size_t t) {
  KS_CHECK(t < mesh.triangles.size());
  return mesh.has_colors() ? mesh.colors[t] : kUnpaintedColour;
}

TriangleMesh Transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& X) {
  TriangleMesh out = mesh;
  for (auto& v : out.vertices) v = X * v;
  return out;
}

TriangleMesh Scaled(const TriangleMesh& mesh, const Eigen::Vector3d& scale) {
  TriangleMesh out = mesh;
  for (auto& v : out.vertices) v = v.cwiseProduct(scale);
  return out;
}

Eigen::AlignedBox3d Bounds(const TriangleMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v);
  return box;
}

double SurfaceArea(const TriangleMesh& mesh) {
  double area = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    area +=
        0.5 * (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).norm();
  }
  return area;
}

TriangleMesh Lathe(const std::vector<Eigen::Vector2d>& profile, int segments) {
  KS_CHECK(segments >= 3 && profile.size() >= 2);
  TriangleMesh m;
  // First vertex of each profile point's ring; a pole has a single vertex.
  std::vector<uint32_t> first(profile.size());
  std::vector<bool> pole(profile.size());
  for (size_t i = 0; i < profile.size(); ++i) {
    const double r = profile[i].x(), z = profile[i].y();
    KS_CHECK(r >= 0);
    first[i] = Index(m.vertices.size());
    pole[i] = r == 0.0;
    if (pole[i]) {
      m.vertices.emplace_back(0, 0, z);
      continue;
    }
    for (int s = 0; s < segments; ++s) {
      const double a = 2 * kPi * s / segments;
      m.vertices.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
  }
  const auto seg = static_cast<uint32_t>(segments);
  for (size_t i = 0; i + 1 < profile.size(); ++i) {
    const uint32_t a = first[i], b = first[i + 1];
    if (pole[i] && pole[i + 1]) continue;
    for (uint32_t s = 0; s < seg; ++s) {
      const uint32_t s1 = (s + 1) % seg;
      if (pole[i]) {
        m.triangles.push_back({a, b + s, b + s1});
      } else if (pole[i + 1]) {
        m.triangles.push_back({a + s, b, a + s1});
      } else {
        AddQuad(m, a + s, b + s, b + s1, a + s1);
      }
    }
  }
  return m;
}

TriangleMesh BoxMesh(const Eigen::Vector3d& dims) {
  TriangleMesh m;
  const double x = dims.x() / 2, y = dims.y() / 2, z = dims.z();
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back(i & 1 ? x : -x, i & 2 ? y : -y, i & 4 ? z : 0.0);
  }
  AddQuad(m, 0, 2, 3, 1);  // bottom
  AddQuad(m, 4, 5, 7, 6);  // top
  AddQuad(m, 0, 1, 5, 4);  // -y
  AddQuad(m, 2, 6, 7, 3);  // +y
  AddQuad(m, 0, 4, 6, 2);  // -x
  AddQuad(m, 1, 3, 7, 5);  // +x
  return m;
}

TriangleMesh EllipsoidMesh(const Eigen::Vector3d& radii, int rings,
                           int segments) {
  KS_CHECK(rings >= 2);
  std::vector<Eigen::Vector2d> profile;
  for (int i = 0; i <= rings; ++i) {
    const double phi = kPi * i / rings;
    profile.emplace_back(i == 0 || i == rings ? 0.0 : std::sin(phi),
                         -std::cos(phi));
  }
  return Scaled(Lathe(profile, segments), radii);
}

TriangleMesh TubeMesh(const std::vector<Eigen::Vector3d>& path,
                      const std::vector<double>& radii, int segments,
                      bool caps) {
  KS_CHECK(path.size() >= 2 && radii.size() == path.size() && segments >= 3);
  TriangleMesh m;
  const size_t n = path.size();
  // Parallel transport of a normal along the path keeps the rings untwisted.
  Eigen::Vector3d normal;
  const auto seg = static_cast<uint32_t>(segments);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d tangent =
        (path[std::min(i + 1, n - 1)] - path[i == 0 ? 0 : i - 1]).normalized();
    if (i == 0) {
      normal = tangent.unitOrthogonal();
    } else {
      normal = (normal - normal.dot(tangent) * tangent).normalized();
    }
    const Eigen::Vector3d binormal = tangent.cross(normal);
    for (int s = 0; s < segments; ++s) {
      const double a = 2 * kPi * s / segments;
      m.vertices.push_back(
          path[i] + radii[i] * (std::cos(a) * normal + std::sin(a) * binormal));
    }
  }
  for (uint32_t i = 0; i + 1 < n; ++i) {
    for (uint32_t s = 0; s < seg; ++s) {
      const uint32_t s1 = (s + 1) % seg;
      AddQuad(m, i * seg + s, i * seg + s1, (i + 1) * seg + s1,
              (i + 1) * seg + s);
    }
  }
  if (caps) {
    for (size_t end : {size_t{0}, n - 1}) {
      const uint32_t centre = Index(m.vertices.size());
      m.vertices.push_back(path[end]);
      const uint32_t ring = Index(end) * seg;
      for (uint32_t s = 0; s < seg; ++s) {
        m.triangles.push_back({centre, ring + (s + 1) % seg, ring + s});
      }
    }
  }
  return m;
}

TriangleMesh ExtrudedPolygon(const std::vector<Eigen::Vector2d>& polygon,
                             double thickness) {
  KS_CHECK(polygon.size() >= 3 && thickness > 0);
  TriangleMesh m;
  const auto n = Index(polygon.size());
  for (double z : {-thickness / 2, thickness / 2}) {
    for (const auto& p : polygon) m.vertices.emplace_back(p.x(), p.y(), z);
  }
  for (uint32_t i = 1; i + 1 < n; ++i) {
    m.triangles.push_back({0, i + 1, i});
    m.triangles.push_back({n, n + i, n + i + 1});
  }
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t j = (i + 1) % n;
    AddQuad(m, i, j, n + j, n + i);
  }
  return m;
}

}  // namespace engram::datagen
