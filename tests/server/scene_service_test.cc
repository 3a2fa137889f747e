// Scene use cases in process: tracking through detection on generated
// scene sequences of simple shapes and of household objects (what tracking
// must hold: no ID switches, new IDs exactly for new objects), two robots
// sharing knowledge but not working memory, and the by-TrackID teaching
// actions.
#include "server/scene_service.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "common/check.h"
#include "storage/sqlite_store.h"
#include "tests/testing/scene_sequences.h"
#include "tests/testing/status_matchers.h"

namespace engram::server {
namespace {

using ::engram::testing::SceneFrame;
using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

// The frame's organized cloud (its points only) in the camera's frame.
SceneInput InputOf(const SceneFrame& frame) {
  SceneInput in;
  in.frame = "camera";
  in.cloud.points = frame.cloud.points;
  in.cloud.width = frame.cloud.width;
  in.cloud.height = frame.cloud.height;
  in.include_indices = true;
  return in;
}

std::vector<int64_t> Indices(const ObjectSnapshot& o) {
  return std::vector<int64_t>(o.indices->begin(), o.indices->end());
}

class SceneServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto store = storage::OpenSqliteStore(":memory:");
    ASSERT_OK(store.status());
    store_ = *std::move(store);
    auto k = KnowledgeService::Open(store_.get(), ServiceOptions{});
    ASSERT_OK(k.status());
    knowledge_ = *std::move(k);
    scenes_ = std::make_unique<SceneService>(knowledge_.get());
  }

  std::unique_ptr<storage::KnowledgeStore> store_;
  std::unique_ptr<KnowledgeService> knowledge_;
  std::unique_ptr<SceneService> scenes_;
};

std::vector<SceneFrame> MakeSequence(std::vector<std::string> categories) {
  testing::SceneSequenceParams params;
  params.seed = 7;
  params.frames = 16;
  params.remove_at = {6};
  params.add_at = {9};
  if (!categories.empty()) params.categories = std::move(categories);
  auto f = testing::GenerateSceneSequence(params);
  KS_CHECK(f.ok());
  return *std::move(f);
}

// Cans, cereal boxes and jars: simple shapes, so that a failure is
// tracking's.
const std::vector<SceneFrame>& Sequence() {
  static const auto* frames = new std::vector<SceneFrame>(MakeSequence({}));
  return *frames;
}

// What a robot's table holds: handles, hollow and round objects.
const std::vector<SceneFrame>& HouseholdSequence() {
  static const auto* frames = new std::vector<SceneFrame>(
      MakeSequence({"mug", "cup", "bottle", "teapot", "apple", "bowl"}));
  return *frames;
}

// Posts every frame of `frames` as robot r1 and checks the track IDs
// against the generator's object names.
void ExpectIdsFollowObjects(SceneService& scenes,
                            const std::vector<SceneFrame>& frames) {
  std::map<int, int64_t> id_of;      // object name -> track id
  std::map<int64_t, int> object_of;  // track id -> object name
  size_t detections = 0, expected = 0, added_seen = 0;
  int last_name = 0;
  for (const SceneFrame& frame : frames) {
    for (int n : frame.objects) last_name = std::max(last_name, n);
    if (frame.dropped) continue;
    StatusOr<SceneResult> out = scenes.PostScene("r1", InputOf(frame));
    ASSERT_OK(out.status());
    expected += frame.objects.size();
    for (const ObjectSnapshot& o : out->objects) {
      ASSERT_TRUE(o.indices.has_value());
      const int name = testing::MajorityObject(frame, Indices(o));
      ASSERT_NE(name, 0) << "frame " << out->frame << ": track " << o.track_id
                         << " sees no object";
      ++detections;
      auto known = id_of.find(name);
      if (known == id_of.end()) {
        EXPECT_EQ(object_of.count(o.track_id), 0u)
            << "frame " << out->frame << ": new object " << name
            << " took the ID " << o.track_id << " of object "
            << object_of[o.track_id];
        EXPECT_EQ(o.first_frame, out->frame);
        id_of[name] = o.track_id;
        object_of[o.track_id] = name;
        if (name > 4) ++added_seen;
      } else {
        EXPECT_EQ(known->second, o.track_id)
            << "frame " << out->frame << ": ID switch of object " << name;
      }
    }
  }
  EXPECT_EQ(detections, expected) << "every object detected in every frame";
  EXPECT_EQ(added_seen, 1u) << "the added object got a new ID";
  EXPECT_EQ(id_of.size(), static_cast<size_t>(last_name));
  // The removed object's track ended after max_missed frames.
  StatusOr<ObjectList> list = scenes.ListObjects("r1");
  ASSERT_OK(list.status());
  EXPECT_EQ(list->objects.size(), frames.back().objects.size());
}

