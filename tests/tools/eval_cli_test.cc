// `engram datagen` and `engram eval` as a user runs them: exit codes, the
// files written, and the same seed giving the same bytes and results.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/testing/engram_cli.h"

namespace {

namespace fs = std::filesystem;

using engram::testing::CliRun;
using engram::testing::Engram;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class EvalCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/engram_evalcli_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
};

TEST_F(EvalCliTest, DatagenThenEvalWritesTheTablePlotsAndPerRunJson) {
  const std::string data = dir_ + "/data";
  const std::string gen =
      "datagen " + data +
      " --categories mug,cup,bowl,plate --instances 2 --views-per-pose 4 "
      "--seed 9";
  ASSERT_EQ(Engram(gen).exit_code, 0);
  ASSERT_EQ(Engram(gen.substr(0, gen.find(data)) + dir_ + "/again" +
                   gen.substr(gen.find(data) + data.size()))
                .exit_code,
            0);
  // Same seed, same bytes (spot check: the manifest and one view).
  EXPECT_EQ(Slurp(data + "/dataset.json"), Slurp(dir_ + "/again/dataset.json"));
  EXPECT_EQ(Slurp(data + "/cup/cup_1/cup_1_3.pcd"),
            Slurp(dir_ + "/again/cup/cup_1/cup_1_3.pcd"));

  const std::string eval =
      "eval " + data + " --runs 2 --seed 4 --learners nb,nn --out ";
  CliRun first = Engram(eval + dir_ + "/e1");
  ASSERT_EQ(first.exit_code, 0);
  EXPECT_NE(first.out.find("| QCI | ALC | AIC | GCA | APA |"),
            std::string::npos);
  ASSERT_EQ(Engram(eval + dir_ + "/e2").exit_code, 0);
  const fs::path config = fs::path(dir_) / "e1" / "good15-third_moment_nn";
  for (const char* f :
       {"run_4.json", "run_5.json", "accuracy_4.svg", "learned.svg"}) {
    EXPECT_TRUE(fs::exists(config / f)) << f;
  }
  const auto run = nlohmann::json::parse(Slurp(config / "run_4.json"));
  EXPECT_GT(run["iterations"].size(), 0u);
  for (const char* key :
       {"category", "answer", "correct", "protocol_accuracy"}) {
    EXPECT_TRUE(run["iterations"][0].contains(key)) << key;
  }
  // Same seed, same results.
  for (const auto& e : fs::directory_iterator(fs::path(dir_) / "e1")) {
    if (!e.is_directory()) continue;
    for (const char* f : {"run_4.json", "run_5.json"}) {
      EXPECT_EQ(Slurp(e.path() / f),
                Slurp(fs::path(dir_) / "e2" / e.path().filename() / f));
    }
  }
  EXPECT_TRUE(fs::exists(fs::path(dir_) / "e1" / "summary.md"));
}

TEST_F(EvalCliTest, ExitCodesSeparateUsageFromFailure) {
  EXPECT_EQ(Engram("datagen").exit_code, 2);
  EXPECT_EQ(Engram("datagen " + dir_ + "/x --instances 0").exit_code, 2);
  EXPECT_EQ(Engram("datagen " + dir_ + "/x --categories unicorn").exit_code, 2);
  EXPECT_EQ(Engram("datagen " + dir_ + "/x --mode movies").exit_code, 2);
  EXPECT_EQ(Engram("datagen --list-categories").exit_code, 0);
  EXPECT_EQ(Engram("eval").exit_code, 2);
  EXPECT_EQ(Engram("eval " + dir_ + " --runs 0").exit_code, 2);
  EXPECT_EQ(Engram("eval " + dir_ + " --descriptors shot").exit_code, 2);
  EXPECT_EQ(Engram("eval " + dir_ + " --learners svm").exit_code, 2);
  EXPECT_EQ(Engram("eval " + dir_ + "/missing --out " + dir_ + "/o").exit_code,
            1);
}

}  // namespace
