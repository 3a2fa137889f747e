// The real engramd over loopback, driven through the C++ client: teach three
// categories, ask, correct, teach an affordance and a grasp, plan it; then
// restart the server on the same database and get identical answers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "clients/cpp/engram_client.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::HasSubstr;

const std::vector<std::string> kKinds = {"box", "can", "mug"};

// Everything the robot asks, recorded as JSON text so that two runs compare
// bit for bit.
std::vector<std::string> AskEverything(client::Client& robot) {
  std::vector<std::string> answers;
  for (const std::string& kind : kKinds) {
    for (uint64_t seed = 100; seed < 103; ++seed) {
      api::RecognizeRequest ask;
      ask.cloud = ToWire(SyntheticView(kind, seed));
      StatusOr<api::RecognizeResponse> r = robot.Recognize(ask);
      KS_CHECK(r.ok()) << r.status().ToString();
      answers.push_back(api::ToJson(*r).dump());
    }
  }
  api::PlanGraspRequest plan;
  Rng rng(5);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  plan.cloud = ToWire(
      synthetic::Transformed(GraspObject(), R, Eigen::Vector3d(0.3, 0.1, 0.0)));
  StatusOr<api::PlanGraspResponse> p = robot.PlanGrasp(plan);
  KS_CHECK(p.ok()) << p.status().ToString();
  answers.push_back(api::ToJson(*p).dump());
  return answers;
}

