#include "tools/datagen/dataset.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "common/hash.h"
#include "perception/cloud_io.h"
#include "tools/datagen/colour_palette.h"
#include "tools/datagen/object_parts.h"
#include "tools/datagen/ray_caster.h"
#include "tools/datagen/ycb.h"

namespace engram::datagen {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;
constexpr uint32_t kObjectMesh = 1;
constexpr int kAttempts = 20;

json MatrixJson(const Eigen::Isometry3d& X) {
  json m = json::array();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m.push_back(X.matrix()(r, c));
  }
  return m;
}

json VectorJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

json BoxJson(const Eigen::AlignedBox3d& box) {
  return {{"min", VectorJson(box.min())}, {"max", VectorJson(box.max())}};
}

json CameraJson(const DepthCameraParams& c) {
  return {{"width", c.width},
          {"height", c.height},
          {"fx", c.fx},
          {"fy", c.fy},
          {"cx", c.cx},
          {"cy", c.cy},
          {"noise_coefficient", c.noise_coefficient},
          {"baseline", c.baseline},
          {"disparity_step", c.disparity_step}};
}

// The table plane in the camera frame: normal n (up, away from the table)
// and offset d with n . p + d = 0.
json TableJson(const Eigen::Isometry3d& X_CT) {
  const Eigen::Vector3d n = X_CT.linear().col(2);
  return {{"normal", VectorJson(n)},
          {"plane", {n.x(), n.y(), n.z(), -n.dot(X_CT.translation())}},
          {"X_CT", MatrixJson(X_CT)}};
}

json PartColoursJson(const std::vector<PartColour>& colours) {
  json parts = json::array();
  for (const PartColour& c : colours) {
    parts.push_back({{"part", c.part},
                     {"family", c.family},
                     {"rgb", {c.rgb[0], c.rgb[1], c.rgb[2]}}});
  }
  return parts;
}

json IlluminationJson(const Illumination& light) {
  return {{"brightness", light.brightness},
          {"kelvin", light.kelvin},
          {"gain", {light.gain[0], light.gain[1], light.gain[2]}},
          {"ambient", light.ambient},
          {"noise_sigma", light.noise_sigma}};
}

// A plain box of `dims` painted in the colour drawn for `category` (the
// table, the floor).
TriangleMesh PaintedBox(const Eigen::Vector3d& dims, const Eigen::Vector3d& at,
                        const std::string& category, Rng* colour_rng,
                        std::vector<PartColour>* colours) {
  TriangleMesh box =
      Transformed(BoxMesh(dims), Eigen::Isometry3d(Eigen::Translation3d(at)));
  if (colour_rng != nullptr) {
    *colours = DrawPartColours(category, *colour_rng);
    box.colors.assign(box.triangles.size(), colours->front().rgb);
  }
  return box;
}

json ParametersJson(const ObjectModel& model) {
  json p = json::object();
  for (const auto& [name, value] : model.parameters) p[name] = value;
  return p;
}

Status WriteJson(const fs::path& path, const json& j) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << j.dump(2) << "\n";
  out.close();
  if (!out) return InternalError(path.string() + ": cannot write");
  return OkStatus();
}

Status MakeDirs(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return InternalError(dir.string() + ": " + ec.message());
  return OkStatus();
}

// A camera pose X_TC looking at `target_T` from a random viewpoint.
Eigen::Isometry3d RandomViewpoint(const Eigen::Vector3d& target_T,
                                  const ViewpointParams& vp, Rng& rng) {
  const double azimuth = rng.Uniform(0, 2 * kPi);
  const double elevation =
      rng.Uniform(vp.min_elevation_degrees, vp.max_elevation_degrees) * kPi /
      180.0;
  const double distance = rng.Uniform(vp.min_distance, vp.max_distance);
  const Eigen::Vector3d dir(std::cos(elevation) * std::cos(azimuth),
                            std::cos(elevation) * std::sin(azimuth),
                            std::sin(elevation));
  return LookAt(target_T + distance * dir, target_T);
}

