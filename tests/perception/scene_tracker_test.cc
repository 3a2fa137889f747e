#include "perception/scene_tracker.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "common/random.h"
#include "tests/testing/status_matchers.h"

namespace engram::perception {
namespace {

using ::engram::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

TrackObservation Obs(double x, double y, double dx = 0.08, double dy = 0.06,
                     double dz = 0.12) {
  TrackObservation o;
  o.center = Eigen::Vector3d(x, y, dz / 2);
  o.dimensions = Eigen::Vector3d(dx, dy, dz);
  return o;
}

TEST(SceneTrackerTest, NewObjectsGetNewIdsInOrder) {
  SceneTracker tracker;
  StatusOr<TrackerUpdate> u = tracker.Update({Obs(0, 0), Obs(0.3, 0)});
  ASSERT_OK(u.status());
  EXPECT_THAT(u->track_ids, ElementsAre(1, 2));
  EXPECT_THAT(u->created, ElementsAre(1, 2));
  EXPECT_EQ(u->frame, 1);
  u = tracker.Update({Obs(0.3, 0.01), Obs(0.01, 0), Obs(-0.3, 0.2)});
  ASSERT_OK(u.status());
  EXPECT_THAT(u->track_ids, ElementsAre(2, 1, 3));
  EXPECT_THAT(u->created, ElementsAre(3));
  EXPECT_TRUE(u->ended.empty());
}

TEST(SceneTrackerTest, TrackSurvivesMissedFramesThenEnds) {
  TrackerParams params;
  params.max_missed = 2;
  SceneTracker tracker(params);
  ASSERT_OK(tracker.Update({Obs(0, 0), Obs(0.3, 0)}).status());
  ASSERT_OK(tracker.Update({Obs(0, 0)}).status());
  ASSERT_OK(tracker.Update({Obs(0, 0)}).status());
  ASSERT_EQ(tracker.tracks().size(), 2u);
  EXPECT_EQ(tracker.tracks()[1].missed, 2);
  // Back after two missed frames: the same ID.
  StatusOr<TrackerUpdate> u = tracker.Update({Obs(0, 0), Obs(0.3, 0)});
  ASSERT_OK(u.status());
  EXPECT_THAT(u->track_ids, ElementsAre(1, 2));
  for (int i = 0; i < 3; ++i) {
    u = tracker.Update({Obs(0, 0)});
    ASSERT_OK(u.status());
  }
  EXPECT_THAT(u->ended, ElementsAre(2));
  ASSERT_EQ(tracker.tracks().size(), 1u);
  // A later object at the same place is new: IDs are never reused.
  u = tracker.Update({Obs(0, 0), Obs(0.3, 0)});
  ASSERT_OK(u.status());
  EXPECT_THAT(u->track_ids, ElementsAre(1, 3));
}

TEST(SceneTrackerTest, GatesRefuseFarOrDifferentObjects) {
  SceneTracker tracker;
  ASSERT_OK(tracker.Update({Obs(0, 0)}).status());
  const Track& t = tracker.tracks()[0];
  EXPECT_GE(tracker.Cost(t, Obs(0.02, 0)), 0.0);
  EXPECT_LT(tracker.Cost(t, Obs(0.5, 0)), 0.0);
  EXPECT_LT(tracker.Cost(t, Obs(0, 0, 0.3, 0.3, 0.3)), 0.0);
  TrackObservation shaped = Obs(0, 0);
  shaped.shape.assign(4, 0.0f);
  Track with_shape = t;
  with_shape.shape = {1.5f, 1.5f, 0.0f, 0.0f};
  shaped.shape = {0.0f, 0.0f, 1.5f, 1.5f};
  EXPECT_LT(tracker.Cost(with_shape, shaped), 0.0);
}

TEST(SceneTrackerTest, ConstantVelocityFollowsFastObject) {
  // 6 cm per frame with 4 cm spacing to a second, still object: only the
  // prediction keeps them apart.
  SceneTracker tracker;
  std::map<int64_t, int> seen;
  for (int f = 0; f < 20; ++f) {
    const double x = 0.06 * f;
    StatusOr<TrackerUpdate> u = tracker.Update({Obs(x, 0), Obs(0.5, 0.3)});
    ASSERT_OK(u.status());
    EXPECT_EQ(u->track_ids[0], 1) << "frame " << f;
    EXPECT_EQ(u->track_ids[1], 2) << "frame " << f;
  }
  EXPECT_NEAR(tracker.tracks()[0].velocity.x(), 0.06, 0.01);
}

// What tracking must hold: objects moved up to 3 cm and rotated up to 10
// degrees per frame, frames dropped, objects added and removed: no ID switch,
// new IDs exactly for new objects. Here on box observations with noise; the
// same on rendered scenes through detection is in
// tests/server/scene_tracking_test.cc.
TEST(SceneTrackerTest, RandomWalksKeepIdsProperty) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    Rng rng(seed);
    SceneTracker tracker;
    struct Truth {
      int name;
      Eigen::Vector3d p;
      Eigen::Vector3d dims;
      double yaw;
    };
    std::vector<Truth> objects;
    // Where objects were removed lately: a new object placed there within
    // max_missed frames is indistinguishable from the old one coming back,
    // for any tracker, so the generator keeps new objects clear of them.
    std::vector<Eigen::Vector3d> removed_at;
    int next_name = 0;
    auto add = [&] {
      for (int attempt = 0; attempt < 50; ++attempt) {
        Eigen::Vector3d p(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.35, 0.35), 0);
        bool free = true;
        for (const Truth& o : objects) free &= (o.p - p).norm() > 0.15;
        for (const Eigen::Vector3d& r : removed_at)
          free &= (r - p).norm() > 0.25;
        if (!free) continue;
        objects.push_back(
            {next_name++, p,
             Eigen::Vector3d(rng.Uniform(0.05, 0.15), rng.Uniform(0.04, 0.1),
                             rng.Uniform(0.05, 0.25)),
             rng.Uniform(0, 3.14)});
        return;
      }
    };
    for (int i = 0; i < 4; ++i) add();
    std::map<int, int64_t> id_of;  // truth name -> track id
    std::set<int64_t> ids_used;
    for (int frame = 0; frame < 60; ++frame) {
      // Move: up to 3 cm, keeping 15 cm apart and on the table.
      for (Truth& o : objects) {
        for (int attempt = 0; attempt < 10; ++attempt) {
          const double step = rng.Uniform(0, 0.03);
          const double dir = rng.Uniform(0, 6.283);
          Eigen::Vector3d p =
              o.p + step * Eigen::Vector3d(std::cos(dir), std::sin(dir), 0);
          bool free = std::abs(p.x()) < 0.6 && std::abs(p.y()) < 0.4;
          for (const Truth& other : objects) {
            if (other.name != o.name) free &= (other.p - p).norm() > 0.15;
          }
          if (free) {
            o.p = p;
            break;
          }
        }
        o.yaw += rng.Uniform(-0.1745, 0.1745);
      }
      if (frame % 10 == 5 && objects.size() > 2) {
        const size_t k = rng.Below(objects.size());
        id_of.erase(objects[k].name);
        removed_at.push_back(objects[k].p);
        objects.erase(objects.begin() + static_cast<long>(k));
      }
      if (frame % 10 == 8 && objects.size() < 6) add();
      if (frame % 7 == 3) continue;  // a dropped frame
      std::vector<TrackObservation> obs;
      for (const Truth& o : objects) {
        TrackObservation t;
        t.center = o.p + Eigen::Vector3d(0.003 * rng.Normal(),
                                         0.003 * rng.Normal(), o.dims.z() / 2);
        // An upright box of a turned object keeps its side lengths, up to
        // noise.
        t.dimensions = o.dims * (1 + 0.03 * rng.Normal());
        obs.push_back(t);
      }
      StatusOr<TrackerUpdate> u = tracker.Update(obs);
      ASSERT_OK(u.status());
      size_t new_objects = 0;
      for (size_t i = 0; i < objects.size(); ++i) {
        const int name = objects[i].name;
        const int64_t id = u->track_ids[i];
        auto it = id_of.find(name);
        if (it == id_of.end()) {
          EXPECT_TRUE(ids_used.insert(id).second)
              << "seed " << seed << " frame " << frame << ": new object "
              << name << " got the used ID " << id;
          id_of[name] = id;
          ++new_objects;
        } else {
          EXPECT_EQ(it->second, id) << "seed " << seed << " frame " << frame
                                    << ": ID switch of object " << name;
        }
      }
      EXPECT_EQ(u->created.size(), new_objects)
          << "seed " << seed << " frame " << frame;
    }
  }
}

TEST(SceneTrackerTest, BadObservationIsRefusedAndChangesNothing) {
  SceneTracker tracker;
  TrackObservation bad = Obs(0, 0);
  bad.center.x() = std::nan("");
  EXPECT_THAT(tracker.Update({Obs(0, 0), bad}).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("/objects/1")));
  EXPECT_EQ(tracker.frame(), 0);
  EXPECT_TRUE(tracker.tracks().empty());
}

TEST(SceneTrackerTest, ValidateParamsNamesField) {
  TrackerParams p;
  p.max_distance = 0;
  EXPECT_THAT(ValidateTrackerParams(p), StatusIs(StatusCode::kInvalidArgument,
                                                 HasSubstr("max_distance")));
  p = {};
  p.alpha = 2;
  EXPECT_THAT(ValidateTrackerParams(p),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("alpha")));
}

}  // namespace
}  // namespace engram::perception
