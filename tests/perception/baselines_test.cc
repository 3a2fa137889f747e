#include "perception/baselines.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/random.h"
#include "tests/testing/status_matchers.h"
#include "tools/synthetic_shapes.h"

namespace engram::perception {
namespace {

TEST(BaselinesTest, EsfAndVfhHaveTheirLengthsAndAreFinite) {
  Rng rng(1);
  const PointCloud cloud = synthetic::SampleAsymmetric(2000, rng);
  auto esf = ComputeEsf(cloud);
  ASSERT_OK(esf);
  EXPECT_EQ(esf->size(), 640u);
  auto vfh = ComputeVfh(cloud);
  ASSERT_OK(vfh);
  EXPECT_EQ(vfh->size(), 308u);
  for (float v : *esf) EXPECT_TRUE(std::isfinite(v));
  for (float v : *vfh) EXPECT_TRUE(std::isfinite(v));
}

TEST(BaselinesTest, TooFewPointsIsInvalidArgument) {
  PointCloud two;
  two.points = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_THAT(ComputeEsf(two), testing::StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(ComputeVfh(two), testing::StatusIs(StatusCode::kInvalidArgument));
}

}  // namespace
}  // namespace engram::perception
