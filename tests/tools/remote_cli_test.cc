// `engram --server URL ...` as a user runs it against a live engramd: every
// remote command with PCD and PLY files, human-readable and --json output,
// and exit codes that tell usage errors (2), server errors (3), connection
// failures (4) and unreadable local files (1) apart.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "perception/cloud_io.h"
#include "perception/pose.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/remote_cli_fixture.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using Json = nlohmann::json;

using CliRun = RemoteCliRun;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class RemoteCliTest : public RemoteCliFixture {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    for (int i = 0; i < 3; ++i) {
      Write("box" + std::to_string(i) + ".pcd", SyntheticView("box", 10 + i));
      Write("can" + std::to_string(i) + ".pcd", SyntheticView("can", 20 + i));
    }
    Write("ask_box.pcd", SyntheticView("box", 99));
    Write("fix_can.pcd", SyntheticView("can", 98));
    Write("object.pcd", GraspObject());
    WritePly("can.ply", SyntheticView("can", 97));
    perception::PointCloud two;
    two.points = {{0, 0, 0}, {1, 1, 1}};
    two.width = 2;
    Write("two.pcd", two);
  }
  static void TearDownTestSuite() { delete dir_; }

  static void Write(const std::string& name,
                    const perception::PointCloud& cloud) {
    KS_CHECK(perception::WritePcdFile(dir_->File(name), cloud).ok());
  }
  static void WritePly(const std::string& name,
                       const perception::PointCloud& cloud) {
    std::ofstream out(dir_->File(name));
    out << "ply\nformat ascii 1.0\nelement vertex " << cloud.size()
        << "\nproperty float x\nproperty float y\nproperty float z\n"
           "end_header\n";
    for (const auto& p : cloud.points) {
      out << p.x() << " " << p.y() << " " << p.z() << "\n";
    }
  }
  static std::string File(const std::string& name) { return dir_->File(name); }
  static TempDir* dir_;
};

TempDir* RemoteCliTest::dir_ = nullptr;

TEST_F(RemoteCliTest, TeachAskCorrectAndLookAsAUserWould) {
  CliRun taught =
      As(kTeacherToken, "teach --category box " + File("box0.pcd") + " " +
                            File("box1.pcd") + " " + File("box2.pcd"));
  ASSERT_EQ(taught.exit_code, 0) << taught.err;
  EXPECT_THAT(taught.out, HasSubstr("box0.pcd: taught box (view "));
  EXPECT_THAT(taught.out, HasSubstr("box has 1 views; new category)"));
  EXPECT_THAT(taught.out, HasSubstr("box has 3 views)"));
  ASSERT_EQ(As(kTeacherToken, "teach --category can " + File("can0.pcd") + " " +
                                  File("can1.pcd") + " " + File("can2.pcd"))
                .exit_code,
            0);

  CliRun asked =
      As(kRobotToken, "ask " + File("ask_box.pcd") + " --top 2 --frame camera");
  ASSERT_EQ(asked.exit_code, 0) << asked.err;
  EXPECT_THAT(asked.out, ::testing::ContainsRegex(
                             "ask_box.pcd: (box|Unknown \\(nearest box,) "
                             "\\(?confidence [0-9.]+, posterior "));
  EXPECT_THAT(asked.out, HasSubstr("; affordance Unknown"));
  EXPECT_THAT(asked.out, HasSubstr("  top: box "));

  CliRun json = As(kRobotToken, "--json ask " + File("ask_box.pcd"));
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const Json answers = Json::parse(json.out);
  ASSERT_EQ(answers.size(), 1u);
  EXPECT_EQ(answers[0]["file"], File("ask_box.pcd"));
  // One view per category: the answer may be Unknown, the nearest is box.
  EXPECT_EQ(answers[0]["response"]["nearest"], "box");
  // --json may also follow the command.
  EXPECT_EQ(Json::parse(As(kRobotToken, "ask --json " + File("ask_box.pcd"))
                            .out)[0]["response"]["nearest"],
            "box");

  CliRun fixed =
      As(kTeacherToken, "correct --category can " + File("fix_can.pcd"));
  ASSERT_EQ(fixed.exit_code, 0) << fixed.err;
  EXPECT_THAT(fixed.out, HasSubstr("corrected to can"));
  // PLY files are read too.
  EXPECT_EQ(
      As(kTeacherToken, "teach --category can " + File("can.ply")).exit_code,
      0);

  CliRun listed = As(kReaderToken, "categories");
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  EXPECT_THAT(listed.out, HasSubstr("category"));
  EXPECT_THAT(listed.out, HasSubstr("2 categories, 8 views"));
  const Json list = Json::parse(As(kReaderToken, "--json categories").out);
  EXPECT_EQ(list["total_views"], 8);
  CliRun one = As(kReaderToken, "categories can");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_THAT(one.out, HasSubstr("can: 5 views, 1 corrections"));
  EXPECT_THAT(one.out, HasSubstr("by tom at "));
  EXPECT_THAT(one.out, HasSubstr("(correction)"));

  CliRun info = As(kRobotToken, "info");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_THAT(info.out, HasSubstr("you are r2 (role robot)"));
  // The token may come from $ENGRAM_TOKEN instead of the command line.
  CliRun env = Engram("--server " + Url() + " info",
                      std::string("ENGRAM_TOKEN=") + kReaderToken);
  EXPECT_THAT(env.out, HasSubstr("you are viewer (role reader)"));
}

