#include "perception/spin_image.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/random.h"
#include "perception/normals.h"
#include "tests/testing/status_matchers.h"
#include "tools/synthetic_shapes.h"

namespace engram::perception {
namespace {

using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

TEST(NormalsTest, CylinderNormalsPointOutwards) {
  Rng rng(1);
  const PointCloud cylinder = synthetic::SampleCylinder(0.04, 0.12, 3000, rng);
  auto normals = EstimateNormals(cylinder);
  ASSERT_OK(normals);
  int side = 0, outward = 0;
  for (size_t i = 0; i < cylinder.size(); ++i) {
    const Eigen::Vector3d& p = cylinder.points[i];
    // Side points well away from the rims.
    if (p.z() < 0.03 || p.z() > 0.09) continue;
    const Eigen::Vector3d radial =
        Eigen::Vector3d(p.x(), p.y(), 0).normalized();
    ++side;
    if ((*normals)[i].dot(radial) > 0.95) ++outward;
  }
  ASSERT_GT(side, 500);
  EXPECT_EQ(outward, side);
}

TEST(SpinImageTest, ImagesHave153ValuesSummingToOne) {
  Rng rng(4);
  const PointCloud mug = synthetic::SampleMug(0.045, 0.1, 3000, rng);
  auto normals = EstimateNormals(mug);
  ASSERT_OK(normals);
  auto images = ComputeSpinImages(mug, *normals, {0, 100, 2000});
  ASSERT_OK(images);
  ASSERT_EQ(images->size(), 3u);
  for (const auto& image : *images) {
    ASSERT_EQ(image.size(), 153u);
    double sum = 0.0;
    for (float v : image) {
      EXPECT_GE(v, 0.0f);
      sum += v;
    }
    EXPECT_NEAR(sum, 1.0, 1e-5);
  }
}

TEST(SpinImageTest, InvariantToRigidMotion) {
  Rng rng(9);
  const PointCloud object = synthetic::SampleAsymmetric(4000, rng);
  const Eigen::Matrix3d R = synthetic::RandomRotation(rng);
  const PointCloud moved =
      synthetic::Transformed(object, R, Eigen::Vector3d(0.4, -0.2, 0.7));
  auto n0 = EstimateNormals(object);
  auto n1 = EstimateNormals(moved);
  ASSERT_OK(n0);
  ASSERT_OK(n1);
  std::vector<int> indices;
  for (int i = 0; i < 4000; i += 397) {
    if ((*n0)[static_cast<size_t>(i)].allFinite()) indices.push_back(i);
  }
  auto a = ComputeSpinImages(object, *n0, indices);
  auto b = ComputeSpinImages(moved, *n1, indices);
  ASSERT_OK(a);
  ASSERT_OK(b);
  for (size_t k = 0; k < indices.size(); ++k) {
    double l1 = 0.0;
    for (size_t j = 0; j < 153; ++j) l1 += std::abs((*a)[k][j] - (*b)[k][j]);
    EXPECT_LT(l1, 1e-3) << "point " << indices[k];
  }
}

TEST(SpinImageTest, BadInputIsAnError) {
  Rng rng(1);
  const PointCloud box = synthetic::SampleBox({0.1, 0.1, 0.1}, 500, rng);
  auto normals = EstimateNormals(box);
  ASSERT_OK(normals);
  EXPECT_THAT(ComputeSpinImages(box, *normals, {500}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("500")));
  EXPECT_THAT(ComputeSpinImages(box, {}, {0}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("normal")));
  std::vector<Eigen::Vector3d> zero(box.size(), Eigen::Vector3d::Zero());
  EXPECT_THAT(ComputeSpinImages(box, zero, {3}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("index 3")));
  EXPECT_THAT(
      ComputeSpinImages(box, *normals, {0}, {8, -1.0}),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("support_length")));
  EXPECT_THAT(ComputeSpinImages(box, *normals, {0}, {5, 0.09}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("image_width")));
  EXPECT_THAT(EstimateNormals(PointCloud{}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("empty")));
  NormalParams bad;
  bad.radius = 0.0;
  EXPECT_THAT(EstimateNormals(box, bad),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("radius")));
}

}  // namespace
}  // namespace engram::perception