TEST(EndToEndTest, TeachAskCorrectGraspAndRestartGivesIdenticalAnswers) {
  TempDir dir;
  const std::string db = dir.File("engram.db");
  const std::string tokens = WriteTokensFile(dir);
  StatusOr<std::unique_ptr<EngramdProcess>> server =
      EngramdProcess::Start(db, dir.path(), {"--tokens", tokens});
  ASSERT_OK(server);
  client::Client teacher = ClientOn((*server)->port(), kTeacherToken);
  client::Client robot = ClientOn((*server)->port(), kRobotToken);

  ASSERT_OK(teacher.Health());
  // Before any teaching the answer says so plainly.
  api::RecognizeRequest first;
  first.cloud = ToWire(SyntheticView("mug", 1));
  StatusOr<api::RecognizeResponse> empty = robot.Recognize(first);
  ASSERT_OK(empty);
  EXPECT_FALSE(empty->category.has_value());
  EXPECT_THAT(empty->reason, HasSubstr("no category"));
  EXPECT_EQ(empty->affordance.name, "Unknown");

  // teach-category: three views of each of three categories.
  for (const std::string& kind : kKinds) {
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      api::TeachViewRequest teach;
      teach.cloud = ToWire(SyntheticView(kind, seed));
      StatusOr<api::TeachViewResponse> r = teacher.TeachView(kind, teach);
      ASSERT_OK(r);
      EXPECT_EQ(r->category, kind);
      EXPECT_EQ(r->created_category, seed == 1);
      EXPECT_EQ(r->category_views, seed);
    }
  }
  StatusOr<api::CategoryList> list = robot.ListCategories();
  ASSERT_OK(list);
  ASSERT_EQ(list->categories.size(), 3u);
  EXPECT_EQ(list->total_views, 9u);

  // ask-category: held-out views are recognised.
  int right = 0;
  for (const std::string& kind : kKinds) {
    for (uint64_t seed = 50; seed < 54; ++seed) {
      api::RecognizeRequest ask;
      ask.cloud = ToWire(SyntheticView(kind, seed));
      StatusOr<api::RecognizeResponse> r = robot.Recognize(ask);
      ASSERT_OK(r);
      ASSERT_TRUE(r->category.has_value());
      ASSERT_EQ(r->scores.size(), 3u);
      double sum = 0;
      for (const api::ScoreWire& s : r->scores) sum += s.posterior;
      EXPECT_NEAR(sum, 1.0, 1e-9);
      EXPECT_EQ(r->frame, "camera");
      // Three views per category are little evidence: some held-out views
      // are answered Unknown, with the right category as the nearest.
      EXPECT_EQ(*r->category, r->known ? *r->nearest : "Unknown");
      right += r->nearest == kind ? 1 : 0;
    }
  }
  EXPECT_GE(right, 10) << "of 12 held-out views";

  // correct-category: the teacher marks a view as a correction.
  api::TeachViewRequest correct;
  correct.cloud = ToWire(SyntheticView("can", 60));
  correct.correction = true;
  StatusOr<api::TeachViewResponse> corrected =
      teacher.TeachView("can", correct);
  ASSERT_OK(corrected);
  EXPECT_TRUE(corrected->correction);
  EXPECT_EQ(corrected->category_views, 4u);
  StatusOr<api::Json> can = robot.GetCategory("can");
  ASSERT_OK(can);
  EXPECT_EQ((*can)["views"], 4);
  EXPECT_EQ((*can)["corrections"], 1);
  EXPECT_EQ((*can)["view_list"][3]["taught_by"], "tom");

  // teach-affordance and teach-grasp on the asymmetric object.
  StatusOr<api::TeachGraspResponse> taught = TeachSideGrasp(teacher);
  ASSERT_OK(taught);
  EXPECT_NEAR(taught->key_point[0], 0.08, 0.005);
  EXPECT_NEAR(taught->key_point[1], -0.01, 0.005);
  EXPECT_NEAR(taught->key_point[2], 0.065, 0.005);

  // grasp: the same object moved and turned on the table gets the taught
  // grasp moved with it.
  api::PlanGraspRequest plan;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d t(0.3, 0.1, 0.0);
  plan.cloud = ToWire(synthetic::Transformed(GraspObject(), R, t));
  StatusOr<api::PlanGraspResponse> planned = robot.PlanGrasp(plan);
  ASSERT_OK(planned);
  ASSERT_TRUE(planned->found) << planned->reason;
  EXPECT_EQ(planned->affordance.name, "side_grasp");
  EXPECT_EQ(planned->grasp->template_id, taught->template_id);
  const Eigen::Vector3d expected = R * SideGrasp().position + t;
  const api::Vec3& got = planned->grasp->pose.position;
  EXPECT_LT((Eigen::Vector3d(got[0], got[1], got[2]) - expected).norm(), 0.02);
  // A workspace that excludes the object gives a plain reason, not an error.
  plan.workspace = api::WireWorkspace{api::Vec3{-5, -5, 0}, 0.5, {}, {}};
  StatusOr<api::PlanGraspResponse> unreachable = robot.PlanGrasp(plan);
  ASSERT_OK(unreachable);
  EXPECT_FALSE(unreachable->found);
  EXPECT_FALSE(unreachable->reason.empty());

  // Every change is in the audit log under the token's name.
  {
    sqlite3* h = nullptr;
    ASSERT_EQ(sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr),
              SQLITE_OK);
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(h,
                       "SELECT actor, action, count(*) FROM audit_log WHERE "
                       "actor = 'tom' GROUP BY action ORDER BY action",
                       -1, &st, nullptr);
    std::vector<std::string> rows;
    while (sqlite3_step(st) == SQLITE_ROW) {
      rows.push_back(std::string(reinterpret_cast<const char*>(
                         sqlite3_column_text(st, 1))) +
                     "=" + std::to_string(sqlite3_column_int(st, 2)));
    }
    sqlite3_finalize(st);
    sqlite3_close(h);
    EXPECT_EQ(rows,
              (std::vector<std::string>{"teach_affordance=1", "teach_grasp=1",
                                        "teach_view=10"}));
  }

  const std::vector<std::string> before = AskEverything(robot);
  StatusOr<api::Json> info = robot.Info();
  ASSERT_OK(info);
  EXPECT_EQ((*info)["counts"]["views"], 10);
  EXPECT_EQ((*info)["counts"]["grasp_templates"], 1);

  // A graceful stop, then a restart on the same file: identical answers.
  EXPECT_EQ((*server)->Terminate(), 0) << (*server)->Log();
  StatusOr<std::unique_ptr<EngramdProcess>> again =
      EngramdProcess::Start(db, dir.path(), {"--tokens", tokens});
  ASSERT_OK(again);
  client::Client robot2 = ClientOn((*again)->port(), kRobotToken);
  const std::vector<std::string> after = AskEverything(robot2);
  EXPECT_EQ(before, after);
  StatusOr<api::CategoryList> list2 = robot2.ListCategories();
  ASSERT_OK(list2);
  EXPECT_EQ(list2->total_views, 10u);
}

