// GOOD and table-frame GOOD on inputs that break naive code: each either
// returns InvalidArgument or a finite descriptor, never undefined behaviour
// (the sanitizer build runs these too).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/random.h"
#include "perception/good.h"
#include "tests/testing/status_matchers.h"

namespace engram::perception {
namespace {

using ::engram::testing::StatusIs;

PointCloud Cloud(std::vector<Point> points) {
  PointCloud c;
  c.points = std::move(points);
  c.width = static_cast<uint32_t>(c.points.size());
  return c;
}

void ExpectErrorOrFinite(const StatusOr<GoodDescriptor>& d, const char* what) {
  if (!d.ok()) {
    EXPECT_EQ(d.status().code(), StatusCode::kInvalidArgument) << what;
    return;
  }
  for (float v : d->histogram) ASSERT_TRUE(std::isfinite(v)) << what;
  EXPECT_TRUE(d->transform.allFinite()) << what;
  EXPECT_TRUE(d->box_dimensions.allFinite()) << what;
}

class DegenerateTest : public ::testing::TestWithParam<bool> {
 protected:
  StatusOr<GoodDescriptor> Describe(const PointCloud& cloud) {
    return GetParam() ? ComputeTableGood(cloud, Eigen::Vector3d::UnitZ())
                      : ComputeGood(cloud);
  }
};

TEST_P(DegenerateTest, FewerThanThreePointsIsAnError) {
  EXPECT_THAT(Describe(Cloud({})), StatusIs(StatusCode::kInvalidArgument,
                                            ::testing::HasSubstr("3")));
  EXPECT_THAT(Describe(Cloud({{0, 0, 0}})),
              StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(Describe(Cloud({{0, 0, 0}, {1, 0, 0}})),
              StatusIs(StatusCode::kInvalidArgument));
}

TEST_P(DegenerateTest, IdenticalPointsAreAnError) {
  EXPECT_THAT(Describe(Cloud(std::vector<Point>(50, Point(0.1, 0.2, 0.3)))),
              StatusIs(StatusCode::kInvalidArgument,
                       ::testing::HasSubstr("identical")));
}

TEST_P(DegenerateTest, NonFinitePointsAreIgnored) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THAT(Describe(Cloud(std::vector<Point>(10, Point(nan, nan, nan)))),
              StatusIs(StatusCode::kInvalidArgument));
  Rng rng(1);
  std::vector<Point> points;
  for (int i = 0; i < 300; ++i) {
    points.emplace_back(rng.Uniform(0, 0.1), rng.Uniform(0, 0.05),
                        rng.Uniform(0, 0.02) +
                            0.01 * static_cast<double>(points.size()) / 300.0);
  }
  auto clean = Describe(Cloud(points));
  ASSERT_OK(clean);
  std::vector<Point> dirty = points;
  dirty.insert(dirty.begin() + 10, Point(nan, 0, 0));
  dirty.insert(dirty.begin() + 50, Point(0, inf, 0));
  dirty.push_back(Point(0, 0, -inf));
  auto with_nan = Describe(Cloud(dirty));
  ASSERT_OK(with_nan);
  EXPECT_EQ(clean->histogram, with_nan->histogram);
}

TEST_P(DegenerateTest, CollinearPlanarAndTinyGiveErrorsOrFiniteDescriptors) {
  std::vector<Point> line, vertical, plane, tiny, far;
  Rng rng(2);
  for (int i = 0; i < 200; ++i) {
    const double t = rng.Uniform();
    line.emplace_back(t, 2 * t, -t);
    vertical.emplace_back(0.3, 0.3, t);
    plane.emplace_back(rng.Uniform(), rng.Uniform(), 0.0);
    tiny.emplace_back(1e-12 * rng.Uniform(), 1e-12 * rng.Uniform(), 0.0);
    far.emplace_back(1e6 + rng.Uniform(0, 0.1), -1e6 + rng.Uniform(0, 0.1),
                     rng.Uniform(0, 0.1));
  }
  ExpectErrorOrFinite(Describe(Cloud(line)), "collinear");
  ExpectErrorOrFinite(Describe(Cloud(vertical)), "vertical line");
  ExpectErrorOrFinite(Describe(Cloud(plane)), "planar");
  ExpectErrorOrFinite(Describe(Cloud(tiny)), "tiny");
  ExpectErrorOrFinite(Describe(Cloud(far)), "far from the origin");
  ExpectErrorOrFinite(Describe(Cloud({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}})),
                      "three points");
  ExpectErrorOrFinite(Describe(Cloud({{0, 0, 0}, {0, 0, 0}, {1e-300, 0, 0}})),
                      "denormal");
}

INSTANTIATE_TEST_SUITE_P(ObjectAndTableFrame, DegenerateTest,
                         ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& p) {
                           return p.param ? "TableGood" : "Good";
                         });

}  // namespace
}  // namespace engram::perception
