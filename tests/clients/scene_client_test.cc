// The scene methods of the C++ client against a live engramd: organized
// scenes with NaN points (xyz32) and the whole PCD file, the world model,
// the display scene with 204 polling, every teaching action by TrackID,
// and the server's errors as the same Status (404 naming the robot or the
// track, 403 for a reader posting a scene, 400 naming the field).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>

#include "clients/cpp/engram_client.h"
#include "common/check.h"
#include "perception/cloud_io.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/scene_sequences.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::HasSubstr;

const std::vector<SceneFrame>& Frames() { return StillSceneFrames(21); }

api::SceneRequest Organized(const SceneFrame& frame, bool indices = false) {
  api::SceneRequest r;
  r.cloud.cloud.frame = "camera";
  r.cloud.cloud.encoding = api::CloudEncoding::kXyz32;
  for (const perception::Point& p : frame.cloud.points) {
    r.cloud.cloud.points.push_back({p.x(), p.y(), p.z()});
  }
  r.cloud.width = frame.cloud.width;
  r.cloud.height = frame.cloud.height;
  r.table_normal = api::Vec3{frame.table_normal.x(), frame.table_normal.y(),
                             frame.table_normal.z()};
  r.include_indices = indices;
  return r;
}

// A top-down grasp demonstration: 6 cm above the object's box, approaching
// down the table normal.
api::WirePose TopDown(const api::SceneObjectWire& o, const Eigen::Vector3d& n) {
  const double half = 0.5 * std::max({o.box.dimensions[0], o.box.dimensions[1],
                                      o.box.dimensions[2]});
  const Eigen::Vector3d c(o.box.center[0], o.box.center[1], o.box.center[2]);
  const Eigen::Vector3d p = c + (half + 0.06) * n;
  const Eigen::Quaterniond q =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), -n);
  api::WirePose pose;
  pose.position = {p.x(), p.y(), p.z()};
  pose.orientation = {q.x(), q.y(), q.z(), q.w()};
  return pose;
}

class SceneClientTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto server = EngramdProcess::Start(dir_.File("k.db"), dir_.path(),
                                        {"--tokens", WriteTokensFile(dir_)});
    ASSERT_OK(server);
    server_ = *std::move(server);
  }

  client::Client Make(const char* token,
                      api::CloudEncoding e = api::CloudEncoding::kXyz32) {
    client::ClientOptions o;
    o.port = server_->port();
    o.token = token;
    o.encoding = e;
    return client::Client(o);
  }

  TempDir dir_;
  std::unique_ptr<EngramdProcess> server_;
};