TEST(EndToEndTest, ExportImportMovesKnowledgeToAnotherServer) {
  TempDir dir;
  const std::string tokens = WriteTokensFile(dir);
  StatusOr<std::unique_ptr<EngramdProcess>> a =
      EngramdProcess::Start(dir.File("a.db"), dir.path(), {"--tokens", tokens});
  ASSERT_OK(a);
  StatusOr<std::unique_ptr<EngramdProcess>> b =
      EngramdProcess::Start(dir.File("b.db"), dir.path(), {"--tokens", tokens});
  ASSERT_OK(b);
  client::Client ta = ClientOn((*a)->port(), kTeacherToken);
  client::Client tb = ClientOn((*b)->port(), kTeacherToken);
  for (const std::string& kind : kKinds) {
    for (uint64_t seed = 1; seed <= 2; ++seed) {
      api::TeachViewRequest teach;
      teach.cloud = ToWire(SyntheticView(kind, seed));
      teach.correction = seed == 2;
      ASSERT_OK(ta.TeachView(kind, teach));
    }
  }
  ASSERT_OK(TeachSideGrasp(ta));

  StatusOr<api::Json> bundle = ta.Export();
  ASSERT_OK(bundle);
  EXPECT_EQ((*bundle)["format"], "engram-knowledge");
  EXPECT_EQ((*bundle)["views"].size(), 6u);
  StatusOr<api::Json> imported = tb.Import(*bundle);
  ASSERT_OK(imported);
  EXPECT_EQ((*imported)["views"], 6);
  EXPECT_EQ((*imported)["new_categories"], 3);
  EXPECT_EQ((*imported)["grasp_templates"], 1);

  // Both servers now answer alike.
  for (const std::string& kind : kKinds) {
    api::RecognizeRequest ask;
    ask.cloud = ToWire(SyntheticView(kind, 40));
    StatusOr<api::RecognizeResponse> ra = ta.Recognize(ask);
    StatusOr<api::RecognizeResponse> rb = tb.Recognize(ask);
    ASSERT_OK(ra);
    ASSERT_OK(rb);
    EXPECT_EQ(api::ToJson(*ra).dump(), api::ToJson(*rb).dump());
  }
  StatusOr<api::Json> mug = tb.GetCategory("mug");
  ASSERT_OK(mug);
  EXPECT_EQ((*mug)["corrections"], 1);
  // The original teacher is kept; the import itself is audited to "tom".
  EXPECT_EQ((*mug)["view_list"][0]["taught_by"], "tom");

  // A robot may not import, a reader may not plan.
  client::Client rb = ClientOn((*b)->port(), kRobotToken);
  EXPECT_THAT(rb.Import(*bundle), StatusIs(StatusCode::kPermissionDenied));
  client::Client reader = ClientOn((*b)->port(), kReaderToken);
  api::PlanGraspRequest plan;
  plan.cloud = ToWire(GraspObject());
  EXPECT_THAT(reader.PlanGrasp(plan), StatusIs(StatusCode::kPermissionDenied));
}

}  // namespace
}  // namespace engram::testing