Status CheckCamera(const DepthCameraParams& c) {
  if (c.width < 1 || c.height < 1 || c.width > 8192 || c.height > 8192) {
    return InvalidArgumentError("camera.width/height must be in 1..8192");
  }
  if (!(c.fx > 0) || !(c.fy > 0)) {
    return InvalidArgumentError("camera.fx/fy must be positive");
  }
  if (!(c.min_depth >= 0) || !(c.max_depth > c.min_depth)) {
    return InvalidArgumentError("camera.max_depth must exceed min_depth");
  }
  if (!(c.noise_coefficient >= 0) || !(c.disparity_step >= 0)) {
    return InvalidArgumentError(
        "camera.noise_coefficient/disparity_step must be >= 0");
  }
  return OkStatus();
}

Status CheckViewpoint(const ViewpointParams& v) {
  if (!(v.min_distance > 0) || !(v.max_distance >= v.min_distance)) {
    return InvalidArgumentError(
        "viewpoint: need 0 < min_distance <= max_distance");
  }
  if (!(v.min_elevation_degrees > 0) ||
      !(v.max_elevation_degrees >= v.min_elevation_degrees) ||
      !(v.max_elevation_degrees < 90)) {
    return InvalidArgumentError(
        "viewpoint: need 0 < min_elevation_degrees <= max_elevation_degrees "
        "< 90");
  }
  return OkStatus();
}

StatusOr<std::vector<std::string>> ResolveCategories(
    const std::vector<std::string>& wanted) {
  if (wanted.empty()) return HouseholdCategories();
  std::set<std::string> seen;
  const auto& known = HouseholdCategories();
  for (const auto& c : wanted) {
    if (std::find(known.begin(), known.end(), c) == known.end()) {
      return InvalidArgumentError("categories: unknown category '" + c + "'");
    }
    if (!seen.insert(c).second) {
      return InvalidArgumentError("categories: '" + c + "' given twice");
    }
  }
  return wanted;
}

uint64_t InstanceSeed(uint64_t seed, const std::string& category,
                      int instance) {
  return SplitMix64(SplitMix64(seed) ^ Fnv1a64(category) ^
                    SplitMix64(static_cast<uint64_t>(instance)));
}

}  // namespace

Rng InstanceRng(uint64_t seed, const std::string& category, int instance) {
  return Rng(InstanceSeed(seed, category, instance));
}

Rng ColourRng(uint64_t seed, const std::string& category, int instance) {
  return Rng(
      SplitMix64(InstanceSeed(seed, category, instance) ^ Fnv1a64("colour")));
}

StatusOr<std::vector<ObjectView>> RenderObjectViews(
    const ObjectModel& model, int views_per_pose,
    const ViewDatasetParams& params, Rng& rng, Rng* colour_rng) {
  if (views_per_pose < 1) {
    return InvalidArgumentError("views_per_pose must be at least 1");
  }
  RETURN_IF_ERROR(CheckCamera(params.camera));
  RETURN_IF_ERROR(CheckViewpoint(params.viewpoint));
  std::vector<ObjectView> views;
  for (const StablePose& pose : model.poses) {
    const Eigen::Isometry3d X_TO = RestingPose(model.mesh, pose.R_TO);
    const TriangleMesh mesh_T = Transformed(model.mesh, X_TO);
    ASSIGN_OR_RETURN(auto caster, RayCaster::Create());
    RETURN_IF_ERROR(caster->AddMesh(mesh_T, kObjectMesh));
    RETURN_IF_ERROR(caster->Commit());
    const Eigen::AlignedBox3d box_T = Bounds(mesh_T);
    for (int v = 0; v < views_per_pose; ++v) {
      bool done = false;
      for (int attempt = 0; attempt < kAttempts && !done; ++attempt) {
        const Eigen::Vector3d jitter(0.01 * rng.Normal(), 0.01 * rng.Normal(),
                                     0.005 * rng.Normal());
        const Eigen::Isometry3d X_TC =
            RandomViewpoint(box_T.center() + jitter, params.viewpoint, rng);
        const PixelRect roi = ProjectedRect(box_T, X_TC, params.camera);
        if (roi.u1 <= roi.u0 || roi.v1 <= roi.v0) continue;
        Illumination light;
        if (colour_rng != nullptr) light = DrawIllumination(*colour_rng);
        const DepthFrame frame =
            colour_rng == nullptr
                ? RenderDepth(*caster, X_TC, params.camera, rng, roi)
                : RenderRgbd(*caster, X_TC, params.camera, rng, light,
                             *colour_rng, roi);
        perception::PointCloud cloud =
            PointsOfMesh(frame, params.camera, kObjectMesh);
        if (static_cast<int>(cloud.size()) < params.min_points) continue;
        ObjectView view;
        view.cloud = std::move(cloud);
        view.pose = pose.name;
        view.affordance = pose.affordance;
        view.X_CT = X_TC.inverse();
        view.X_CO = view.X_CT * X_TO;
        view.light = light;
        views.push_back(std::move(view));
        done = true;
      }
      if (!done) {
        return FailedPreconditionError(
            model.category + " pose " + pose.name + ": no view with " +
            std::to_string(params.min_points) + " points in " +
            std::to_string(kAttempts) + " attempts");
      }
    }
  }
  return views;
}

