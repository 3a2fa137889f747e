// Runs the real `engram` binary, as a user would.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/testing/engram_cli.h"

namespace {

using engram::testing::CliRun;
using engram::testing::Engram;

class DescribeCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/engram_cli_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    ASSERT_EQ(std::system(("rm -rf '" + dir_ + "'").c_str()), 0);
  }
  std::string dir_;
};

TEST_F(DescribeCliTest, PrintsTheDescriptorAsJson) {
  const std::string pcd = dir_ + "/mug.pcd";
  ASSERT_EQ(Engram("synth " + pcd + " --shape mug --seed 3").exit_code, 0);
  CliRun run = Engram("describe " + pcd + " --bins 10");
  ASSERT_EQ(run.exit_code, 0);
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["descriptor"].size(), 300u);
  EXPECT_EQ(j["transform"].size(), 16u);
  EXPECT_EQ(j["box_dimensions"].size(), 3u);
  EXPECT_EQ(j["box_center"].size(), 3u);
  EXPECT_EQ(j["projection_order"].size(), 3u);
  EXPECT_EQ(j["variant"], "good");
  double sum = 0;
  for (double v : j["descriptor"]) sum += v;
  EXPECT_NEAR(sum, 3.0, 1e-4);

  CliRun table = Engram("describe " + pcd + " --table-normal 0,0,1");
  ASSERT_EQ(table.exit_code, 0);
  const auto t = nlohmann::json::parse(table.out);
  EXPECT_EQ(t["variant"], "table_frame_good");
  EXPECT_EQ(t["projection_order"][0], "YoZ");
  EXPECT_EQ(t["descriptor"].size(), 675u);
}

TEST_F(DescribeCliTest, ExitCodesSeparateUsageFromFailure) {
  EXPECT_EQ(Engram("describe").exit_code, 2);
  EXPECT_EQ(Engram("describe x.pcd --bins zero").exit_code, 2);
  EXPECT_EQ(Engram("describe x.pcd --table-normal 0,1").exit_code, 2);
  EXPECT_EQ(Engram("describe x.pcd --frobnicate").exit_code, 2);
  EXPECT_EQ(Engram("no-such-command").exit_code, 2);
  EXPECT_EQ(Engram("describe " + dir_ + "/missing.pcd").exit_code, 1);
  EXPECT_EQ(Engram("help").exit_code, 0);
}

}  // namespace
