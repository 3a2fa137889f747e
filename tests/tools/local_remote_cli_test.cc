// `engram COMMAND --knowledge k.db` against `engram --server URL --json
// COMMAND` on a live engramd: the local mode runs the server's use cases
// on the server's database, so the two print the same, and a bundle
// written by either side's export imports into the other.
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
using Json = nlohmann::json;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class LocalRemoteCliTest : public RemoteCliFixture {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    for (int i = 0; i < 2; ++i) {
      Write("box" + std::to_string(i) + ".pcd", SyntheticView("box", 10 + i));
      Write("can" + std::to_string(i) + ".pcd", SyntheticView("can", 20 + i));
    }
    Write("ask_box.pcd", SyntheticView("box", 99));
    Write("object.pcd", GraspObject());
  }
  static void TearDownTestSuite() { delete dir_; }

  static void Write(const std::string& name,
                    const perception::PointCloud& cloud) {
    KS_CHECK(perception::WritePcdFile(dir_->File(name), cloud).ok());
  }
  static std::string File(const std::string& name) { return dir_->File(name); }

  // The same command on the local knowledge base `db` and, as a teacher,
  // on this test's engramd.
  RemoteCliRun Local(const std::string& db, const std::string& args) const {
    return Engram(args + " --knowledge " + db);
  }
  RemoteCliRun Remote(const std::string& args) const {
    return As(kAdminToken, "--json " + args);
  }

  // What a run printed, which must be a JSON document; "" (and a failure)
  // when it did not succeed.
  static std::string Printed(const RemoteCliRun& run) {
    EXPECT_EQ(run.exit_code, 0) << run.err;
    EXPECT_FALSE(Json::parse(run.out, nullptr, false).is_discarded())
        << run.out;
    return run.exit_code == 0 ? run.out : "";
  }

  // Teaches categories, an affordance and a grasp, the same way on both
  // sides; every answer printed alike.
  void TeachBoth(const std::string& db) {
    const std::string pose = PoseFlag(SideGrasp());
    for (const std::string& args :
         {"teach --category box " + File("box0.pcd") + " " + File("box1.pcd"),
          "teach --category can " + File("can0.pcd"),
          "correct --category can " + File("can1.pcd"),
          "teach-affordance --affordance side_grasp " + File("object.pcd"),
          "teach-grasp --affordance side_grasp --pose " + pose + " " +
              File("object.pcd")}) {
      const std::string local = Printed(Local(db, args));
      ASSERT_FALSE(local.empty()) << args;
      EXPECT_EQ(local, Printed(Remote(args))) << args;
    }
  }

  static std::string PoseFlag(const perception::Pose& X_WG) {
    const auto q = perception::QuaternionXyzw(X_WG.orientation);
    std::ostringstream out;
    out.precision(17);
    out << X_WG.position.x() << "," << X_WG.position.y() << ","
        << X_WG.position.z() << "," << q[0] << "," << q[1] << "," << q[2] << ","
        << q[3];
    return out.str();
  }

  static TempDir* dir_;
};

TempDir* LocalRemoteCliTest::dir_ = nullptr;

TEST_F(LocalRemoteCliTest, LocalAndRemoteAnswersAreTheSame) {
  TempDir local;
  const std::string db = local.File("k.db");
  ASSERT_NO_FATAL_FAILURE(TeachBoth(db));
  for (const std::string& args :
       {"ask " + File("ask_box.pcd") + " " + File("object.pcd") + " --top 2",
        "grasp " + File("object.pcd"),
        "grasp " + File("object.pcd") + " --base 5,5,5 --reach 0.5",
        "grasp " + File("box0.pcd") + " --affordance side_grasp"}) {
    const std::string here = Printed(Local(db, args));
    ASSERT_FALSE(here.empty()) << args;
    EXPECT_EQ(here, Printed(Remote(args))) << args;
  }
  const Json asked = Json::parse(Local(db, "ask " + File("ask_box.pcd")).out);
  EXPECT_EQ(asked[0]["response"]["category"], "box");
  // The same refusal on both sides: the server's wire layer decides.
  EXPECT_EQ(
      Local(db, "teach-affordance --affordance Unknown " + File("box0.pcd"))
          .exit_code,
      2);
  EXPECT_EQ(Remote("teach-affordance --affordance Unknown " + File("box0.pcd"))
                .exit_code,
            3);
  const RemoteCliRun forgot = Local(db, "forget --category can");
  ASSERT_EQ(forgot.exit_code, 0) << forgot.err;
  EXPECT_EQ(forgot.out, Remote("forget --category can").out);
}