StatusOr<DatasetStats> WriteViewDataset(const std::string& root,
                                        const ViewDatasetParams& params,
                                        const ProgressFn& progress) {
  if (params.instances < 1 || params.instances > 10000) {
    return InvalidArgumentError("instances must be in 1..10000");
  }
  if (params.views_per_pose < 1 || params.views_per_pose > 10000) {
    return InvalidArgumentError("views_per_pose must be in 1..10000");
  }
  if (params.ycb_views_per_pose < 0 || params.ycb_views_per_pose > 100000) {
    return InvalidArgumentError("ycb_views_per_pose must be in 0..100000");
  }
  if (params.min_points < 3) {
    return InvalidArgumentError("min_points must be at least 3");
  }
  RETURN_IF_ERROR(CheckCamera(params.camera));
  RETURN_IF_ERROR(CheckViewpoint(params.viewpoint));
  ASSIGN_OR_RETURN(const std::vector<std::string> categories,
                   ResolveCategories(params.categories));
  std::vector<ObjectModel> ycb;
  if (!params.ycb_root.empty()) {
    ASSIGN_OR_RETURN(ycb, LoadYcbModels(params.ycb_root));
  }
  RETURN_IF_ERROR(MakeDirs(root));

  const int total = static_cast<int>(categories.size()) * params.instances +
                    static_cast<int>(ycb.size());
  int done = 0;
  DatasetStats stats;
  json manifest_categories = json::object();

  // Writes every view of one instance and returns its manifest entry.
  auto write_instance = [&](const ObjectModel& model, int instance,
                            int views_per_pose, Rng& rng,
                            Rng* colour_rng) -> StatusOr<json> {
    const std::string name = model.category + "_" + std::to_string(instance);
    const fs::path dir = fs::path(root) / model.category / name;
    RETURN_IF_ERROR(MakeDirs(dir));
    ASSIGN_OR_RETURN(
        std::vector<ObjectView> views,
        RenderObjectViews(model, views_per_pose, params, rng, colour_rng));
    json poses = json::array();
    for (const auto& p : model.poses) {
      poses.push_back({{"name", p.name}, {"affordance", p.affordance}});
    }
    for (size_t i = 0; i < views.size(); ++i) {
      const ObjectView& view = views[i];
      const std::string stem = name + "_" + std::to_string(i + 1);
      RETURN_IF_ERROR(perception::WritePcdFile((dir / (stem + ".pcd")).string(),
                                               view.cloud));
      json gt = {{"category", model.category},
                 {"instance", name},
                 {"view", i + 1},
                 {"pose", view.pose},
                 {"affordance", view.affordance},
                 {"points", view.cloud.size()},
                 {"X_CO", MatrixJson(view.X_CO)},
                 {"table", TableJson(view.X_CT)},
                 {"table_normal", VectorJson(view.X_CT.linear().col(2))},
                 {"grasp_region_O", BoxJson(model.grasp_region_O)},
                 {"object_bounds_O", BoxJson(Bounds(model.mesh))},
                 {"parameters", ParametersJson(model)},
                 {"source", model.source == "parametric"
                                ? model.source
                                : fs::path(model.source)
                                      .lexically_relative(params.ycb_root)
                                      .string()},
                 {"camera", CameraJson(params.camera)}};
      if (colour_rng != nullptr) {
        gt["colour"] = {{"parts", PartColoursJson(model.colours)},
                        {"illumination", IlluminationJson(view.light)}};
      }
      RETURN_IF_ERROR(WriteJson(dir / (stem + ".json"), gt));
      stats.points += view.cloud.size();
      ++stats.files;
    }
    ++stats.instances;
    return json{{"name", name},
                {"views", views.size()},
                {"poses", poses},
                {"parameters", ParametersJson(model)}};
  };

  for (const std::string& category : categories) {
    json instances = json::array();
    for (int i = 1; i <= params.instances; ++i) {
      Rng rng = InstanceRng(params.seed, category, i);
      Rng colour_rng = ColourRng(params.seed, category, i);
      ASSIGN_OR_RETURN(ObjectModel model, MakeHouseholdObject(category, rng));
      if (params.colour) PaintObject(model, colour_rng);
      ASSIGN_OR_RETURN(json entry,
                       write_instance(model, i, params.views_per_pose, rng,
                                      params.colour ? &colour_rng : nullptr));
      instances.push_back(std::move(entry));
      if (progress) progress(++done, total);
    }
    manifest_categories[category] = {{"source", "parametric"},
                                     {"instances", instances}};
    ++stats.categories;
  }
  const int ycb_views = params.ycb_views_per_pose > 0
                            ? params.ycb_views_per_pose
                            : params.instances * params.views_per_pose;
  for (ObjectModel& model : ycb) {
    Rng rng = InstanceRng(params.seed, model.category, 1);
    Rng colour_rng = ColourRng(params.seed, model.category, 1);
    if (params.colour) PaintObject(model, colour_rng);
    ASSIGN_OR_RETURN(json entry,
                     write_instance(model, 1, ycb_views, rng,
                                    params.colour ? &colour_rng : nullptr));
    manifest_categories[model.category] = {
        {"source", "ycb"}, {"instances", json::array({std::move(entry)})}};
    ++stats.categories;
    if (progress) progress(++done, total);
  }
  json manifest = {
      {"generator", "engram datagen"},
      {"layout",
       "<category>/<category>_<instance>/"
       "<category>_<instance>_<view>.pcd (+ .json)"},
      {"seed", params.seed},
      {"instances_per_category", params.instances},
      {"views_per_pose", params.views_per_pose},
      {"ycb", !ycb.empty()},
      {"ycb_views_per_pose", ycb.empty() ? 0 : ycb_views},
      {"camera", CameraJson(params.camera)},
      {"viewpoint",
       {{"min_distance", params.viewpoint.min_distance},
        {"max_distance", params.viewpoint.max_distance},
        {"min_elevation_degrees", params.viewpoint.min_elevation_degrees},
        {"max_elevation_degrees", params.viewpoint.max_elevation_degrees}}},
      {"categories", manifest_categories},
      {"views", stats.files}};
  if (params.colour) manifest["colour"] = true;
  RETURN_IF_ERROR(WriteJson(fs::path(root) / "dataset.json", manifest));
  return stats;
}

