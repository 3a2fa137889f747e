// What the scene use cases (server/scene_service.h) take and answer: plain
// domain values (perception types, Eigen vectors, the knowledge results of
// server/knowledge_results.h), no JSON. The wire layer (server/wire_scene.h)
// decodes a scene request into a SceneInput and encodes the answers.
#ifndef ENGRAM_SERVER_SCENE_RESULTS_H_
#define ENGRAM_SERVER_SCENE_RESULTS_H_

#include <Eigen/Core>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "models/category_model.h"
#include "perception/oriented_box.h"
#include "perception/point_cloud.h"

namespace engram::server {

/// What a robot's camera sees, as SceneService::PostScene takes it.
struct SceneInput {
  /// The scene; organized (width * height, row-major, non-finite points
  /// kept) when height > 1, finite points otherwise.
  perception::PointCloud cloud;
  /// The frame the cloud is in; answers' boxes are in it too.
  std::string frame = "world";
  /// The table's up direction in the cloud's frame, when the robot knows it
  /// (given, or from its sensor pose); unit length.
  std::optional<Eigen::Vector3d> up;
  /// Where the sensor was, in the cloud's frame (the origin when unset).
  std::optional<Eigen::Vector3d> viewpoint;
  /// Answer each object's point indices into `cloud`.
  bool include_indices = false;
};

/// One tracked object of a robot's working memory, as it is now.
struct ObjectSnapshot {
  int64_t track_id = 0;
  /// The object's upright box in the frame of the robot's scene.
  perception::OrientedBox box;
  size_t points = 0;
  /// The cached recognition: the category ("Unknown" for none of the
  /// taught ones; absent before anything is taught) with whether it is
  /// known, the nearest category, the calibrated confidence and the raw
  /// posterior of the nearest, the best scores, and the affordance (absent
  /// when the object was never recognised).
  std::optional<std::string> category;
  std::optional<bool> known;
  std::optional<std::string> nearest;
  std::optional<double> confidence;
  std::optional<double> posterior;
  std::vector<models::CategoryScore> scores;
  std::optional<std::string> affordance;
  int64_t first_frame = 0;
  int64_t last_frame = 0;
  int missed = 0;
  /// Indices of the object's points in the latest scene (only when the
  /// request asked for them).
  std::optional<std::vector<int>> indices;
  /// The epoch of the working memory the TrackID is of: only in the answer
  /// for one object (SceneService::GetObject); lists carry one for all.
  std::optional<std::string> epoch;
};

/// The table detection found, in the cloud's frame.
struct TableEstimate {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

/// Milliseconds per stage of one scene request (thread CPU time; `total`
/// wall time).
struct SceneTimings {
  double decode = 0, filter = 0, plane = 0, clusters = 0, descriptors = 0,
         recognition = 0, total = 0;
};

/// SceneService::PostScene: the robot's frame and the objects of this
/// scene, in detection order.
struct SceneResult {
  std::string robot;
  /// The epoch of the robot's working memory (server/working_memory.h): its
  /// TrackIDs are of this epoch.
  std::string epoch;
  int64_t frame = 0;
  /// Absent when detection found no table.
  std::optional<TableEstimate> table;
  std::vector<ObjectSnapshot> objects;
  SceneTimings timing_ms;
};

/// SceneService::ListObjects: the robot's world model, by TrackID.
struct ObjectList {
  std::string robot;
  std::string epoch;
  int64_t frame = 0;
  std::vector<ObjectSnapshot> objects;
};

struct RobotSummary {
  std::string robot;
  /// Scenes the robot has posted.
  int64_t frames = 0;
  size_t objects = 0;
  /// When its latest scene arrived.
  std::chrono::system_clock::time_point updated;
};

/// SceneService::LatestScene: the latest scene thinned for display, built
/// once per frame.
struct DisplayScene {
  int64_t frame = 0;
  /// At most SceneOptions::display_points finite points, with the scene's
  /// colours when it has them.
  perception::PointCloud cloud;
};

}  // namespace engram::server

#endif  // ENGRAM_SERVER_SCENE_RESULTS_H_
