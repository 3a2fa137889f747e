// A fleet of two engramd replicas on one PostgreSQL knowledge base behind
// haproxy (deploy/haproxy/fleet.cfg, docs/fleet.md), all real processes: a
// robot's scenes all go to the one replica its name hashes to; that replica
// is killed (SIGKILL); the robot's next scene through haproxy is answered
// by the other replica, which knows what was taught but not the robot's
// tracks, so the answer has a new epoch and a by-TrackID request with the
// old epoch is refused with 409 naming both epochs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "api/scene_messages.h"
#include "clients/cpp/engram_client.h"
#include "common/check.h"
#include "tests/server/engramd_testing.h"
#include "tests/server/fleet_testing.h"
#include "tests/testing/paths.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/scene_sequences.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

// The process part of an epoch (server/working_memory.h): which engramd
// answered.
constexpr size_t kProcessEpochChars = 24;

// Three household objects on a table, three frames (all sent).
const std::vector<SceneFrame>& Frames() { return StillSceneFrames(5); }

api::SceneRequest SceneOf(const SceneFrame& frame) {
  api::SceneRequest r;
  r.cloud.cloud.frame = "camera";
  for (const perception::Point& p : frame.cloud.points) {
    r.cloud.cloud.points.push_back({p.x(), p.y(), p.z()});
  }
  r.cloud.width = frame.cloud.width;
  r.cloud.height = frame.cloud.height;
  r.table_normal = api::Vec3{frame.table_normal.x(), frame.table_normal.y(),
                             frame.table_normal.z()};
  return r;
}

std::string ProcessOf(const std::string& epoch) {
  return epoch.substr(0, kProcessEpochChars);
}