namespace {

constexpr uint32_t kTableMesh = 0;
constexpr uint32_t kFloorMesh = 1;
constexpr uint32_t kFirstObjectMesh = 2;
constexpr uint32_t kTableLabel = 1;

uint32_t ObjectLabel(uint32_t object) { return 20 + 10 * object; }

}  // namespace

StatusOr<DatasetStats> WriteSceneDataset(const std::string& root,
                                         const SceneDatasetParams& params,
                                         const ProgressFn& progress) {
  if (params.scenes < 1 || params.scenes > 100000) {
    return InvalidArgumentError("scenes must be in 1..100000");
  }
  if (params.min_objects < 1 || params.max_objects < params.min_objects ||
      params.max_objects > 20) {
    return InvalidArgumentError(
        "objects: need 1 <= min_objects <= max_objects <= 20");
  }
  for (const int k : params.remove) {
    if (k < 0 || k >= params.max_objects) {
      return InvalidArgumentError("remove: object " + std::to_string(k) +
                                  " is not in 0..max_objects-1");
    }
  }
  RETURN_IF_ERROR(CheckCamera(params.camera));
  RETURN_IF_ERROR(CheckViewpoint(params.viewpoint));
  ASSIGN_OR_RETURN(const std::vector<std::string> categories,
                   ResolveCategories(params.categories));
  RETURN_IF_ERROR(MakeDirs(root));
  const std::set<int> removed(params.remove.begin(), params.remove.end());
  DatasetStats stats;
  std::set<std::string> used_categories;
  for (int s = 0; s < params.scenes; ++s) {
    Rng rng = InstanceRng(params.seed, "scene", s);
    Rng colour_stream = ColourRng(params.seed, "scene", s);
    Rng* colour_rng = params.colour ? &colour_stream : nullptr;
    const double table_x = rng.Uniform(0.9, 1.4),
                 table_y = rng.Uniform(0.6, 0.9);
    ASSIGN_OR_RETURN(auto caster, RayCaster::Create());
    std::vector<PartColour> table_colour, floor_colour;
    RETURN_IF_ERROR(
        caster->AddMesh(PaintedBox({table_x, table_y, 0.03}, {0, 0, -0.03},
                                   "table", colour_rng, &table_colour),
                        kTableMesh));
    RETURN_IF_ERROR(
        caster->AddMesh(PaintedBox({8, 8, 0.01}, {0, 0, -0.75}, "floor",
                                   colour_rng, &floor_colour),
                        kFloorMesh));
    const int count =
        params.min_objects + static_cast<int>(rng.Below(static_cast<uint64_t>(
                                 params.max_objects - params.min_objects + 1)));
    struct Placed {
      ObjectModel model;
      StablePose pose;
      Eigen::Isometry3d X_TO;
      double radius;
    };
    std::vector<Placed> placed;
    for (int k = 0; k < count; ++k) {
      const std::string& category = categories[rng.Below(categories.size())];
      ASSIGN_OR_RETURN(ObjectModel model, MakeHouseholdObject(category, rng));
      if (colour_rng != nullptr) PaintObject(model, *colour_rng);
      const StablePose pose = model.poses[rng.Below(model.poses.size())];
      const Eigen::Matrix3d R_TO =
          AxisAngle(Eigen::Vector3d::UnitZ(), rng.Uniform(0, 360)) * pose.R_TO;
      Eigen::Isometry3d X_TO = RestingPose(model.mesh, R_TO);
      const Eigen::AlignedBox3d box = Bounds(Transformed(model.mesh, X_TO));
      const double radius =
          0.5 * std::hypot(box.sizes().x(), box.sizes().y()) + 0.01;
      const double free_x = table_x / 2 - radius, free_y = table_y / 2 - radius;
      bool ok = false;
      for (int attempt = 0; attempt < 100 && !ok && free_x > 0 && free_y > 0;
           ++attempt) {
        const double x = rng.Uniform(-free_x, free_x);
        const double y = rng.Uniform(-free_y, free_y);
        ok = true;
        for (const Placed& p : placed) {
          const Eigen::Vector2d d(p.X_TO.translation().x() - x,
                                  p.X_TO.translation().y() - y);
          if (d.norm() < p.radius + radius) ok = false;
        }
        if (ok) X_TO.translation() += Eigen::Vector3d(x, y, 0);
      }
      if (!ok) continue;
      placed.push_back({std::move(model), pose, X_TO, radius});
    }
    if (!removed.empty() &&
        *removed.rbegin() >= static_cast<int>(placed.size())) {
      return InvalidArgumentError("remove: scene " + std::to_string(s + 1) +
                                  " has " + std::to_string(placed.size()) +
                                  " objects; there is no object " +
                                  std::to_string(*removed.rbegin()));
    }
    for (size_t k = 0; k < placed.size(); ++k) {
      if (removed.count(static_cast<int>(k)) != 0) continue;
      RETURN_IF_ERROR(
          caster->AddMesh(Transformed(placed[k].model.mesh, placed[k].X_TO),
                          kFirstObjectMesh + static_cast<uint32_t>(k)));
    }
    RETURN_IF_ERROR(caster->Commit());
    const Eigen::Vector3d target(rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1),
                                 0.05);
    const Eigen::Isometry3d X_TC =
        RandomViewpoint(target, params.viewpoint, rng);
    Illumination light;
    if (colour_rng != nullptr) light = DrawIllumination(*colour_rng);
    const DepthFrame frame =
        colour_rng == nullptr
            ? RenderDepth(*caster, X_TC, params.camera, rng)
            : RenderRgbd(*caster, X_TC, params.camera, rng, light, *colour_rng);
    perception::PointCloud cloud = ToOrganizedCloud(frame, params.camera);
    cloud.labels.resize(cloud.size());
    std::vector<size_t> visible(placed.size(), 0);
    for (size_t i = 0; i < cloud.size(); ++i) {
      const uint32_t id = frame.mesh_id[i];
      if (id == DepthFrame::kNoMesh || !std::isfinite(frame.depth[i])) {
        cloud.labels[i] = 0;
      } else if (id == kTableMesh) {
        cloud.labels[i] = kTableLabel;
      } else if (id == kFloorMesh) {
        // mOSD crops everything but the table and the objects to NaN.
        const double nan = std::numeric_limits<double>::quiet_NaN();
        cloud.points[i] = perception::Point(nan, nan, nan);
        cloud.labels[i] = 0;
        if (cloud.has_colors()) cloud.colors[i] = {0, 0, 0};
      } else {
        const uint32_t k = id - kFirstObjectMesh;
        cloud.labels[i] = ObjectLabel(k);
        ++visible[k];
      }
    }
    const std::string stem = "scene_" + std::to_string(s + 1);
    RETURN_IF_ERROR(perception::WritePcdFile(
        (fs::path(root) / (stem + ".pcd")).string(), cloud));
    const Eigen::Isometry3d X_CT = X_TC.inverse();
    json objects = json::array();
    for (size_t k = 0; k < placed.size(); ++k) {
      if (removed.count(static_cast<int>(k)) != 0) continue;
      const Placed& p = placed[k];
      used_categories.insert(p.model.category);
      json object = {{"label", ObjectLabel(static_cast<uint32_t>(k))},
                     {"category", p.model.category},
                     {"pose", p.pose.name},
                     {"affordance", p.pose.affordance},
                     {"visible_points", visible[k]},
                     {"X_CO", MatrixJson(X_CT * p.X_TO)},
                     {"object_bounds_O", BoxJson(Bounds(p.model.mesh))},
                     {"grasp_region_O", BoxJson(p.model.grasp_region_O)},
                     {"parameters", ParametersJson(p.model)}};
      if (colour_rng != nullptr) {
        object["colour"] = {{"parts", PartColoursJson(p.model.colours)}};
      }
      objects.push_back(std::move(object));
    }
    json gt = {{"scene", s + 1},
               {"labels",
                {{"0", "no return, or background (NaN)"},
                 {"1", "table"},
                 {"20+10k", "object k (k from 0)"}}},
               {"table", TableJson(X_CT)},
               {"table_normal", VectorJson(X_CT.linear().col(2))},
               {"table_size", {table_x, table_y}},
               {"objects", objects},
               {"removed", removed},
               {"camera", CameraJson(params.camera)}};
    if (colour_rng != nullptr) {
      gt["colour"] = {{"table", PartColoursJson(table_colour)},
                      {"floor", PartColoursJson(floor_colour)},
                      {"illumination", IlluminationJson(light)}};
    }
    RETURN_IF_ERROR(WriteJson(fs::path(root) / (stem + ".json"), gt));
    ++stats.files;
    stats.points += cloud.size();
    stats.instances += static_cast<int>(objects.size());
    if (progress) progress(s + 1, params.scenes);
  }
  stats.categories = static_cast<int>(used_categories.size());
  return stats;
}

}  // namespace engram::datagen