TEST_F(SceneClientTest, OrganizedScenesWorldModelAndDisplay) {
  // kPoints is the client's choice, but an organized cloud goes as xyz32
  // (JSON has no NaN).
  client::Client robot = Make(kRobotToken, api::CloudEncoding::kPoints);
  const SceneFrame& frame = Frames()[0];
  ASSERT_TRUE(
      std::any_of(frame.cloud.points.begin(), frame.cloud.points.end(),
                  [](const perception::Point& p) { return !p.allFinite(); }));
  StatusOr<api::SceneResponse> out =
      robot.PostScene("c_bot", Organized(frame, true));
  ASSERT_OK(out);
  EXPECT_EQ(out->robot, "c_bot");
  EXPECT_EQ(out->frame, 1);
  ASSERT_TRUE(out->table.has_value());
  EXPECT_GT(Eigen::Vector3d(out->table->normal[0], out->table->normal[1],
                            out->table->normal[2])
                .dot(frame.table_normal),
            0.95);
  ASSERT_EQ(out->objects.size(), frame.objects.size());
  std::set<int> found;
  for (const api::SceneObjectWire& o : out->objects) {
    ASSERT_TRUE(o.indices.has_value());
    EXPECT_EQ(o.indices->size(), o.points);
    found.insert(MajorityObject(frame, *o.indices));
    EXPECT_FALSE(o.category.has_value());
    EXPECT_EQ(o.missed, 0);
  }
  EXPECT_EQ(found, std::set<int>(frame.objects.begin(), frame.objects.end()));
  EXPECT_GT(out->timing_ms.total, 0.0);

  // The next frame keeps the TrackIDs; the world model is the same.
  StatusOr<api::SceneResponse> next =
      robot.PostScene("c_bot", Organized(Frames()[1]));
  ASSERT_OK(next);
  StatusOr<api::ObjectListResponse> world = robot.ListObjects("c_bot");
  ASSERT_OK(world);
  EXPECT_EQ(world->frame, 2);
  std::set<int64_t> first_ids, world_ids;
  for (const auto& o : out->objects) first_ids.insert(o.track_id);
  for (const auto& o : world->objects) world_ids.insert(o.track_id);
  EXPECT_EQ(world_ids, first_ids);
  const int64_t id = *first_ids.begin();
  StatusOr<api::SceneObjectWire> one = robot.GetObject("c_bot", id);
  ASSERT_OK(one);
  EXPECT_EQ(one->track_id, id);
  EXPECT_EQ(one->last_frame, 2);
  // One epoch for the robot's memory; sent back, it is accepted while
  // current and a stale one is ABORTED (409), on a GET and on an action.
  EXPECT_FALSE(out->epoch.empty());
  EXPECT_EQ(next->epoch, out->epoch);
  EXPECT_EQ(world->epoch, out->epoch);
  EXPECT_EQ(one->epoch.value_or(""), out->epoch);
  ASSERT_OK(robot.GetObject("c_bot", id, out->epoch));
  EXPECT_EQ(robot.last_exchange().path, "/v1/robots/c_bot/objects/" +
                                            std::to_string(id) +
                                            "?epoch=" + out->epoch);
  ASSERT_OK(robot.RecognizeTrack("c_bot", id, out->epoch));
  const std::string stale = "000000000000000000000000.1";
  EXPECT_THAT(robot.GetObject("c_bot", id, stale),
              StatusIs(StatusCode::kAborted, HasSubstr(out->epoch)));
  EXPECT_EQ(robot.last_exchange().response.status, 409);
  EXPECT_THAT(
      robot.PlanTrackGrasp("c_bot", id, std::nullopt, std::nullopt, stale),
      StatusIs(StatusCode::kAborted, HasSubstr(stale)));

  StatusOr<api::Json> robots = robot.ListRobots();
  ASSERT_OK(robots);
  ASSERT_EQ(robots->at("robots").size(), 1u);
  EXPECT_EQ(robots->at("robots")[0].at("robot"), "c_bot");
  EXPECT_EQ(robots->at("robots")[0].at("frames"), 2);

  StatusOr<std::optional<api::Json>> display = robot.LatestScene("c_bot");
  ASSERT_OK(display);
  ASSERT_TRUE(display->has_value());
  EXPECT_EQ((**display).at("frame"), 2);
  EXPECT_EQ((**display).at("encoding"), "xyzrgb32");
  EXPECT_LE((**display).at("count").get<int>(), 60000);
  StatusOr<std::optional<api::Json>> unchanged = robot.LatestScene("c_bot", 2);
  ASSERT_OK(unchanged);
  EXPECT_FALSE(unchanged->has_value()) << "204 when nothing is newer";

  // The whole PCD file is a scene too (the file's own layout).
  StatusOr<std::string> pcd = perception::EncodePcd(Frames()[2].cloud);
  ASSERT_OK(pcd);
  api::SceneRequest file;
  file.cloud.cloud.frame = "camera";
  file.cloud.cloud.encoding = api::CloudEncoding::kPcd;
  file.cloud.cloud.pcd = *pcd;
  file.table_normal = Organized(Frames()[2]).table_normal;
  StatusOr<api::SceneResponse> from_file = robot.PostScene("c_bot", file);
  ASSERT_OK(from_file);
  EXPECT_EQ(from_file->frame, 3);
  EXPECT_EQ(from_file->objects.size(), Frames()[2].objects.size());
}