TEST_F(SceneServiceTest, TracksKeepIdsThroughMotionDropsAdditionsRemovals) {
  ExpectIdsFollowObjects(*scenes_, Sequence());
}

TEST_F(SceneServiceTest, HouseholdObjectsKeepTheirIdsToo) {
  ExpectIdsFollowObjects(*scenes_, HouseholdSequence());
}

TEST_F(SceneServiceTest, BaseFrameCloudWithViewpointFindsTheSameObjects) {
  // A robot that sends its clouds in its base frame (here the table's, T)
  // says where its camera was and which way is up.
  const SceneFrame& frame = Sequence().front();
  StatusOr<SceneResult> in_C =
      scenes_->PostScene("camera_frame", InputOf(frame));
  ASSERT_OK(in_C.status());
  ASSERT_EQ(in_C->objects.size(), frame.objects.size());
  SceneInput r = InputOf(frame);
  for (perception::Point& p : r.cloud.points) p = frame.X_TC * p;
  r.frame = "base";
  r.viewpoint = frame.X_TC.translation();
  r.up = Eigen::Vector3d(0, 0, 1);
  StatusOr<SceneResult> in_T = scenes_->PostScene("base_frame", r);
  ASSERT_OK(in_T.status());
  ASSERT_EQ(in_T->objects.size(), in_C->objects.size());
  ASSERT_TRUE(in_T->table.has_value());
  EXPECT_GT(in_T->table->normal[2], 0.999);
  EXPECT_NEAR(in_T->table->point[2], 0.0, 0.005);
  for (size_t k = 0; k < in_C->objects.size(); ++k) {
    const Eigen::Vector3d c = in_C->objects[k].box.center();
    const Eigen::Vector3d t = in_T->objects[k].box.center();
    const Eigen::Vector3d expected = frame.X_TC * c;
    EXPECT_LT((expected - t).norm(), 0.002) << "object " << k;
    EXPECT_EQ(*in_T->objects[k].indices, *in_C->objects[k].indices);
  }
}

TEST_F(SceneServiceTest, TwoRobotsShareKnowledgeNotWorkingMemory) {
  const SceneFrame& first = Sequence().front();
  StatusOr<SceneResult> r1 = scenes_->PostScene("r1", InputOf(first));
  ASSERT_OK(r1.status());
  ASSERT_EQ(r1->objects.size(), first.objects.size());
  // Nothing taught yet: no category, a normal answer.
  for (const ObjectSnapshot& o : r1->objects) {
    EXPECT_FALSE(o.category.has_value());
  }
  EXPECT_THAT(scenes_->ListObjects("r2").status(),
              StatusIs(StatusCode::kNotFound, HasSubstr("'r2'")));
  // r1 teaches each object's category by TrackID.
  std::map<int64_t, std::string> taught;
  for (const ObjectSnapshot& o : r1->objects) {
    const int name = testing::MajorityObject(first, Indices(o));
    const size_t k = static_cast<size_t>(
        std::find(first.objects.begin(), first.objects.end(), name) -
        first.objects.begin());
    ASSERT_LT(k, first.categories.size());
    const std::string category = first.categories[k] + std::to_string(name);
    ASSERT_OK(scenes_->TeachCategory("r1", o.track_id, category, false, "t")
                  .status());
    taught[o.track_id] = category;
  }
  // r1's world model shows them at once.
  StatusOr<ObjectList> l1 = scenes_->ListObjects("r1");
  ASSERT_OK(l1.status());
  for (const ObjectSnapshot& o : l1->objects) {
    EXPECT_EQ(o.category.value_or("none"), taught[o.track_id]);
  }
  // r2 sees the same table three frames later (the objects moved and
  // turned): its own tracks, from ID 1, recognised with r1's knowledge.
  const SceneFrame& later = Sequence()[3];
  StatusOr<SceneResult> r2 = scenes_->PostScene("r2", InputOf(later));
  ASSERT_OK(r2.status());
  EXPECT_EQ(r2->frame, 1);
  size_t correct = 0;
  for (const ObjectSnapshot& o : r2->objects) {
    ASSERT_TRUE(o.category.has_value());
    const int name = testing::MajorityObject(later, Indices(o));
    const size_t k = static_cast<size_t>(
        std::find(later.objects.begin(), later.objects.end(), name) -
        later.objects.begin());
    if (*o.category == later.categories[k] + std::to_string(name)) ++correct;
    EXPECT_TRUE(o.confidence.has_value());
    EXPECT_EQ(o.affordance.value_or(""), "Unknown");
  }
  EXPECT_EQ(correct, r2->objects.size());
  // r1's memory did not change.
  StatusOr<ObjectList> again = scenes_->ListObjects("r1");
  ASSERT_OK(again.status());
  EXPECT_EQ(again->frame, 1);
  const std::vector<RobotSummary> robots = scenes_->ListRobots();
  ASSERT_EQ(robots.size(), 2u);
  EXPECT_EQ(robots[0].robot, "r1");
  EXPECT_EQ(robots[1].robot, "r2");
}