TEST_F(RemoteCliTest, AffordanceGraspExportImportAndForget) {
  const auto q = perception::QuaternionXyzw(SideGrasp().orientation);
  const Eigen::Vector3d& p = SideGrasp().position;
  std::ostringstream pose;
  pose.precision(17);
  pose << p.x() << "," << p.y() << "," << p.z() << "," << q[0] << "," << q[1]
       << "," << q[2] << "," << q[3];
  CliRun afford =
      As(kTeacherToken, "teach-affordance --affordance side_grasp " +
                            File("object.pcd") + " --table-normal 0,0,1");
  ASSERT_EQ(afford.exit_code, 0) << afford.err;
  EXPECT_THAT(afford.out, HasSubstr("affordance side_grasp (instance "));
  CliRun grasp = As(kTeacherToken,
                    "teach-grasp --affordance side_grasp "
                    "--pose " +
                        pose.str() + " " + File("object.pcd"));
  ASSERT_EQ(grasp.exit_code, 0) << grasp.err;
  EXPECT_THAT(grasp.out, HasSubstr("grasp template "));
  EXPECT_THAT(grasp.out, HasSubstr(" for side_grasp (key point "));

  CliRun plan = As(kRobotToken,
                   "grasp " + File("object.pcd") + " --base 0,0,0 --reach 1.5");
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  EXPECT_THAT(plan.out, HasSubstr("grasp for affordance side_grasp"));
  EXPECT_THAT(plan.out, HasSubstr("best: template "));
  EXPECT_THAT(plan.out, HasSubstr("(x y z w)"));
  const Json planned =
      Json::parse(As(kRobotToken, "--json grasp " + File("object.pcd")).out);
  EXPECT_EQ(planned[0]["response"]["found"], true);
  CliRun far = As(kRobotToken, "grasp " + File("object.pcd") +
                                   " --box-min 5,5,5 --box-max 6,6,6");
  ASSERT_EQ(far.exit_code, 0) << far.err;
  EXPECT_THAT(far.out, HasSubstr("no grasp ("));
  EXPECT_EQ(Json::parse(As(kReaderToken, "affordances").out)["instances"], 1);
  EXPECT_EQ(Json::parse(As(kReaderToken, "grasps").out)["grasps"].size(), 1u);

  ASSERT_EQ(
      As(kTeacherToken, "teach --category block " + File("box0.pcd")).exit_code,
      0);
  const std::string bundle = File("bundle.json");
  CliRun exported = As(kAdminToken, "export --out " + bundle);
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_THAT(exported.out, HasSubstr("affordance instances, 1 grasp "
                                      "templates to "));
  const Json b = Json::parse(Slurp(bundle));
  EXPECT_EQ(b["format"], "engram-knowledge");
  EXPECT_EQ(Json::parse(As(kAdminToken, "export").out)["views"].size(),
            b["views"].size());

  TempDir other_dir;
  auto other = EngramdProcess::Start(other_dir.File("k.db"), other_dir.path(),
                                     {"--tokens", WriteTokensFile(other_dir)});
  ASSERT_OK(other);
  const std::string other_url =
      "http://127.0.0.1:" + std::to_string((*other)->port());
  CliRun imported = Engram("--server " + other_url + " --token " + kAdminToken +
                           " import " + bundle);
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  EXPECT_THAT(
      imported.out,
      HasSubstr("imported " + std::to_string(b["views"].size()) + " views"));
  EXPECT_THAT(imported.out, HasSubstr("1 affordance instances, 1 grasp"));

  EXPECT_EQ(As(kTeacherToken, "forget --category block").exit_code, 3);
  CliRun forgot = As(kAdminToken, "forget --category block");
  ASSERT_EQ(forgot.exit_code, 0) << forgot.err;
  EXPECT_THAT(forgot.out, HasSubstr("deleted block (1 views)"));
}