TEST_F(SceneClientTest, TeachingByTrackId) {
  client::Client teacher = Make(kTeacherToken);
  client::Client robot = Make(kRobotToken);
  StatusOr<api::SceneResponse> out =
      teacher.PostScene("t_bot", Organized(Frames()[0]));
  ASSERT_OK(out);
  ASSERT_GE(out->objects.size(), 2u);
  const api::SceneObjectWire& a = out->objects[0];
  const api::SceneObjectWire& b = out->objects[1];
  StatusOr<api::TeachViewResponse> taught =
      teacher.TeachTrack("t_bot", a.track_id, "cpp_thing");
  ASSERT_OK(taught);
  EXPECT_EQ(taught->category, "cpp_thing");
  EXPECT_TRUE(taught->created_category);
  ASSERT_OK(teacher.TeachTrack("t_bot", b.track_id, "cpp_other"));
  StatusOr<api::TeachViewResponse> fixed =
      teacher.TeachTrack("t_bot", b.track_id, "cpp_thing", true);
  ASSERT_OK(fixed);
  EXPECT_TRUE(fixed->correction);
  StatusOr<api::RecognizeResponse> asked =
      robot.RecognizeTrack("t_bot", a.track_id);
  ASSERT_OK(asked);
  ASSERT_TRUE(asked->category.has_value());
  EXPECT_EQ(*asked->category, "cpp_thing");
  StatusOr<api::TeachAffordanceResponse> aff =
      teacher.TeachTrackAffordance("t_bot", a.track_id, "cpp_top");
  ASSERT_OK(aff);
  EXPECT_EQ(aff->affordance, "cpp_top");
  const Eigen::Vector3d n(out->table->normal[0], out->table->normal[1],
                          out->table->normal[2]);
  StatusOr<api::TeachGraspResponse> grasp =
      teacher.TeachTrackGrasp("t_bot", a.track_id, TopDown(a, n), "cpp_top");
  ASSERT_OK(grasp);
  EXPECT_GT(grasp->template_id, 0);
  StatusOr<api::PlanGraspResponse> plan =
      robot.PlanTrackGrasp("t_bot", a.track_id);
  ASSERT_OK(plan);
  EXPECT_TRUE(plan->found) << plan->reason;
  ASSERT_TRUE(plan->grasp.has_value());
  EXPECT_EQ(plan->affordance.name, "cpp_top");
  api::WireWorkspace far;
  far.base = api::Vec3{50, 50, 50};
  far.max_reach = 0.1;
  StatusOr<api::PlanGraspResponse> unreachable =
      robot.PlanTrackGrasp("t_bot", a.track_id, std::string("cpp_top"), far);
  ASSERT_OK(unreachable);
  EXPECT_FALSE(unreachable->found);
  EXPECT_FALSE(unreachable->reason.empty());
}

TEST_F(SceneClientTest, ErrorsComeBackAsTheServersStatus) {
  client::Client robot = Make(kRobotToken);
  client::Client reader = Make(kReaderToken);
  EXPECT_THAT(reader.ListObjects("ghost_bot"),
              StatusIs(StatusCode::kNotFound, HasSubstr("ghost_bot")));
  EXPECT_THAT(reader.LatestScene("ghost_bot"),
              StatusIs(StatusCode::kNotFound, HasSubstr("ghost_bot")));
  EXPECT_THAT(reader.PostScene("r_bot", Organized(Frames()[0])),
              StatusIs(StatusCode::kPermissionDenied, HasSubstr("reader")));
  ASSERT_OK(robot.PostScene("e_bot", Organized(Frames()[0])));
  EXPECT_THAT(reader.GetObject("e_bot", 999),
              StatusIs(StatusCode::kNotFound, HasSubstr("999")));
  EXPECT_THAT(robot.PlanTrackGrasp("e_bot", 999),
              StatusIs(StatusCode::kNotFound, HasSubstr("999")));
  EXPECT_THAT(robot.TeachTrack("e_bot", 1, "x"),
              StatusIs(StatusCode::kPermissionDenied));
  EXPECT_THAT(robot.GetObject("e_bot", -1),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("track_id")));
  api::SceneRequest bad = Organized(Frames()[0]);
  bad.cloud.width = 100;  // 100 * 480 is not the point count
  EXPECT_THAT(
      robot.PostScene("e_bot", bad),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("/cloud/width")));
  EXPECT_THAT(robot.PostScene("bad robot!", Organized(Frames()[0])),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("robot")));
  client::Client teacher = Make(kTeacherToken);
  EXPECT_THAT(teacher.TeachTrack("e_bot", 1, "no good!"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("/category")));
}

}  // namespace
}  // namespace engram::testing
