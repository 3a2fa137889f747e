// Runs the real `engram` binary on a local knowledge base (a SQLite file),
// as a user would. The commands print what `engram --server URL --json`
// prints: per FILE, {"file", "response"} with the server's answer.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/testing/engram_cli.h"

namespace {

using engram::testing::CliRun;
using engram::testing::Engram;

nlohmann::json Json(const CliRun& run) {
  return nlohmann::json::parse(run.out);
}

// The server's answer for the `i`th FILE of a command.
nlohmann::json Answer(const CliRun& run, size_t i = 0) {
  return Json(run).at(i).at("response");
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// x,y,z,qx,qy,qz,qw of a gripper at `p` approaching along `approach` (+z of
// G), with G's x axis up.
std::string PoseFlag(const Eigen::Vector3d& p,
                     const Eigen::Vector3d& approach) {
  Eigen::Matrix3d R;
  R.col(2) = approach.normalized();
  R.col(0) = Eigen::Vector3d::UnitZ();
  R.col(1) = R.col(2).cross(R.col(0));
  const Eigen::Quaterniond q(R);
  std::ostringstream out;
  out.precision(17);
  out << p.x() << "," << p.y() << "," << p.z() << "," << q.x() << "," << q.y()
      << "," << q.z() << "," << q.w();
  return out.str();
}

class KnowledgeCliTest : public ::testing::Test {
 protected:
  // The views are written once for the suite (each run of the binary costs
  // a few hundred milliseconds of library loading).
  static void SetUpTestSuite() {
    char tmpl[] = "/tmp/engram_knowledge_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    views_ = new std::string(tmpl);
    for (const auto& [name, shape, seed] :
         std::vector<std::tuple<std::string, std::string, int>>{
             {"mug1", "mug", 1},
             {"mug2", "mug", 2},
             {"mug3", "mug", 3},
             {"box1", "box", 1},
             {"box2", "box", 2},
             {"can1", "can", 1}}) {
      ASSERT_EQ(Engram("synth " + *views_ + "/" + name + ".pcd --shape " +
                       shape + " --seed " + std::to_string(seed))
                    .exit_code,
                0);
    }
  }
  static void TearDownTestSuite() {
    ASSERT_EQ(std::system(("rm -rf '" + *views_ + "'").c_str()), 0);
    delete views_;
  }
  void SetUp() override {
    char tmpl[] = "/tmp/engram_knowledge_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    k_ = "--knowledge " + dir_ + "/k.db ";
  }
  void TearDown() override {
    ASSERT_EQ(std::system(("rm -rf '" + dir_ + "'").c_str()), 0);
  }
  static std::string Path(const std::string& name) {
    return *views_ + "/" + name + ".pcd";
  }
  static std::string* views_;
  std::string dir_, k_;
};

std::string* KnowledgeCliTest::views_ = nullptr;

TEST_F(KnowledgeCliTest, TeachAskCorrectAndForgetCategories) {
  CliRun taught = Engram("teach " + k_ + "--category mug " + Path("mug1") +
                         " " + Path("mug2"));
  ASSERT_EQ(taught.exit_code, 0) << taught.out;
  ASSERT_EQ(Json(taught).size(), 2u);
  EXPECT_EQ(Json(taught)[1]["file"], Path("mug2"));
  EXPECT_EQ(Answer(taught, 0)["created_category"], true);
  EXPECT_EQ(Answer(taught, 1)["category_views"], 2);
  ASSERT_EQ(Engram("teach " + k_ + "--category box " + Path("box1")).exit_code,
            0);

  CliRun asked = Engram("ask " + k_ + Path("mug3") + " " + Path("box2"));
  ASSERT_EQ(asked.exit_code, 0);
  const auto answers = Json(asked);
  ASSERT_EQ(answers.size(), 2u);
  EXPECT_EQ(answers[0]["response"]["category"], "mug");
  EXPECT_EQ(answers[1]["response"]["category"], "box");
  for (const auto& a : answers) {
    double sum = 0.0;
    for (const auto& s : a["response"]["scores"]) {
      sum += s["posterior"].get<double>();
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
  // Answers come from the knowledge base: asking again is bit-identical.
  EXPECT_EQ(Engram("ask " + k_ + Path("mug3") + " " + Path("box2")).out,
            asked.out);

  // The can is not a box: correct it, and it becomes its own category's.
  CliRun corrected = Engram("correct " + k_ + "--category can " + Path("can1"));
  ASSERT_EQ(corrected.exit_code, 0);
  EXPECT_EQ(Answer(corrected)["correction"], true);
  EXPECT_EQ(Answer(corrected)["created_category"], true);
  EXPECT_EQ(Answer(Engram("ask " + k_ + Path("can1")))["category"], "can");

  CliRun forgot = Engram("forget " + k_ + "--category can");
  ASSERT_EQ(forgot.exit_code, 0);
  EXPECT_EQ(Json(forgot)["deleted"], "can");
  EXPECT_EQ(Json(forgot)["views_removed"], 1);
  EXPECT_EQ(Engram("forget " + k_ + "--category can").exit_code, 1);
  const auto listed = Json(Engram("knowledge " + k_));
  EXPECT_EQ(listed["categories"].size(), 2u);
  EXPECT_EQ(listed["count_mode"], "scaled_mass");
}

TEST_F(KnowledgeCliTest, AffordancesAndGraspsEndToEnd) {
  // The synthetic views are seen from (0.6, 0.2, 0.5); grasp the mug on its
  // visible side, 8 cm from the axis, at 5 cm height.
  const Eigen::Vector3d towards_eye = Eigen::Vector3d(0.6, 0.2, 0).normalized();
  const Eigen::Vector3d p = 0.08 * towards_eye + Eigen::Vector3d(0, 0, 0.05);
  ASSERT_EQ(Engram("teach-affordance " + k_ + "--affordance side_grasp " +
                   Path("mug1"))
                .exit_code,
            0);
  CliRun taught =
      Engram("teach-grasp " + k_ + "--affordance side_grasp --pose " +
             PoseFlag(p, -towards_eye) + " " + Path("mug1"));
  ASSERT_EQ(taught.exit_code, 0) << taught.out;
  EXPECT_EQ(Answer(taught)["template_id"], 1);

  CliRun asked = Engram("ask " + k_ + Path("mug2"));
  ASSERT_EQ(asked.exit_code, 0);
  EXPECT_EQ(Answer(asked)["affordance"]["name"], "side_grasp");

  CliRun planned = Engram("grasp " + k_ + Path("mug2"));
  ASSERT_EQ(planned.exit_code, 0);
  const auto plan = Answer(planned);
  ASSERT_TRUE(plan["found"].get<bool>()) << planned.out;
  EXPECT_EQ(plan["affordance"]["name"], "side_grasp");
  const auto& best = plan["grasp"]["pose"];
  const Eigen::Vector3d got(best["position"][0], best["position"][1],
                            best["position"][2]);
  EXPECT_LT((got - p).norm(), 0.01);
  ASSERT_EQ(best["orientation"].size(), 4u);

  // Out of reach: a plain answer, exit 0.
  const auto far = Answer(
      Engram("grasp " + k_ + Path("mug2") + " --base 5,5,5 --reach 0.5"));
  EXPECT_FALSE(far["found"].get<bool>());
  EXPECT_NE(far["reason"].get<std::string>().find("reachable"),
            std::string::npos);
  // A box is far from every taught affordance instance: Unknown, no grasp.
  const auto box = Answer(Engram("grasp " + k_ + Path("box1")));
  EXPECT_EQ(box["affordance"]["name"], "Unknown");
  EXPECT_FALSE(box["found"].get<bool>());

  const auto listed = Json(Engram("knowledge " + k_));
  ASSERT_EQ(listed["affordances"].size(), 1u);
  EXPECT_EQ(listed["affordances"][0]["instances"], 1);
  ASSERT_EQ(listed["grasp_templates"].size(), 1u);
  EXPECT_EQ(listed["grasp_templates"][0]["affordance"], "side_grasp");
}

TEST_F(KnowledgeCliTest, ExitCodesSeparateUsageFromFailure) {
  EXPECT_EQ(Engram("teach --category mug " + Path("mug1")).exit_code, 2);
  EXPECT_EQ(Engram("teach " + k_ + Path("mug1")).exit_code, 2);
  EXPECT_EQ(Engram("teach " + k_ + "--category mug").exit_code, 2);
  EXPECT_EQ(
      Engram("teach " + k_ + "--category mug --count-mode odd " + Path("mug1"))
          .exit_code,
      2);
  EXPECT_EQ(Engram("ask " + k_ + Path("mug1")).exit_code, 1);  // no file yet
  EXPECT_EQ(Engram("teach " + k_ + "--category mug " + dir_ + "/missing.pcd")
                .exit_code,
            1);
  EXPECT_EQ(Engram("teach-grasp " + k_ + "--affordance a --pose 1,2,3 " +
                   Path("mug1"))
                .exit_code,
            2);
  EXPECT_EQ(Engram("teach-grasp " + k_ +
                   "--affordance a --pose 0,0,0,0,0,0,3 " + Path("mug1"))
                .exit_code,
            2);
  // A pose that points away from the object fails with the reason.
  EXPECT_EQ(Engram("teach-grasp " + k_ +
                   "--affordance a --pose 1,1,1,0,0,0,1 " + Path("mug1"))
                .exit_code,
            1);
  EXPECT_EQ(Engram("forget " + k_).exit_code, 2);
  EXPECT_EQ(Engram("forget " + k_ + "--category a --template 2").exit_code, 2);
  EXPECT_EQ(
      Engram("teach " + k_ + "--category 'a b' " + Path("mug1")).exit_code, 2);
  EXPECT_EQ(
      Engram("teach-affordance " + k_ + "--affordance Unknown " + Path("mug1"))
          .exit_code,
      2);
  EXPECT_EQ(Engram("knowledge " + k_ + "export extra").exit_code, 2);
  EXPECT_EQ(
      Engram("grasp " + k_ + Path("mug1") + " --selection best").exit_code, 2);
  // A file that is not an engram knowledge base is a failure, not a crash,
  // and is left as it was, whichever command names it.
  const std::string text =
      R"({"format": "engram-knowledge", "version": 1, "good": 3})";
  std::ofstream(dir_ + "/k.db") << text;
  EXPECT_EQ(Engram("ask " + k_ + Path("mug1")).exit_code, 1);
  EXPECT_EQ(Engram("teach " + k_ + "--category mug " + Path("mug1")).exit_code,
            1);
  EXPECT_EQ(Engram("knowledge " + k_).exit_code, 1);
  EXPECT_EQ(Slurp(dir_ + "/k.db"), text);
  EXPECT_EQ(Engram("teach --help").exit_code, 0);
}

}  // namespace
