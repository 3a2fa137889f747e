// The scene routes of the real engramd over loopback (docs/api.md "Scenes
// and tracked objects"): a robot posts generated organized scenes (xyz32
// and a raw PCD file), a teacher teaches by TrackID, the robot is answered
// with categories and affordances, plans a grasp taught by kinesthetic
// demonstration; roles are enforced and bad input is a clear error naming
// the robot, the track or the field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "api/scene_messages.h"
#include "clients/cpp/engram_client.h"
#include "common/check.h"
#include "perception/cloud_io.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/scene_sequences.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::HasSubstr;

const std::vector<SceneFrame>& Frames() { return StillSceneFrames(11); }

// The frame as a request body: xyz32 (organized, NaN kept) or the raw PCD.
std::string Body(const SceneFrame& frame, bool pcd) {
  api::SceneRequest r;
  r.cloud.cloud.frame = "camera";
  r.include_indices = true;
  if (pcd) {
    perception::PointCloud cloud = frame.cloud;
    cloud.labels.clear();
    StatusOr<std::string> bytes =
        perception::EncodePcd(cloud, perception::PcdEncoding::kBinary);
    KS_CHECK(bytes.ok());
    r.cloud.cloud.encoding = api::CloudEncoding::kPcd;
    r.cloud.cloud.pcd = *bytes;
    return api::ToJson(r, api::CloudEncoding::kPcd).dump();
  }
  for (const perception::Point& p : frame.cloud.points) {
    r.cloud.cloud.points.push_back({p.x(), p.y(), p.z()});
  }
  r.cloud.width = frame.cloud.width;
  r.cloud.height = frame.cloud.height;
  return api::ToJson(r, api::CloudEncoding::kXyz32).dump();
}

api::Json Parse(const client::RawResponse& r) {
  StatusOr<api::Json> j = api::ParseJson(r.body);
  KS_CHECK(j.ok()) << r.body.substr(0, 200);
  return *j;
}

std::string ErrorMessage(const client::RawResponse& r) {
  api::Json j = Parse(r);
  return j["error"]["message"].get<std::string>();
}

// The category a test teaches for the object a detection mostly sees.
std::string CategoryOf(const SceneFrame& frame, const api::Json& object) {
  const int name =
      MajorityObject(frame, object["indices"].get<std::vector<int64_t>>());
  for (size_t k = 0; k < frame.objects.size(); ++k) {
    if (frame.objects[k] == name) {
      return frame.categories[k] + std::to_string(name);
    }
  }
  return "none";
}

// engramd on a fresh database in `dir`, with the test tokens.
StatusOr<std::unique_ptr<EngramdProcess>> StartEngramd(const TempDir& dir) {
  return EngramdProcess::Start(dir.File("engram.db"), dir.path(),
                               {"--tokens", WriteTokensFile(dir)});
}