TEST_F(SceneServiceTest, TeachAffordanceAndGraspByTrackThenPlan) {
  const SceneFrame& frame = Sequence().front();
  StatusOr<SceneResult> out = scenes_->PostScene("r1", InputOf(frame));
  ASSERT_OK(out.status());
  ASSERT_FALSE(out->objects.empty());
  const int64_t id = out->objects.front().track_id;
  StatusOr<GraspPlanResult> plan =
      scenes_->PlanGrasp("r1", id, std::nullopt, std::nullopt);
  ASSERT_OK(plan.status());
  EXPECT_FALSE(plan->found);
  EXPECT_FALSE(plan->reason.empty());
  ASSERT_OK(scenes_->TeachAffordance("r1", id, "top_grasp", "t").status());
  StatusOr<ObjectSnapshot> object = scenes_->GetObject("r1", id);
  ASSERT_OK(object.status());
  EXPECT_EQ(object->affordance.value_or(""), "top_grasp");
  // A kinesthetic grasp from above: approach (+z of G) along -up.
  const perception::OrientedBox& box = object->box;
  const Eigen::Vector3d up = frame.table_normal;
  const Eigen::Vector3d top =
      box.center() + (0.5 * box.dimensions[2] + 0.08) * up;
  perception::Pose X_WG;
  X_WG.position = top;
  X_WG.orientation =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), -up);
  ASSERT_OK(scenes_->TeachGrasp("r1", id, "top_grasp", X_WG, "t").status());
  plan = scenes_->PlanGrasp("r1", id, std::nullopt, std::nullopt);
  ASSERT_OK(plan.status());
  EXPECT_TRUE(plan->found) << plan->reason;
  StatusOr<Recognition> ask = scenes_->Recognize("r1", id, 5);
  ASSERT_OK(ask.status());
  EXPECT_EQ(ask->affordance.name, "top_grasp");
}