TEST_F(RemoteCliTest, UsageErrorsExitTwo) {
  // One case per kind of mistake (each run starts the engram binary, which
  // costs about 0.2 s).
  const std::vector<std::string> usage_errors = {
      "--server",
      "--token x ask f.pcd",
      "--server https://x ask f.pcd",
      "--server http://x:99999/path ask f.pcd",
      "--server " + Url() + " describe " + File("box0.pcd"),
      "--server " + Url() + " ask",
      "--server " + Url() + " ask " + File("box0.pcd") + " --top 0",
      "--server " + Url() + " teach " + File("box0.pcd"),
      "--server " + Url() +
          " teach-grasp --affordance a --pose 0,0,0,0,0,0,2 " +
          File("object.pcd"),
      "--server " + Url() + " grasp " + File("object.pcd") + " --base 0,0,0"};
  for (const std::string& args : usage_errors) {
    CliRun run = Engram(args);
    EXPECT_EQ(run.exit_code, 2) << args << "\n" << run.err;
    EXPECT_FALSE(run.err.empty()) << args;
  }
  CliRun help = Engram("--server " + Url() + " help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("3 the server answered with an error"));
  EXPECT_EQ(Engram("--server " + Url() + " ask --help").exit_code, 0);
  // Without --server the local commands are as they were.
  EXPECT_EQ(Engram("describe " + File("box0.pcd")).exit_code, 0);
  EXPECT_THAT(Engram("help").out, HasSubstr("--server URL"));
}

TEST_F(RemoteCliTest, ServerErrorsExitThreeAndSayWhatTheServerSaid) {
  CliRun no_token = Engram("--server " + Url() + " categories");
  EXPECT_EQ(no_token.exit_code, 3);
  EXPECT_THAT(no_token.err,
              HasSubstr("server answered 401 UNAUTHENTICATED: missing "
                        "Authorization"));
  CliRun robot = As(kRobotToken, "teach --category box " + File("box0.pcd"));
  EXPECT_EQ(robot.exit_code, 3);
  EXPECT_THAT(robot.err, HasSubstr("box0.pcd: server answered 403 "
                                   "PERMISSION_DENIED"));
  CliRun missing = As(kReaderToken, "categories unicorn");
  EXPECT_EQ(missing.exit_code, 3);
  EXPECT_THAT(missing.err, HasSubstr("404 NOT_FOUND"));
  CliRun bad = As(kTeacherToken, "teach --category box " + File("two.pcd"));
  EXPECT_EQ(bad.exit_code, 3);
  EXPECT_THAT(bad.err, HasSubstr("400 INVALID_ARGUMENT: /cloud/data: 2 "
                                 "points; at least 3"));
  CliRun bad_name =
      As(kTeacherToken, "teach --category 'a b' " + File("box0.pcd"));
  EXPECT_EQ(bad_name.exit_code, 3);
  EXPECT_THAT(bad_name.err, HasSubstr("/name"));
  CliRun json =
      As(kTeacherToken, "--json teach --category box " + File("two.pcd"));
  EXPECT_EQ(json.exit_code, 3);
  const Json e = Json::parse(json.err);
  EXPECT_EQ(e["error"]["code"], "INVALID_ARGUMENT");
  EXPECT_EQ(e["http_status"], 400);
  EXPECT_EQ(json.out, "");
  // A file that cannot be read is a local failure.
  CliRun unreadable =
      As(kTeacherToken, "teach --category box " + File("missing.pcd"));
  EXPECT_EQ(unreadable.exit_code, 1);
  EXPECT_THAT(unreadable.err, HasSubstr("missing.pcd"));
}

TEST_F(RemoteCliTest, NoServerExitsFour) {
  TempDir dir;
  auto gone = EngramdProcess::Start(dir.File("k.db"), dir.path());
  ASSERT_OK(gone);
  const std::string url = "http://127.0.0.1:" + std::to_string((*gone)->port());
  (*gone)->Kill();
  CliRun run = Engram("--server " + url + " --timeout 2 categories");
  EXPECT_EQ(run.exit_code, 4);
  EXPECT_THAT(run.err, HasSubstr("did not answer"));
  CliRun json = Engram("--server " + url + " --json ask " + File("box0.pcd"));
  EXPECT_EQ(json.exit_code, 4);
  EXPECT_EQ(Json::parse(json.err)["error"]["code"], "UNAVAILABLE");
}

}  // namespace
}  // namespace engram::testing
