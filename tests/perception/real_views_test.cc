// GOOD on the real object views of ../shared/data (skipped when absent).
#include <dirent.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "common/random.h"
#include "perception/cloud_io.h"
#include "perception/good.h"
#include "tests/testing/shared_data.h"
#include "tests/testing/status_matchers.h"
#include "tools/synthetic_shapes.h"

namespace engram::perception {
namespace {

// The golden values from the test of the GOOD port proposed to PCL.
TEST(RealViewsTest, MilkBoxDimensionsMatchTheGoldenValues) {
  SKIP_WITHOUT_SHARED_DATA(path, "views/good/milk.pcd");
  auto loaded = ReadPointCloudFile(path);
  ASSERT_OK(loaded);
  EXPECT_EQ(loaded->cloud.size(), 13704u);
  for (SignRule rule : {SignRule::kPublished, SignRule::kThirdMoment}) {
    GoodParams params;
    params.sign_rule = rule;
    auto d = ComputeGood(loaded->cloud, params);
    ASSERT_OK(d);
    EXPECT_NEAR(d->box_dimensions.x(), 0.257679, 1e-4);
    EXPECT_NEAR(d->box_dimensions.y(), 0.151612, 1e-4);
    EXPECT_NEAR(d->box_dimensions.z(), 0.111211, 1e-4);
    EXPECT_NEAR(d->box_center.x(), -0.0624728, 1e-4);
    EXPECT_NEAR(d->box_center.y(), -0.140744, 1e-4);
    EXPECT_NEAR(d->box_center.z(), 0.790559, 1e-4);
  }
}

TEST(RealViewsTest, GoodViewsAreRotationInvariantWithTheDefaultRule) {
  SKIP_WITHOUT_SHARED_DATA(dir, "views/good");
  Rng rng(77);
  for (const char* name : {"bottle", "bowl", "milk", "plate", "vase"}) {
    auto loaded = ReadPointCloudFile(dir + "/" + name + ".pcd");
    ASSERT_OK(loaded);
    auto base = ComputeGood(loaded->cloud);
    ASSERT_OK(base);
    double worst = 0;
    for (int i = 0; i < 20; ++i) {
      const PointCloud moved = synthetic::Transformed(
          loaded->cloud, synthetic::RandomRotation(rng),
          Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(-1, 1), 0.0));
      auto d = ComputeGood(moved);
      ASSERT_OK(d);
      worst = std::max(worst, L1Distance(base->histogram, d->histogram));
    }
    EXPECT_LT(worst, 1e-3) << name;
  }
}

TEST(RealViewsTest, EveryWashingtonViewLoadsAndDescribes) {
  SKIP_WITHOUT_SHARED_DATA(dir, "views/washington");
  DIR* d = opendir(dir.c_str());
  ASSERT_NE(d, nullptr);
  int count = 0;
  while (dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() < 5 || name.substr(name.size() - 4) != ".pcd") continue;
    auto loaded = ReadPointCloudFile(dir + "/" + name);
    ASSERT_OK(loaded) << name;
    ASSERT_TRUE(loaded->cloud.has_colors()) << name;
    auto good = ComputeGood(loaded->cloud);
    ASSERT_OK(good) << name;
    ++count;
  }
  closedir(d);
  EXPECT_EQ(count, 41);
}

}  // namespace
}  // namespace engram::perception
