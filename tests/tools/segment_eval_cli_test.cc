// `engram segment-eval` on what `engram datagen --mode scenes` writes, as a
// user would run it to measure detection on scenes of their choosing:
// every scene is read, scored and reported (group "generated"), and bad
// input is refused with the field named.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "tests/testing/engram_cli.h"
#include "tests/testing/paths.h"
#include "tests/testing/temp_dir.h"

namespace engram::tools {
namespace {

using testing::Engram;

class SegmentEvalCliTest : public ::testing::Test {
 protected:
  testing::TempDir tmp_{"engram_segment_eval"};
  const std::string& dir_ = tmp_.path();
};

TEST_F(SegmentEvalCliTest, ScoresGeneratedScenes) {
  ASSERT_EQ(Engram("datagen " + dir_ +
                   " --mode scenes --scenes 3 --seed 4 --objects 2,3")
                .exit_code,
            0);
  const testing::CliRun run =
      Engram("segment-eval " + dir_ + " --method engram --json");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const nlohmann::json out = nlohmann::json::parse(run.out);
  const nlohmann::json& generated = out["methods"]["engram"]["generated"];
  EXPECT_EQ(generated["scenes"], 3);
  EXPECT_GE(generated["objects"].get<int>(), 6);
  EXPECT_LE(generated["objects"].get<int>(), 9);
  EXPECT_EQ(out["methods"]["engram"]["all"], generated);
  EXPECT_GT(generated["matched"].get<int>(), 0);
  ASSERT_EQ(out["scenes"].size(), 3u);
  for (const nlohmann::json& scene : out["scenes"]) {
    EXPECT_EQ(scene["group"], "generated");
  }
  // The text table has the same row.
  const testing::CliRun table =
      Engram("segment-eval " + dir_ + " --method engram");
  ASSERT_EQ(table.exit_code, 0);
  EXPECT_NE(table.out.find("engram     generated       3"), std::string::npos)
      << table.out;
}

TEST_F(SegmentEvalCliTest, RefusesAFolderWithoutScenesAndUnknownParameters) {
  EXPECT_EQ(Engram("segment-eval " + dir_).exit_code, 1);
  EXPECT_EQ(Engram("segment-eval " + dir_ + "/missing").exit_code, 1);
  const testing::CliRun bad = testing::RunCommand(
      ::engram::testing::BinaryDir() + "/tools/engram segment-eval " + dir_ +
      " --param min_part_width=-1 2>&1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("min_part_width"), std::string::npos) << bad.out;
  const testing::CliRun unknown = testing::RunCommand(
      ::engram::testing::BinaryDir() + "/tools/engram segment-eval " + dir_ +
      " --param no_such_thing=1 2>&1");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.out.find("no_such_thing"), std::string::npos);
}

}  // namespace
}  // namespace engram::tools