// Every answer about a robot's tracks names its memory's epoch; a
// by-TrackID call with another epoch fails as Aborted naming both, before
// the track is looked up, and one without an epoch acts as before.
TEST_F(SceneServiceTest, StaleEpochIsAbortedNamingBothEpochs) {
  StatusOr<SceneResult> out =
      scenes_->PostScene("r1", InputOf(Sequence().front()));
  ASSERT_OK(out.status());
  ASSERT_FALSE(out->objects.empty());
  const std::string epoch = out->epoch;
  EXPECT_THAT(epoch, ::testing::MatchesRegex("[0-9a-f]{24}\\.1"));
  EXPECT_EQ(epoch.substr(0, 24), scenes_->process_epoch());
  const int64_t id = out->objects.front().track_id;
  StatusOr<SceneResult> again =
      scenes_->PostScene("r1", InputOf(Sequence()[1]));
  ASSERT_OK(again.status());
  EXPECT_EQ(again->epoch, epoch);
  StatusOr<ObjectList> list = scenes_->ListObjects("r1");
  ASSERT_OK(list.status());
  EXPECT_EQ(list->epoch, epoch);
  for (const ObjectSnapshot& o : list->objects) EXPECT_FALSE(o.epoch);
  StatusOr<ObjectSnapshot> one = scenes_->GetObject("r1", id, epoch);
  ASSERT_OK(one.status());
  EXPECT_EQ(one->epoch.value_or(""), epoch);
  ASSERT_OK(scenes_->Recognize("r1", id, 5, epoch).status());
  ASSERT_OK(scenes_->Recognize("r1", id, 5).status());

  // Another robot's memory is new: the same process, another epoch.
  StatusOr<SceneResult> other =
      scenes_->PostScene("r2", InputOf(Sequence().front()));
  ASSERT_OK(other.status());
  EXPECT_NE(other->epoch, epoch);
  EXPECT_EQ(other->epoch.substr(0, 24), scenes_->process_epoch());

  const std::string stale = other->epoch;
  auto stale_error =
      StatusIs(StatusCode::kAborted,
               ::testing::AllOf(HasSubstr("stale epoch"), HasSubstr(stale),
                                HasSubstr(epoch)));
  EXPECT_THAT(scenes_->GetObject("r1", id, stale).status(), stale_error);
  // Before the track: an unknown TrackID of a stale epoch is stale too.
  EXPECT_THAT(scenes_->GetObject("r1", 99, stale).status(), stale_error);
  EXPECT_THAT(scenes_->Recognize("r1", id, 5, stale).status(), stale_error);
  EXPECT_THAT(
      scenes_->TeachCategory("r1", id, "mug", false, "t", stale).status(),
      stale_error);
  EXPECT_THAT(
      scenes_->TeachAffordance("r1", id, "top_grasp", "t", stale).status(),
      stale_error);
  EXPECT_THAT(
      scenes_->TeachGrasp("r1", id, "top_grasp", perception::Pose(), "t", stale)
          .status(),
      stale_error);
  EXPECT_THAT(
      scenes_->PlanGrasp("r1", id, std::nullopt, std::nullopt, stale).status(),
      stale_error);
  // Nothing was taught through the refused calls.
  EXPECT_EQ(knowledge_->Summary().views, 0u);
  // A robot with no memory here: any epoch is stale.
  EXPECT_THAT(scenes_->Recognize("r3", 1, 5, epoch).status(),
              StatusIs(StatusCode::kAborted,
                       ::testing::AllOf(HasSubstr("r3"), HasSubstr(epoch))));
}

// A new service (a restart, another replica) gives other epochs.
TEST_F(SceneServiceTest, EachServiceHasItsOwnEpoch) {
  SceneService second(knowledge_.get());
  EXPECT_NE(second.process_epoch(), scenes_->process_epoch());
  StatusOr<SceneResult> a =
      scenes_->PostScene("r1", InputOf(Sequence().front()));
  StatusOr<SceneResult> b = second.PostScene("r1", InputOf(Sequence().front()));
  ASSERT_OK(a.status());
  ASSERT_OK(b.status());
  EXPECT_NE(a->epoch, b->epoch);
  ASSERT_FALSE(a->objects.empty());
  EXPECT_THAT(
      second.GetObject("r1", a->objects.front().track_id, a->epoch).status(),
      StatusIs(StatusCode::kAborted, HasSubstr(a->epoch)));
}

TEST_F(SceneServiceTest, UnknownRobotAndTrackAreClearErrors) {
  EXPECT_THAT(scenes_->GetObject("r1", 1).status(),
              StatusIs(StatusCode::kNotFound, HasSubstr("r1")));
  ASSERT_OK(scenes_->PostScene("r1", InputOf(Sequence().front())).status());
  EXPECT_THAT(scenes_->GetObject("r1", 99).status(),
              StatusIs(StatusCode::kNotFound, HasSubstr("track 99")));
  EXPECT_THAT(scenes_->TeachCategory("r1", 99, "mug", false, "t").status(),
              StatusIs(StatusCode::kNotFound, HasSubstr("track 99")));
}

TEST_F(SceneServiceTest, LatestSceneForDisplayAndCheapPolling) {
  ASSERT_OK(scenes_->PostScene("r1", InputOf(Sequence().front())).status());
  StatusOr<std::shared_ptr<const DisplayScene>> scene =
      scenes_->LatestScene("r1", std::nullopt);
  ASSERT_OK(scene.status());
  ASSERT_NE(*scene, nullptr);
  EXPECT_EQ((*scene)->frame, 1);
  EXPECT_LE((*scene)->cloud.size(), 60000u);
  EXPECT_GT((*scene)->cloud.size(), 1000u);
  scene = scenes_->LatestScene("r1", 1);
  ASSERT_OK(scene.status());
  EXPECT_EQ(*scene, nullptr);
}

}  // namespace
}  // namespace engram::server
