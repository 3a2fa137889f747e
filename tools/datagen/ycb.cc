#include "tools/datagen/ycb.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace engram::datagen {
namespace {

namespace fs = std::filesystem;

struct YcbEntry {
  const char* category;
  // Stable poses: name, rotation (axis, degrees), affordance.
  struct Pose {
    const char* name;
    Eigen::Vector3d axis;
    double degrees;
    const char* affordance;
  };
  std::vector<Pose> poses;
};

const std::map<std::string, YcbEntry>& YcbTable() {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(),
                        y = Eigen::Vector3d::UnitY();
  static const auto* table = new std::map<std::string, YcbEntry>{
      {"YcbBanana",
       {"ycb_banana",
        {{"lying", x, 0, kTopAcross}, {"flipped", x, 180, kTopAcross}}}},
      {"YcbChipsCan",
       {"ycb_chips_can",
        {{"upright", x, 0, kSideWrap}, {"toppled", x, 90, kTopAcross}}}},
      {"YcbCrackerBox",
       {"ycb_cracker_box",
        {{"upright", x, 0, kBoxTop}, {"lying_flat", y, 90, kFlatEdge}}}},
      {"YcbFoamBrick",
       {"ycb_foam_brick",
        {{"upright", x, 0, kBoxTop}, {"on_side", x, 90, kBoxTop}}}},
      {"YcbGelatinBox",
       {"ycb_gelatin_box",
        {{"upright", x, 0, kBoxTop}, {"lying_flat", x, 90, kFlatEdge}}}},
      {"YcbHammer",
       {"ycb_hammer",
        {{"lying", x, 0, kHandle}, {"flipped", x, 180, kHandle}}}},
      {"YcbMasterChefCan",
       {"ycb_master_chef_can",
        {{"upright", x, 0, kSideWrap}, {"toppled", x, 90, kTopAcross}}}},
      {"YcbMediumClamp",
       {"ycb_medium_clamp",
        {{"lying", x, 0, kHandle}, {"flipped", x, 180, kHandle}}}},
      {"YcbMustardBottle",
       {"ycb_mustard_bottle",
        {{"upright", x, 0, kSideWrap}, {"toppled", x, 90, kTopAcross}}}},
      {"YcbPear",
       {"ycb_pear",
        {{"upright", x, 0, kTopPinch}, {"toppled", x, 90, kTopPinch}}}},
      {"YcbPottedMeatCan",
       {"ycb_potted_meat_can",
        {{"upright", x, 0, kBoxTop}, {"lying_flat", x, 90, kFlatEdge}}}},
      {"YcbPowerDrill",
       {"ycb_power_drill",
        {{"upright", x, 0, kHandle}, {"lying", x, 90, kHandle}}}},
      {"YcbScissors",
       {"ycb_scissors",
        {{"lying", x, 0, kHandle}, {"flipped", x, 180, kHandle}}}},
      {"YcbStrawberry",
       {"ycb_strawberry",
        {{"upright", x, 0, kTopPinch}, {"on_side", x, 90, kTopPinch}}}},
      {"YcbTennisBall",
       {"ycb_tennis_ball",
        {{"resting", x, 0, kTopPinch}, {"rolled", x, 90, kTopPinch}}}},
      {"YcbTomatoSoupCan",
       {"ycb_tomato_soup_can",
        {{"upright", x, 0, kSideWrap}, {"toppled", x, 90, kTopAcross}}}},
  };
  return *table;
}

// "YcbMasterChefCan" -> "ycb_master_chef_can".
std::string SnakeName(const std::string& folder) {
  std::string out;
  for (char c : folder) {
    if (std::isupper(static_cast<unsigned char>(c)) && !out.empty()) {
      out += '_';
    }
    out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

}  // namespace

StatusOr<TriangleMesh> LoadObjMesh(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open");
  std::stringstream text;
  text << in.rdbuf();
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  // Parsed from memory with no material text, so a missing .mtl or texture
  // never matters.
  if (!reader.ParseFromString(text.str(), "", config)) {
    return InvalidArgumentError(
        path + ": not a Wavefront OBJ file: " + reader.Error());
  }
  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  TriangleMesh mesh;
  const size_t nv = attrib.vertices.size() / 3;
  mesh.vertices.reserve(nv);
  for (size_t i = 0; i < nv; ++i) {
    mesh.vertices.emplace_back(attrib.vertices[3 * i],
                               attrib.vertices[3 * i + 1],
                               attrib.vertices[3 * i + 2]);
  }
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    size_t offset = 0;
    for (const unsigned char fv : shape.mesh.num_face_vertices) {
      for (size_t k = 1; k + 1 < fv; ++k) {
        const int a = shape.mesh.indices[offset].vertex_index;
        const int b = shape.mesh.indices[offset + k].vertex_index;
        const int c = shape.mesh.indices[offset + k + 1].vertex_index;
        if (a < 0 || b < 0 || c < 0 || static_cast<size_t>(a) >= nv ||
            static_cast<size_t>(b) >= nv || static_cast<size_t>(c) >= nv) {
          return InvalidArgumentError(path + ": face index out of range");
        }
        mesh.triangles.push_back({static_cast<uint32_t>(a),
                                  static_cast<uint32_t>(b),
                                  static_cast<uint32_t>(c)});
      }
      offset += fv;
    }
  }
  if (mesh.triangles.empty()) {
    return InvalidArgumentError(path + ": no faces");
  }
  return mesh;
}

StatusOr<std::string> YcbMeshFile(const std::string& object_dir) {
  for (const char* name :
       {"textured_simple_reoriented.obj", "collision_vhacd.obj"}) {
    const fs::path p = fs::path(object_dir) / name;
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  return NotFoundError(object_dir +
                       ": no textured_simple_reoriented.obj or "
                       "collision_vhacd.obj");
}

StatusOr<std::vector<ObjectModel>> LoadYcbModels(const std::string& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    return NotFoundError(root + ": not a directory");
  }
  std::vector<std::string> folders;
  for (const auto& entry : fs::directory_iterator(root, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && name.rfind("Ycb", 0) == 0) {
      folders.push_back(name);
    }
  }
  std::sort(folders.begin(), folders.end());
  std::vector<ObjectModel> models;
  for (const std::string& folder : folders) {
    ASSIGN_OR_RETURN(const std::string file,
                     YcbMeshFile((fs::path(root) / folder).string()));
    ASSIGN_OR_RETURN(TriangleMesh mesh, LoadObjMesh(file));
    const Eigen::AlignedBox3d box = Bounds(mesh);
    const Eigen::Vector3d c = box.center();
    ObjectModel model;
    model.source = file;
    model.mesh = Transformed(mesh, Eigen::Isometry3d(Eigen::Translation3d(
                                       -c.x(), -c.y(), -box.min().z())));
    model.grasp_region_O = Bounds(model.mesh);
    const auto it = YcbTable().find(folder);
    if (it != YcbTable().end()) {
      model.category = it->second.category;
      for (const auto& p : it->second.poses) {
        model.poses.push_back(
            {p.name, AxisAngle(p.axis, p.degrees), p.affordance});
      }
    } else {
      model.category = SnakeName(folder);
      model.poses = {
          {"as_scanned", Eigen::Matrix3d::Identity(), "unlabelled"},
          {"toppled", AxisAngle(Eigen::Vector3d::UnitX(), 90), "unlabelled"}};
    }
    models.push_back(std::move(model));
  }
  if (models.empty()) return NotFoundError(root + ": no Ycb* object folder");
  return models;
}

}  // namespace engram::datagen
