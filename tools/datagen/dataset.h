// The labelled datasets of `engram datagen`: partial object views in the
// Washington RGB-D layout, and table-top scenes in the mOSD convention.
//
// Views: <root>/<category>/<category>_<instance>/<category>_<instance>_<view>
// .pcd (the object's points only, in the camera frame) with a .json beside
// each (category, instance, stable pose, affordance, X_CO, the table plane
// and normal in the camera frame, the grasp region, the camera), plus
// <root>/dataset.json describing the whole set. Scenes: <root>/scene_<i>.pcd,
// an organized 640x480 cloud with a per-point `label` in the mOSD convention
// (0 NaN: no return, or background such as the floor, cropped as mOSD does;
// 1 table; 20 + 10 k object k from 0) and <root>/scene_<i>.json.
//
// With colour (the default) every point also has an rgb colour: the
// instance's parts painted from their palettes (colour_palette.h), seen
// under each view's illumination with sensor noise (RenderRgbd), and each
// view's JSON names the colour family drawn for each part.
//
// Deterministic: every instance draws from its own Rng seeded from (seed,
// category, instance), so the same parameters give the same bytes, and
// adding a category does not change the others. Colour draws come from a
// second Rng of the same triple (ColourRng), so the points are the same
// with colour and without. Not thread-safe (writes files); one call per
// output directory.
#ifndef ENGRAM_TOOLS_DATAGEN_DATASET_H_
#define ENGRAM_TOOLS_DATAGEN_DATASET_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/random.h"
#include "common/status.h"
#include "perception/point_cloud.h"
#include "tools/datagen/depth_camera.h"
#include "tools/datagen/household.h"

namespace engram::datagen {

/// Where the simulated camera may stand: looking at the object (or table)
/// centre from `distance` metres, `elevation` degrees above the table, any
/// azimuth.
struct ViewpointParams {
  double min_distance = 0.6;
  double max_distance = 1.1;
  double min_elevation_degrees = 25.0;
  double max_elevation_degrees = 70.0;
};

struct ViewDatasetParams {
  uint64_t seed = 1;
  /// Household categories to generate; empty = all of HouseholdCategories().
  std::vector<std::string> categories;
  /// Instances per household category and views per stable pose of each.
  int instances = 10;
  int views_per_pose = 8;
  /// The YCB mesh folder (../shared/data/meshes/ycb); empty = none.
  std::string ycb_root;
  /// Views per stable pose of each YCB object (one instance each); 0 =
  /// instances * views_per_pose, so that a YCB category has as many views as
  /// a household one.
  int ycb_views_per_pose = 0;
  DepthCameraParams camera;
  ViewpointParams viewpoint;
  /// A view with fewer object points is drawn again (up to 20 times).
  int min_points = 60;
  /// Paint the objects and write an rgb field and the colour ground truth;
  /// false writes exactly what the generator wrote before it had colour.
  bool colour = true;
};

/// One rendered view of one object in one pose.
struct ObjectView {
  perception::PointCloud cloud;  // object points, camera frame
  std::string pose;
  std::string affordance;
  Eigen::Isometry3d X_CO = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_CT = Eigen::Isometry3d::Identity();  // table frame
  /// The view's light (meaningful when the cloud has colours).
  Illumination light;
};

struct DatasetStats {
  int categories = 0;
  int instances = 0;
  /// Views (view mode) or scenes (scene mode) written.
  int files = 0;
  size_t points = 0;
};

/// Called after each instance (view mode) or scene with (done, total).
using ProgressFn = std::function<void(int done, int total)>;

/// The Rng of one instance: a SplitMix64 mix of the seed, the category name
/// and the instance number.
Rng InstanceRng(uint64_t seed, const std::string& category, int instance);

/// The colour Rng of the same instance: another stream of the same triple,
/// so that colour draws never shift the geometric ones.
Rng ColourRng(uint64_t seed, const std::string& category, int instance);

/// Renders `views_per_pose` views of `model` in each of its stable poses;
/// with `colour_rng`, in colour (each view's Illumination and the colour
/// noise drawn from it; `rng` draws exactly what it draws without).
/// InvalidArgument if views_per_pose < 1; Internal if Embree fails;
/// FailedPrecondition if a pose never shows `params.min_points` points.
StatusOr<std::vector<ObjectView>> RenderObjectViews(
    const ObjectModel& model, int views_per_pose,
    const ViewDatasetParams& params, Rng& rng, Rng* colour_rng = nullptr);

/// Writes the view dataset under `root` (created if missing). Errors:
/// InvalidArgument for bad params (each names the field) or an unknown
/// category; NotFound for a missing ycb_root; Internal for I/O failures.
StatusOr<DatasetStats> WriteViewDataset(const std::string& root,
                                        const ViewDatasetParams& params,
                                        const ProgressFn& progress = {});

struct SceneDatasetParams {
  uint64_t seed = 1;
  int scenes = 10;
  int min_objects = 2;
  int max_objects = 5;
  /// Household categories to draw objects from; empty = all.
  std::vector<std::string> categories;
  DepthCameraParams camera;
  ViewpointParams viewpoint{0.9, 1.5, 35.0, 65.0};
  /// Objects (k from 0, as in the labels 20 + 10 k) left out of every
  /// scene: the same table, objects and camera pose, rendered without them
  /// (a robot that took them away; the clear_table examples). Their labels
  /// stay unused and the ground truth lists them under "removed".
  std::vector<int> remove;
  /// As ViewDatasetParams::colour (the table and floor are painted too).
  bool colour = true;
};

/// Writes `scenes` organized scene clouds with labels and their ground
/// truth under `root`. Errors as WriteViewDataset; InvalidArgument naming
/// "remove" for an index the scene has no object for.
StatusOr<DatasetStats> WriteSceneDataset(const std::string& root,
                                         const SceneDatasetParams& params,
                                         const ProgressFn& progress = {});

}  // namespace engram::datagen

#endif  // ENGRAM_TOOLS_DATAGEN_DATASET_H_