TEST(FleetHaproxyTest, ARobotFailsOverToTheOtherReplicaWithANewEpoch) {
  TempDir dir;
  const std::string tokens = WriteTokensFile(dir);
  StatusOr<std::string> db = SharedPostgresCluster().NewDatabase();
  ASSERT_OK(db);
  const std::vector<std::string> flags = {"--tokens", tokens};

  // The knowledge, taught through the first replica before the second
  // starts (and loads it).
  StatusOr<std::unique_ptr<EngramdProcess>> first =
      EngramdProcess::Start(*db, dir.path(), flags);
  ASSERT_OK(first);
  {
    client::Client teacher = ClientOn((*first)->port(), kTeacherToken);
    for (const std::string kind : {"box", "can", "mug"}) {
      for (uint64_t seed = 1; seed <= 3; ++seed) {
        api::TeachViewRequest teach;
        teach.cloud = ToWire(SyntheticView(kind, seed));
        ASSERT_OK(teacher.TeachView(kind, teach));
      }
    }
  }
  StatusOr<std::unique_ptr<EngramdProcess>> second =
      EngramdProcess::Start(*db, dir.path(), flags);
  ASSERT_OK(second);
  std::vector<EngramdProcess*> replicas = {first->get(), second->get()};

  // Each replica's process epoch, from a scene posted to it directly.
  std::vector<std::string> process(2);
  for (size_t i = 0; i < 2; ++i) {
    client::Client probe = ClientOn(replicas[i]->port(), kRobotToken, 60000);
    StatusOr<api::SceneResponse> s =
        probe.PostScene("probe", SceneOf(Frames()[0]));
    ASSERT_OK(s);
    ASSERT_EQ(s->epoch.size(), kProcessEpochChars + 2) << s->epoch;
    process[i] = ProcessOf(s->epoch);
    client::Client reader = ClientOn(replicas[i]->port(), kReaderToken);
    StatusOr<api::CategoryList> k = reader.ListCategories();
    ASSERT_OK(k);
    EXPECT_EQ(k->categories.size(), 3u);
  }
  ASSERT_NE(process[0], process[1]);

  const int public_port = FreePort();
  HaproxyProcess haproxy(dir.File("haproxy.log"), public_port,
                         {replicas[0]->port(), replicas[1]->port()});
  client::Client robot = ClientOn(public_port, kRobotToken, 60000);
  // Bounded wait for haproxy to listen.
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!robot.Health().ok()) {
    ASSERT_TRUE(haproxy.running()) << haproxy.Log();
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << haproxy.Log();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  // Every scene of the robot goes to one replica: one epoch, one memory
  // (its frames count up, its tracks stay).
  StatusOr<api::SceneResponse> scene =
      robot.PostScene("fleet_bot", SceneOf(Frames()[0]));
  ASSERT_OK(scene);
  ASSERT_FALSE(scene->objects.empty());
  const std::string epoch = scene->epoch;
  const size_t home = ProcessOf(epoch) == process[0] ? 0 : 1;
  ASSERT_EQ(ProcessOf(epoch), process[home]);
  for (size_t f = 1; f < Frames().size(); ++f) {
    StatusOr<api::SceneResponse> again =
        robot.PostScene("fleet_bot", SceneOf(Frames()[f]));
    ASSERT_OK(again);
    EXPECT_EQ(again->epoch, epoch);
    EXPECT_EQ(again->frame, static_cast<int64_t>(f + 1));
  }
  // Its by-TrackID requests go there too, with the epoch or without.
  const int64_t track = scene->objects.front().track_id;
  StatusOr<api::SceneObjectWire> object =
      robot.GetObject("fleet_bot", track, epoch);
  ASSERT_OK(object);
  EXPECT_EQ(object->epoch.value_or(""), epoch);
  ASSERT_OK(robot.RecognizeTrack("fleet_bot", track, epoch));
  StatusOr<api::ObjectListResponse> listing = robot.ListObjects("fleet_bot");
  ASSERT_OK(listing);
  EXPECT_EQ(listing->epoch, epoch);

  // Its replica dies.
  replicas[home]->Kill();
  const size_t other = 1 - home;

  // Its next scene is answered by the other replica: a new working memory,
  // the shared knowledge.
  StatusOr<api::SceneResponse> after =
      robot.PostScene("fleet_bot", SceneOf(Frames()[0]));
  ASSERT_OK(after) << haproxy.Log();
  EXPECT_NE(after->epoch, epoch);
  EXPECT_EQ(ProcessOf(after->epoch), process[other]);
  EXPECT_EQ(after->frame, 1);
  bool recognised = false;
  for (const api::SceneObjectWire& o : after->objects) {
    recognised = recognised || o.category.has_value();
  }
  EXPECT_TRUE(recognised);

  // The old TrackID with the old epoch: 409 naming both epochs, through
  // haproxy, for a GET and for an action.
  const std::string path = "/v1/robots/fleet_bot/objects/" +
                           std::to_string(track) + "?epoch=" + epoch;
  StatusOr<client::RawResponse> stale = robot.Send("GET", path);
  ASSERT_OK(stale);
  EXPECT_EQ(stale->status, 409) << stale->body;
  StatusOr<api::Json> body = api::ParseJson(stale->body);
  ASSERT_OK(body);
  EXPECT_EQ((*body)["error"]["code"], "ABORTED");
  EXPECT_THAT((*body)["error"]["message"].get<std::string>(),
              AllOf(HasSubstr("stale epoch"), HasSubstr(epoch),
                    HasSubstr(after->epoch)));
  EXPECT_THAT(robot.RecognizeTrack("fleet_bot", track, epoch).status(),
              StatusIs(StatusCode::kAborted,
                       AllOf(HasSubstr(epoch), HasSubstr(after->epoch))));
  client::Client teacher = ClientOn(public_port, kTeacherToken, 60000);
  EXPECT_THAT(
      teacher.TeachTrack("fleet_bot", track, "box", false, epoch).status(),
      StatusIs(StatusCode::kAborted, HasSubstr(epoch)));
  // The new epoch is the current one.
  ASSERT_FALSE(after->objects.empty());
  ASSERT_OK(robot.GetObject("fleet_bot", after->objects.front().track_id,
                            after->epoch));
}

}  // namespace
}  // namespace engram::testing