TEST(SceneEndToEndTest, PostTrackTeachAskGraspOverHttp) {
  TempDir dir;
  StatusOr<std::unique_ptr<EngramdProcess>> server = StartEngramd(dir);
  ASSERT_OK(server);
  const int port = (*server)->port();
  client::Client robot = ClientOn(port, kRobotToken, 60000);
  client::Client teacher = ClientOn(port, kTeacherToken, 60000);
  client::Client reader = ClientOn(port, kReaderToken, 60000);
  const std::vector<SceneFrame>& frames = Frames();
  const std::string first = Body(frames[0], false);

  // Roles: a reader may not post a scene; a robot may.
  StatusOr<client::RawResponse> r =
      reader.Send("POST", "/v1/robots/r2/scenes", first);
  ASSERT_OK(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_THAT(ErrorMessage(*r), HasSubstr("viewer"));
  r = robot.Send("POST", "/v1/robots/r2/scenes", first);
  ASSERT_OK(r);
  ASSERT_EQ(r->status, 200) << r->body.substr(0, 300);
  api::Json scene = Parse(*r);
  EXPECT_EQ(scene["robot"], "r2");
  EXPECT_EQ(scene["frame"], 1);
  ASSERT_EQ(scene["objects"].size(), frames[0].objects.size());
  EXPECT_TRUE(scene["table"].is_object());
  std::map<int64_t, std::string> category_of;  // track id -> taught name
  std::set<int64_t> ids;
  for (const api::Json& o : scene["objects"]) {
    const int64_t id = o["track_id"].get<int64_t>();
    ids.insert(id);
    EXPECT_TRUE(o["category"].is_null()) << "nothing taught yet";
    ASSERT_TRUE(o.contains("indices"));
    EXPECT_EQ(o["indices"].size(), o["points"].get<size_t>());
    category_of[id] = CategoryOf(frames[0], o);
  }
  EXPECT_EQ(ids.size(), frames[0].objects.size()) << "distinct TrackIDs";
  const int64_t id = *ids.begin();
  const std::string object_path = "/v1/robots/r2/objects/" + std::to_string(id);

  // The world model, readable by anyone; no indices there.
  r = reader.Send("GET", "/v1/robots/r2/objects");
  ASSERT_OK(r);
  ASSERT_EQ(r->status, 200);
  api::Json world = Parse(*r);
  EXPECT_EQ(world["objects"].size(), ids.size());
  EXPECT_EQ(world["frame"], 1);
  r = reader.Send("GET", object_path);
  ASSERT_OK(r);
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(Parse(*r)["track_id"], id);

  // teach-category by TrackID: the reader and the robot may not (the
  // server runs without --robots-may-teach), the teacher may.
  const std::string teach_body =
      api::Json{{"category", category_of[id]}}.dump();
  r = reader.Send("POST", object_path + "/category", teach_body);
  ASSERT_OK(r);
  EXPECT_EQ(r->status, 403);
  r = robot.Send("POST", object_path + "/category", teach_body);
  ASSERT_OK(r);
  EXPECT_EQ(r->status, 403);
  for (const auto& [track, category] : category_of) {
    r = teacher.Send(
        "POST", "/v1/robots/r2/objects/" + std::to_string(track) + "/category",
        api::Json{{"category", category}}.dump());
    ASSERT_OK(r);
    ASSERT_EQ(r->status, 201) << r->body;
    EXPECT_EQ(Parse(*r)["category"], category);
  }
  r = robot.Send("GET", object_path);
  ASSERT_OK(r);
  EXPECT_EQ(Parse(*r)["category"], category_of[id]) << "refreshed at once";

  // The next frame, objects moved and turned, sent as a raw binary PCD:
  // the same TrackIDs. One view per category does not always tell a jar
  // from a can (GOOD is scale-free): the teacher corrects what is wrong
  // (correct-category by TrackID), as in the paper's interaction.
  r = robot.Send("POST", "/v1/robots/r2/scenes", Body(frames[1], true));
  ASSERT_OK(r);
  ASSERT_EQ(r->status, 200) << r->body.substr(0, 300);
  scene = Parse(*r);
  EXPECT_EQ(scene["frame"], 2);
  ASSERT_EQ(scene["objects"].size(), ids.size());
  for (const api::Json& o : scene["objects"]) {
    const int64_t track = o["track_id"].get<int64_t>();
    EXPECT_TRUE(ids.count(track)) << "new ID " << track << ": an ID switch";
    EXPECT_EQ(CategoryOf(frames[1], o), category_of[track]);
    ASSERT_TRUE(o["category"].is_string());
    EXPECT_TRUE(o["confidence"].is_number());
    EXPECT_EQ(o["affordance"], "Unknown");
    if (o["category"] != category_of[track]) {
      r = teacher.Send(
          "POST",
          "/v1/robots/r2/objects/" + std::to_string(track) + "/category",
          api::Json{{"category", category_of[track]}, {"correction", true}}
              .dump());
      ASSERT_OK(r);
      ASSERT_EQ(r->status, 201) << r->body;
      EXPECT_EQ(Parse(*r)["correction"], true);
    }
  }
  // Frame 3 (xyz32 again): every object recognised as what it was taught.
  r = robot.Send("POST", "/v1/robots/r2/scenes", Body(frames[2], false));
  ASSERT_OK(r);
  ASSERT_EQ(r->status, 200) << r->body.substr(0, 300);
  scene = Parse(*r);
  ASSERT_EQ(scene["objects"].size(), ids.size());
  for (const api::Json& o : scene["objects"]) {
    const int64_t track = o["track_id"].get<int64_t>();
    EXPECT_EQ(CategoryOf(frames[2], o), category_of[track]);
    EXPECT_EQ(o["category"], category_of[track]);
  }

  // ask-category by TrackID.
  r = robot.Send("POST", object_path + "/recognize", "{}");
  ASSERT_OK(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(Parse(*r)["category"], category_of[id]);

  // teach-affordance, teach-grasp (a kinesthetic grasp from above), plan.
  r = teacher.Send("POST", object_path + "/affordance",
                   R"({"affordance": "top_grasp"})");
  ASSERT_OK(r);
  ASSERT_EQ(r->status, 201) << r->body;
  r = robot.Send("GET", object_path);
  ASSERT_OK(r);
  const api::Json object = Parse(*r);
  EXPECT_EQ(object["affordance"], "top_grasp");
  const Eigen::Vector3d up = frames[1].table_normal;
  const api::Json& box = object["box"];
  const Eigen::Vector3d center(box["center"][0].get<double>(),
                               box["center"][1].get<double>(),
                               box["center"][2].get<double>());
  const Eigen::Vector3d top =
      center + (0.5 * box["dimensions"][2].get<double>() + 0.08) * up;
  const Eigen::Quaterniond q =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), -up);
  const api::Json grasp = {{"affordance", "top_grasp"},
                           {"pose",
                            {{"position", {top.x(), top.y(), top.z()}},
                             {"orientation", {q.x(), q.y(), q.z(), q.w()}}}}};
  r = robot.Send("POST", object_path + "/grasps", grasp.dump());
  ASSERT_OK(r);
  EXPECT_EQ(r->status, 403) << "robots do not teach";
  r = teacher.Send("POST", object_path + "/grasps", grasp.dump());
  ASSERT_OK(r);
  ASSERT_EQ(r->status, 201) << r->body;
  r = reader.Send("POST", object_path + "/grasps/plan", "{}");
  ASSERT_OK(r);
  EXPECT_EQ(r->status, 403) << "planning is a robot's act";
  r = robot.Send("POST", object_path + "/grasps/plan", "{}");
  ASSERT_OK(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(Parse(*r)["found"], true) << r->body;

  // The robots list and the display scene, with cheap polling.
  r = reader.Send("GET", "/v1/robots");
  ASSERT_OK(r);
  ASSERT_EQ(r->status, 200);
  EXPECT_THAT(r->body, HasSubstr("\"r2\""));
  r = reader.Send("GET", "/v1/robots/r2/scene");
  ASSERT_OK(r);
  ASSERT_EQ(r->status, 200);
  const api::Json display = Parse(*r);
  EXPECT_EQ(display["frame"], 3);
  EXPECT_EQ(display["encoding"], "xyzrgb32");
  EXPECT_GT(display["count"].get<size_t>(), 1000u);
  r = reader.Send("GET", "/v1/robots/r2/scene?after=3");
  ASSERT_OK(r);
  EXPECT_EQ(r->status, 204);
  r = reader.Send("GET", "/v1/robots/r2/scene?after=2");
  ASSERT_OK(r);
  EXPECT_EQ(r->status, 200);

  // Bad input: unknown robot and track (404 naming them), a bad layout
  // (400 naming the field).
  r = reader.Send("GET", "/v1/robots/nobody/objects");
  ASSERT_OK(r);
  EXPECT_EQ(r->status, 404);
  EXPECT_THAT(ErrorMessage(*r), HasSubstr("'nobody'"));
  r = reader.Send("GET", "/v1/robots/r2/objects/987654");
  ASSERT_OK(r);
  EXPECT_EQ(r->status, 404);
  EXPECT_THAT(ErrorMessage(*r), HasSubstr("track 987654"));
  r = teacher.Send("POST", "/v1/robots/r2/objects/987654/category",
                   R"({"category": "mug"})");
  ASSERT_OK(r);
  EXPECT_EQ(r->status, 404);
  EXPECT_THAT(ErrorMessage(*r), HasSubstr("track 987654"));
  StatusOr<api::Json> bad = api::ParseJson(first);
  ASSERT_OK(bad);
  (*bad)["cloud"]["width"] = 100;
  (*bad)["cloud"]["height"] = 100;
  r = robot.Send("POST", "/v1/robots/r2/scenes", bad->dump());
  ASSERT_OK(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_THAT(ErrorMessage(*r), HasSubstr("/cloud/width"));
  r = robot.Send("POST", "/v1/robots/r2/scenes", "{\"cloud\": ");
  ASSERT_OK(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_THAT(ErrorMessage(*r), HasSubstr("invalid JSON"));
  // Nothing of that changed the robot's memory.
  r = reader.Send("GET", "/v1/robots/r2/objects");
  ASSERT_OK(r);
  EXPECT_EQ(Parse(*r)["frame"], 3);
}

// GET /v1/robots/{robot}: one robot's summary, as it appears in the list.
TEST(SceneEndToEndTest, OneRobotsSummaryByName) {
  TempDir dir;
  StatusOr<std::unique_ptr<EngramdProcess>> server = StartEngramd(dir);
  ASSERT_OK(server);
  const int port = (*server)->port();
  client::Client robot = ClientOn(port, kRobotToken, 60000);
  client::Client reader = ClientOn(port, kReaderToken, 60000);
  const std::vector<SceneFrame>& frames = Frames();

  StatusOr<client::RawResponse> r = reader.Send("GET", "/v1/robots/r7");
  ASSERT_OK(r);
  EXPECT_EQ(r->status, 404);
  EXPECT_THAT(ErrorMessage(*r), HasSubstr("robot 'r7' has sent no scene"));

  ASSERT_OK(robot.Send("POST", "/v1/robots/r7/scenes", Body(frames[0], false)));
  ASSERT_OK(robot.Send("POST", "/v1/robots/r7/scenes", Body(frames[1], false)));
  r = reader.Send("GET", "/v1/robots/r7");
  ASSERT_OK(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const api::Json one = Parse(*r);
  EXPECT_EQ(one["robot"], "r7");
  EXPECT_EQ(one["frames"], 2);
  EXPECT_EQ(one["objects"].get<size_t>(), frames[1].objects.size());
  EXPECT_FALSE(one["updated"].get<std::string>().empty());
  r = reader.Send("GET", "/v1/robots");
  ASSERT_OK(r);
  EXPECT_EQ(Parse(*r)["robots"][0], one) << "the same summary as the list's";
  StatusOr<api::RobotSummaryWire> typed = reader.GetRobot("r7");
  ASSERT_OK(typed);
  EXPECT_EQ(typed->robot, "r7");
  EXPECT_EQ(typed->frames, 2);
  EXPECT_EQ(typed->objects, frames[1].objects.size());
  EXPECT_THAT(reader.GetRobot("nobody"),
              StatusIs(StatusCode::kNotFound, HasSubstr("'nobody'")));

  // Bad input: a bad name is 400 naming the field, no token is 401.
  r = reader.Send("GET", "/v1/robots/r%207");
  ASSERT_OK(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_THAT(ErrorMessage(*r), HasSubstr("/robot"));
  r = reader.Send("GET", "/v1/robots/r7", "", "application/json", "");
  ASSERT_OK(r);
  EXPECT_EQ(r->status, 401);
}

}  // namespace
}  // namespace engram::testing
