#include "tools/datagen/object_parts.h"

#include <algorithm>
#include <vector>

namespace engram::datagen {
namespace {

uint8_t PartIndex(ObjectModel& m, const std::string& part) {
  const auto it = std::find(m.parts.begin(), m.parts.end(), part);
  if (it != m.parts.end()) return static_cast<uint8_t>(it - m.parts.begin());
  m.parts.push_back(part);
  return static_cast<uint8_t>(m.parts.size() - 1);
}

}  // namespace

void AddPart(ObjectModel& m, const std::string& part,
             const TriangleMesh& mesh) {
  const uint8_t index = PartIndex(m, part);
  m.triangle_part.resize(m.mesh.triangles.size(), 0);
  Append(m.mesh, mesh);
  m.triangle_part.resize(m.mesh.triangles.size(), index);
}

void MarkTriangles(ObjectModel& m, const std::string& part, size_t first,
                   size_t end) {
  const uint8_t index = PartIndex(m, part);
  m.triangle_part.resize(m.mesh.triangles.size(), 0);
  end = std::min(end, m.triangle_part.size());
  for (size_t t = first; t < end; ++t) m.triangle_part[t] = index;
}

void MarkPart(ObjectModel& m, const std::string& part,
              const std::function<bool(const Eigen::Vector3d& c,
                                       const Eigen::Vector3d& n)>& where) {
  const uint8_t index = PartIndex(m, part);
  m.triangle_part.resize(m.mesh.triangles.size(), 0);
  for (size_t t = 0; t < m.mesh.triangles.size(); ++t) {
    const auto& tri = m.mesh.triangles[t];
    const Eigen::Vector3d& a = m.mesh.vertices[tri[0]];
    const Eigen::Vector3d& b = m.mesh.vertices[tri[1]];
    const Eigen::Vector3d& c = m.mesh.vertices[tri[2]];
    if (where((a + b + c) / 3.0, (b - a).cross(c - a).normalized())) {
      m.triangle_part[t] = index;
    }
  }
}

void PaintObject(ObjectModel& model, Rng& rng) {
  model.colours = DrawPartColours(model.category, rng);
  // parts index -> colour of that part (the base part's if unnamed).
  std::vector<perception::Rgb> by_part;
  for (const std::string& part : model.parts) {
    const auto it =
        std::find_if(model.colours.begin(), model.colours.end(),
                     [&](const PartColour& c) { return c.part == part; });
    by_part.push_back(it == model.colours.end() ? model.colours.front().rgb
                                                : it->rgb);
  }
  const size_t n = model.mesh.triangles.size();
  model.mesh.colors.assign(n, model.colours.front().rgb);
  for (size_t t = 0; t < n && t < model.triangle_part.size(); ++t) {
    const size_t part = model.triangle_part[t];
    if (part < by_part.size()) model.mesh.colors[t] = by_part[part];
  }
}

}  // namespace engram::datagen
