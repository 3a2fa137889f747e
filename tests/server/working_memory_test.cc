// WorkingMemory's robots: created by their first scene, forgotten with
// their memory once idle.
#include "server/working_memory.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <memory>

#include "server/config.h"
#include "tests/testing/status_matchers.h"

namespace engram::server {
namespace {

using std::chrono::seconds;
using ::testing::ElementsAre;

// Any robot token could name new robots, and none was ever forgotten: each
// kept its tracks and latest scene (up to the point limit) for the life of
// the server.
TEST(WorkingMemoryTest, IdleRobotIsForgottenWithItsMemory) {
  std::chrono::steady_clock::time_point now{};
  WorkingMemory memory({}, seconds(10), [&] { return now; });
  std::shared_ptr<RobotMemory> r1 = memory.GetOrCreate("r1");
  auto scene = std::make_shared<perception::PointCloud>();
  scene->points.resize(100'000);
  r1->scene = scene;
  std::weak_ptr<RobotMemory> r1_alive = r1;
  std::weak_ptr<const perception::PointCloud> scene_alive = scene;
  r1.reset();
  scene.reset();

  now += seconds(6);
  memory.GetOrCreate("r2");
  EXPECT_NE(memory.Find("r1"), nullptr);
  now += seconds(6);  // r1 has posted nothing for 12 s
  memory.GetOrCreate("r2");
  EXPECT_EQ(memory.Find("r1"), nullptr);
  EXPECT_TRUE(r1_alive.expired());
  EXPECT_TRUE(scene_alive.expired());
  EXPECT_THAT(memory.Robots(), ElementsAre("r2"));
  // Its next scene starts afresh.
  EXPECT_EQ(memory.GetOrCreate("r1")->scene, nullptr);
}

// A forgotten robot's TrackIDs start again from 1: its new memory has a new
// epoch, so that a TrackID of the old one is told apart. Epochs of one
// WorkingMemory share its process part; another WorkingMemory (a restart,
// another replica) has its own.
TEST(WorkingMemoryTest, ANewMemoryHasANewEpoch) {
  std::chrono::steady_clock::time_point now{};
  WorkingMemory memory({}, seconds(10), [&] { return now; });
  EXPECT_THAT(memory.epoch(), ::testing::MatchesRegex("[0-9a-f]{24}"));
  const std::string first = memory.GetOrCreate("r1")->epoch;
  EXPECT_EQ(first, memory.epoch() + ".1");
  EXPECT_EQ(memory.GetOrCreate("r1")->epoch, first);
  EXPECT_EQ(memory.GetOrCreate("r2")->epoch, memory.epoch() + ".2");
  now += seconds(11);
  memory.GetOrCreate("r2");  // r1 is forgotten
  ASSERT_EQ(memory.Find("r1"), nullptr);
  EXPECT_EQ(memory.GetOrCreate("r1")->epoch, memory.epoch() + ".3");
  WorkingMemory other;
  EXPECT_NE(other.epoch(), memory.epoch());
}

TEST(WorkingMemoryTest, ARobotInUseOutlivesItsForgetting) {
  std::chrono::steady_clock::time_point now{};
  WorkingMemory memory({}, seconds(10), [&] { return now; });
  std::shared_ptr<RobotMemory> held = memory.GetOrCreate("r1");
  now += seconds(60);
  memory.GetOrCreate("r2");
  EXPECT_EQ(memory.Find("r1"), nullptr);
  held->scene_frame = "still usable";
  EXPECT_EQ(held->scene_frame, "still usable");
}

TEST(WorkingMemoryTest, ZeroNeverForgets) {
  std::chrono::steady_clock::time_point now{};
  WorkingMemory memory({}, seconds(0), [&] { return now; });
  memory.GetOrCreate("r1");
  now += std::chrono::hours(24 * 365);
  memory.GetOrCreate("r2");
  EXPECT_THAT(memory.Robots(), ElementsAre("r1", "r2"));
}

TEST(WorkingMemoryTest, ForgetRobotsAfterFlag) {
  auto config = ParseServerFlags({"--forget-robots-after", "90"});
  ASSERT_OK(config);
  EXPECT_EQ(config->scenes.forget_robots_after, seconds(90));
  EXPECT_EQ(ParseServerFlags({})->scenes.forget_robots_after, seconds(3600));
  EXPECT_FALSE(ParseServerFlags({"--forget-robots-after", "-1"}).ok());
}

}  // namespace
}  // namespace engram::server
