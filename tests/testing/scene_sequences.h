// Generated scene sequences for the tracking tests, demos and benchmarks:
// household objects (tools/datagen) on a table, rendered by the simulated
// RGB-D camera from a fixed viewpoint as organized 640x480 clouds, frame
// after frame, while the objects move (up to max_step metres and
// max_turn_deg about the table normal per frame), some frames are marked
// dropped (not sent), and objects are added and removed on a schedule.
// Every pixel carries the name (1, 2, ...) of the object it sees (0: table
// or nothing), so a test can tell which detection is which object.
// Seeded and deterministic; not thread-safe (one generator per thread).
#ifndef ENGRAM_TESTS_TESTING_SCENE_SEQUENCES_H_
#define ENGRAM_TESTS_TESTING_SCENE_SEQUENCES_H_

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "perception/point_cloud.h"

namespace engram::testing {

struct SceneSequenceParams {
  uint64_t seed = 1;
  int frames = 20;
  int initial_objects = 4;
  double max_step = 0.03;
  double max_turn_deg = 10.0;
  /// Every drop_every-th frame (from drop_offset) is dropped; 0: none.
  int drop_every = 6;
  int drop_offset = 4;
  /// Frames at which one object is removed / a new one is added (new
  /// objects keep clear of the places objects were removed from).
  std::vector<int> remove_at = {7};
  std::vector<int> add_at = {11};
  /// Categories objects are drawn from (tools/datagen/household.h). The
  /// default ones are simple shapes, so that the tracking tests test
  /// tracking; tests/perception/household_segmentation_test.cc detects
  /// mugs, cups, teapots, bottles, pots and fruit in these scenes.
  std::vector<std::string> categories = {"can", "cereal_box", "jar"};
};

struct SceneFrame {
  /// Organized, camera frame; `labels` = object name per pixel (0 none).
  perception::PointCloud cloud;
  bool dropped = false;
  /// Names of the objects on the table, and their categories.
  std::vector<int> objects;
  std::vector<std::string> categories;
  /// The table's up direction in the camera frame.
  Eigen::Vector3d table_normal = Eigen::Vector3d::UnitZ();
  /// The camera C in the table frame T (z up, on the table's top face): the
  /// pose a robot's base frame would give.
  Eigen::Isometry3d X_TC = Eigen::Isometry3d::Identity();
};

/// The whole sequence. Errors from the renderer (Internal) or the
/// household models (NotFound for an unknown category).
StatusOr<std::vector<SceneFrame>> GenerateSceneSequence(
    const SceneSequenceParams& params);

/// A still table: `objects` objects in `frames` frames, none dropped,
/// removed or added (the other parameters as SceneSequenceParams').
SceneSequenceParams StillScene(uint64_t seed, int frames = 3, int objects = 3);

/// StillScene(seed)'s frames, generated once per seed for the process (the
/// end-to-end tests post them). Stops the test program if they cannot be
/// made. Thread-safe.
const std::vector<SceneFrame>& StillSceneFrames(uint64_t seed);

/// The object name most of `indices` see in `frame` (0 if none).
int MajorityObject(const SceneFrame& frame,
                   const std::vector<int64_t>& indices);

}  // namespace engram::testing

#endif  // ENGRAM_TESTS_TESTING_SCENE_SEQUENCES_H_
