// `engram datagen --mode scenes --remove K,...`: the same scene layout with
// some objects taken away (the clear_table examples' "next generated scene
// lacks it"): same table, same remaining objects, same camera, and the
// removed object's pixels show what was behind it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/check.h"
#include "perception/cloud_io.h"
#include "tests/testing/status_matchers.h"
#include "tests/testing/temp_dir.h"
#include "tools/datagen/dataset.h"

namespace engram::datagen {
namespace {

namespace fs = std::filesystem;
using ::engram::testing::TempDir;
using ::testing::HasSubstr;

nlohmann::json ReadGroundTruth(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

perception::PointCloud ReadScene(const std::string& path) {
  perception::CloudReadOptions keep;
  keep.keep_non_finite = true;
  auto scene = perception::ReadPointCloudFile(path, keep);
  KS_CHECK(scene.ok());
  return scene->cloud;
}

SceneDatasetParams ThreeObjects() {
  SceneDatasetParams p;
  p.seed = 11;
  p.scenes = 1;
  p.min_objects = 3;
  p.max_objects = 3;
  p.categories = {"can", "cereal_box", "jar"};
  return p;
}

TEST(SceneRemovalTest, SameLayoutWithoutTheRemovedObject) {
  TempDir full_dir, removed_dir;
  ASSERT_OK(WriteSceneDataset(full_dir.path(), ThreeObjects()));
  SceneDatasetParams without = ThreeObjects();
  without.remove = {1};
  ASSERT_OK(WriteSceneDataset(removed_dir.path(), without));

  const auto full_gt = ReadGroundTruth(full_dir.path() + "/scene_1.json");
  const auto gt = ReadGroundTruth(removed_dir.path() + "/scene_1.json");
  ASSERT_EQ(full_gt["objects"].size(), 3u);
  ASSERT_EQ(gt["objects"].size(), 2u);
  EXPECT_EQ(gt["removed"], nlohmann::json::array({1}));
  EXPECT_EQ(gt["table"], full_gt["table"]) << "same camera pose";
  EXPECT_EQ(gt["objects"][0]["label"], 20);
  EXPECT_EQ(gt["objects"][1]["label"], 40);
  EXPECT_EQ(gt["objects"][0]["X_CO"], full_gt["objects"][0]["X_CO"]);
  EXPECT_EQ(gt["objects"][1]["X_CO"], full_gt["objects"][2]["X_CO"]);
  EXPECT_EQ(gt["objects"][1]["category"], full_gt["objects"][2]["category"]);

  const perception::PointCloud full =
      ReadScene(full_dir.path() + "/scene_1.pcd");
  const perception::PointCloud cloud =
      ReadScene(removed_dir.path() + "/scene_1.pcd");
  ASSERT_EQ(cloud.size(), full.size());
  size_t uncovered = 0, same = 0, others = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_NE(cloud.labels[i], 30u) << "pixel " << i << " sees object 1";
    if (full.labels[i] == 30u) {
      ++uncovered;
    } else if (full.labels[i] != 0u) {
      ++others;
      if (cloud.labels[i] == full.labels[i]) ++same;
    }
  }
  EXPECT_GT(uncovered, 100u) << "object 1 was visible in the full scene";
  // What object 1 did not hide looks the same (it may have cast a shadow).
  EXPECT_GT(static_cast<double>(same), 0.99 * static_cast<double>(others));
}

TEST(SceneRemovalTest, AnIndexWithoutAnObjectNamesRemove) {
  TempDir dir;
  SceneDatasetParams p = ThreeObjects();
  p.remove = {3};
  EXPECT_THAT(
      WriteSceneDataset(dir.path(), p),
      testing::StatusIs(StatusCode::kInvalidArgument, HasSubstr("remove")));
  p.remove = {-1};
  EXPECT_THAT(
      WriteSceneDataset(dir.path(), p),
      testing::StatusIs(StatusCode::kInvalidArgument, HasSubstr("remove")));
}

}  // namespace
}  // namespace engram::datagen
