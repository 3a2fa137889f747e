// `engram --server URL scene` and `objects` as a user runs them against a
// live engramd: an organized PCD scene (NaN points kept) posted for a
// robot, its objects printed as a table (TrackID, category, confidence,
// affordance, box centre) or as --json, the world model, one object, the
// robots, and the exit codes (2 usage, 3 server error, 4 no answer, 1 an
// unreadable file).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "perception/cloud_io.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/remote_cli_fixture.h"
#include "tests/testing/scene_sequences.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::HasSubstr;
using Json = nlohmann::json;

using SceneCliRun = RemoteCliRun;

class RemoteSceneCliTest : public RemoteCliFixture {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    auto frames = GenerateSceneSequence(StillScene(5, /*frames=*/1));
    KS_CHECK(frames.ok());
    frame_ = new SceneFrame((*frames)[0]);
    perception::PointCloud cloud = frame_->cloud;
    cloud.labels.clear();
    KS_CHECK(perception::WritePcdFile(dir_->File("scene.pcd"), cloud).ok());
    const Eigen::Vector3d& n = frame_->table_normal;
    normal_ =
        new std::string(std::to_string(n.x()) + "," + std::to_string(n.y()) +
                        "," + std::to_string(n.z()));
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete frame_;
    delete normal_;
  }

  std::string PostArgs(const std::string& robot) const {
    return "scene --robot " + robot + " " + dir_->File("scene.pcd") +
           " --frame camera --table-normal " + *normal_;
  }

  static TempDir* dir_;
  static SceneFrame* frame_;
  static std::string* normal_;
};

TempDir* RemoteSceneCliTest::dir_ = nullptr;
SceneFrame* RemoteSceneCliTest::frame_ = nullptr;
std::string* RemoteSceneCliTest::normal_ = nullptr;

TEST_F(RemoteSceneCliTest, SceneThenObjectsAsTables) {
  SceneCliRun run = As(kRobotToken, PostArgs("cli_bot"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("robot cli_bot, frame 1, 3 objects on the "
                                 "table (normal "));
  EXPECT_THAT(run.out, HasSubstr("track  category"));
  EXPECT_THAT(run.out, HasSubstr("box centre (x y z, m)"));
  // Nothing taught: no category, no affordance; one row per object.
  std::istringstream lines(run.out);
  std::string line;
  int rows = 0;
  while (std::getline(lines, line)) {
    std::istringstream cells(line);
    long long track = 0;
    std::string category, confidence, affordance;
    if (cells >> track >> category >> confidence >> affordance) {
      EXPECT_EQ(category, "-") << line;
      EXPECT_EQ(confidence, "-") << line;
      ++rows;
    }
  }
  EXPECT_EQ(rows, 3);

  SceneCliRun world = As(kReaderToken, "objects --robot cli_bot");
  ASSERT_EQ(world.exit_code, 0) << world.err;
  EXPECT_THAT(world.out, HasSubstr("robot cli_bot, frame 1: 3 objects"));
  SceneCliRun json = As(kReaderToken, "--json objects --robot cli_bot");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const Json list = Json::parse(json.out);
  ASSERT_EQ(list.at("objects").size(), 3u);
  const long long id = list["objects"][0]["track_id"];
  SceneCliRun one =
      As(kReaderToken, "objects --robot cli_bot --track " + std::to_string(id));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_THAT(one.out, HasSubstr("box dimensions "));
  EXPECT_THAT(one.out, HasSubstr("frames 1..1"));
  SceneCliRun robots = As(kReaderToken, "objects");
  ASSERT_EQ(robots.exit_code, 0) << robots.err;
  EXPECT_THAT(robots.out, HasSubstr("cli_bot"));
}

TEST_F(RemoteSceneCliTest, JsonIsTheServersAnswer) {
  SceneCliRun run =
      As(kRobotToken, "--json " + PostArgs("json_bot") + " --include-indices");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Json out = Json::parse(run.out);
  EXPECT_EQ(out.at("robot"), "json_bot");
  EXPECT_EQ(out.at("frame"), 1);
  ASSERT_EQ(out.at("objects").size(), frame_->objects.size());
  for (const Json& o : out["objects"]) {
    // Indices into the organized file: its layout and NaN points were kept.
    std::vector<int64_t> indices = o.at("indices").get<std::vector<int64_t>>();
    EXPECT_NE(MajorityObject(*frame_, indices), 0);
  }
  EXPECT_TRUE(out.at("timing_ms").contains("total"));
}

TEST_F(RemoteSceneCliTest, ExitCodesTellTheKindOfFailure) {
  SceneCliRun ghost = As(kReaderToken, "objects --robot ghost_bot");
  EXPECT_EQ(ghost.exit_code, 3);
  EXPECT_THAT(ghost.err, HasSubstr("404 NOT_FOUND"));
  EXPECT_THAT(ghost.err, HasSubstr("ghost_bot"));
  SceneCliRun reader = As(kReaderToken, PostArgs("reader_bot"));
  EXPECT_EQ(reader.exit_code, 3);
  EXPECT_THAT(reader.err, HasSubstr("403 PERMISSION_DENIED"));
  ASSERT_EQ(As(kRobotToken, PostArgs("known_bot")).exit_code, 0);
  SceneCliRun track = As(kReaderToken,
                         "--json objects --robot known_bot "
                         "--track 999");
  EXPECT_EQ(track.exit_code, 3);
  const Json e = Json::parse(track.err);
  EXPECT_EQ(e.at("error").at("code"), "NOT_FOUND");
  EXPECT_THAT(e["error"].at("message").get<std::string>(), HasSubstr("999"));
  EXPECT_EQ(e.at("http_status"), 404);
  SceneCliRun bad_name = As(kRobotToken, PostArgs("bad!name"));
  EXPECT_EQ(bad_name.exit_code, 3);
  EXPECT_THAT(bad_name.err, HasSubstr("400 INVALID_ARGUMENT"));

  EXPECT_EQ(As(kRobotToken, "scene " + dir_->File("scene.pcd")).exit_code, 2)
      << "no --robot";
  EXPECT_EQ(As(kRobotToken, "scene --robot r").exit_code, 2) << "no FILE";
  EXPECT_EQ(As(kReaderToken, "objects --robot r --track x").exit_code, 2);
  EXPECT_EQ(As(kReaderToken, "objects --track 3").exit_code, 2);
  SceneCliRun missing =
      As(kRobotToken, "scene --robot r " + dir_->File("nope.pcd"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr("nope.pcd"));
  SceneCliRun down = Engram("--server http://127.0.0.1:1 --token t objects");
  EXPECT_EQ(down.exit_code, 4);
}

}  // namespace
}  // namespace engram::testing