TEST_F(LocalRemoteCliTest, BundlesTravelBothWays) {
  TempDir local;
  const std::string db = local.File("k.db");
  ASSERT_NO_FATAL_FAILURE(TeachBoth(db));

  // The CLI's export is the server's bundle: engramd's own export of the
  // same knowledge has the same entries (only the time stamps differ).
  const std::string mine = local.File("local.json");
  const RemoteCliRun exported = Local(db, "knowledge export --out " + mine);
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_EQ(Json::parse(exported.out)["views"], 4);
  const Json local_bundle = Json::parse(Slurp(mine));
  EXPECT_EQ(local_bundle["format"], "engram-knowledge");
  const Json server_bundle = Json::parse(Remote("export").out);
  for (const char* key : {"views", "affordance_instances", "grasp_templates"}) {
    ASSERT_EQ(local_bundle[key].size(), server_bundle[key].size()) << key;
    for (size_t i = 0; i < local_bundle[key].size(); ++i) {
      EXPECT_EQ(local_bundle[key][i]["cloud"], server_bundle[key][i]["cloud"])
          << key << " " << i;
    }
  }

  // CLI -> engramd: a second server imports the CLI's bundle and answers as
  // the knowledge base it came from.
  TempDir other_dir;
  auto other = EngramdProcess::Start(other_dir.File("k.db"), other_dir.path(),
                                     {"--tokens", WriteTokensFile(other_dir)});
  ASSERT_OK(other);
  const std::string other_server =
      "--server http://127.0.0.1:" + std::to_string((*other)->port()) +
      " --token " + kAdminToken + " --json ";
  const RemoteCliRun imported = Engram(other_server + "import " + mine);
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  EXPECT_EQ(Json::parse(imported.out)["views"], 4);
  const std::string ask =
      "ask " + File("ask_box.pcd") + " " + File("object.pcd");
  const std::string grasp = "grasp " + File("object.pcd");
  const std::string asked = Printed(Local(db, ask));
  const std::string planned = Printed(Local(db, grasp));
  EXPECT_EQ(Printed(Engram(other_server + ask)), asked);
  EXPECT_EQ(Printed(Engram(other_server + grasp)), planned);

  // engramd -> CLI: the second server's export imports into a new local
  // knowledge base, with the same contents and the same answers.
  const std::string theirs = local.File("server.json");
  ASSERT_EQ(Engram(other_server + "export --out " + theirs).exit_code, 0);
  const std::string copy = local.File("copy.db");
  const RemoteCliRun back = Local(copy, "knowledge import " + theirs);
  ASSERT_EQ(back.exit_code, 0) << back.err;
  EXPECT_EQ(back.out, imported.out);
  const std::string listed = Printed(Local(db, "knowledge"));
  EXPECT_EQ(Printed(Local(copy, "knowledge")), listed);
  EXPECT_EQ(Printed(Local(copy, ask)), asked);
  EXPECT_EQ(Printed(Local(copy, grasp)), planned);

  // A file that is not a bundle is refused, and nothing is added.
  std::ofstream(local.File("not_a_bundle.json")) << R"({"format": "x"})";
  const RemoteCliRun refused =
      Local(copy, "knowledge import " + local.File("not_a_bundle.json"));
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_THAT(refused.err, HasSubstr("/format"));
  EXPECT_EQ(Printed(Local(copy, "knowledge")), listed);
}

}  // namespace
}  // namespace engram::testing
